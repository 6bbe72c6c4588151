"""``gsj evaluate``: planners against each other on a suite of worlds (table, JSON, pictures).

    gsj evaluate --suite heldout --methods random,greedy,grid,oracle --json out.json --out eval/
    gsj evaluate --suite my_suite.json --methods greedy:k=32,oracle --limit 20 --seed 1
    gsj evaluate --suite examples/pipe.obj --target 1.1046 -0.9718 4.7188 0.3554 -0.3255 0.8762 --methods oracle
    gsj evaluate --suite heldout --arm examples/arms/snake8.json --methods greedy,oracle --limit 10

``--arm FILE``: the suite's worlds are built (procedural suites, around witnesses of that arm) or loaded
for the user's arm; the table title and the JSON records name it.
    gsj evaluate --suite heldout-hard --methods oracle,policy-search --workers 2     # 2 processes (this one and another)
    gsj evaluate --suite heldout-hard --methods oracle --ray local                   # Ray (the [ray] extra)

``--env path``: path planners on path suites (agents.evaluate_path): per method the paths followed (every
waypoint solved, every joint step <= 5 deg), all solved, the completed fraction, the largest joint step,
time and queries per waypoint; ``--out`` writes paths.png.
    gsj evaluate --env path --suite heldout --methods independent,continuation,policy,policy-search
    gsj evaluate --env path --suite my_paths.json --methods continuation --json paths.json --workers 2   # 2 started

See docs/planners.md for the metrics, the JSON records and the suite-file format (docs/paths.md for paths).
"""

from __future__ import annotations

import os
import sys

from .cli_args import add_arm_argument, build_planners, check_dir, check_writable, int_arg, load_arm
from .errors import UserError

__all__ = ["register", "run", "DEFAULT_METHODS", "ENVS"]

DEFAULT_METHODS = "random,greedy,grid,oracle"
#: what ``--env`` accepts: reach targets (the default) or paths of targets
ENVS = ("reach", "path")


def register(subparsers) -> None:
    """Add the ``evaluate`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("evaluate", help="compare planners on a suite of worlds",
                              description="Solve every target of a suite with each method; print a table, "
                              "write the per-method records (JSON) and pictures.")
    p.add_argument("--env", default="reach", help="reach (targets, the default) or path (paths of targets: "
                   "path planners on path suites heldout | heldout-hard | paper | validation | validation-hard | a .json path-suite file)")
    p.add_argument("--suite", default="heldout",
                   help="heldout | heldout-hard | paper | validation | a .json suite file | a world file: mesh (.obj .stl .ply .glb .gltf) or .urdf (with --target)")
    p.add_argument("--methods", default=None,
                   help="comma-separated methods, each NAME or NAME:key=value[:key=value] "
                        f"(default {DEFAULT_METHODS}; also policy, policy-search; with --env path: "
                        "independent,continuation,policy,policy-search)")
    p.add_argument("--json", metavar="FILE", help="write one JSON record per method to FILE")
    p.add_argument("--out", metavar="DIR", help="write pictures (success vs difficulty, solved arms) to DIR")
    p.add_argument("--limit", metavar="N", help="evaluate the first N targets only")
    p.add_argument("--seed", metavar="S", default="0", help="base seed (target t uses a seed derived from S, t)")
    p.add_argument("--target", nargs="+", metavar="V", help="X Y Z AX AY AZ, for a world-file --suite")
    add_arm_argument(p)
    p.add_argument("--model", metavar="FILE", help="model file for the learned methods (policy, policy-search)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--workers", metavar="N", default=None,
                   help="solve the targets in N local processes, this one included (N - 1 are started); with "
                        "--ray: N Ray actors, this process solving beside them (default one per CPU, one fewer for a "
                        "local Ray; with --env path: N processes started, this one waits for them); same answers")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS|local",
                   help="solve the targets as Ray actors: 'local' (the default) starts a Ray here, "
                        "ADDRESS joins a cluster (ray start --head); needs the [ray] extra")
    p.set_defaults(func=run)


def run(args) -> int:
    """Compare the planners on a suite: the table, and the JSON and pictures when asked.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0.

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    if args.env not in ENVS:
        raise UserError(f"--env: expected one of {', '.join(ENVS)}, got {args.env!r}")
    if args.env == "path":
        return _run_path(args)
    seed = int_arg(args.seed, "--seed")
    limit = int_arg(args.limit, "--limit", minimum=1) if args.limit is not None else None
    workers = int_arg(args.workers, "--workers", minimum=1) if args.workers is not None else None
    if args.ray is None and (workers or 1) > 1:
        from .parallel import LocalWorkers, default_start_method

        if default_start_method(say=True) == "spawn":
            with LocalWorkers(workers - 1) as pool:       # they start while this process loads the rest
                return _run(args, seed, limit, workers, pool)
        # else forked once the suite and the planners are loaded, holding them (agents.parallel)
    return _run(args, seed, limit, workers, None)


def _run(args, seed: int, limit, workers, pool) -> int:
    from gsj_core import arm_title

    from .evaluate import WORLD_SUFFIXES, load_suite, parse_target, run_suite
    from .report import print_table, summarize, write_json

    methods = args.methods if args.methods is not None else DEFAULT_METHODS
    arm = load_arm(args.arm)
    planners = build_planners(methods, args.model)
    target = parse_target(args.target) if args.target is not None else None
    if target is not None and os.path.splitext(args.suite)[1].lower() not in WORLD_SUFFIXES:
        raise UserError(f"--target: only for a world file --suite ({', '.join(WORLD_SUFFIXES)}); "
                        f"--suite {args.suite} brings its own targets")
    if args.json:
        check_writable(args.json, "--json")
    if args.out:
        check_dir(args.out, "--out")
    suite = load_suite(args.suite, target=target, limit=limit, chain=arm, arm_file=args.arm)
    if args.ray is not None or (workers or 1) > 1:
        from .parallel import run_suite_parallel

        runs = run_suite_parallel(suite, methods, args.model, seed=seed, chain=arm, workers=workers,
                                  ray=args.ray, progress=not args.no_progress, desc=f"{suite.name}",
                                  keep_worlds=bool(args.out), pool=pool)
        if pool is not None:
            pool.close(wait=False)                        # they exit while this process writes the answer
    else:
        runs = run_suite(suite.worlds, planners, seed=seed, progress=not args.no_progress,
                         desc=f"{suite.name}")
    records = summarize(runs, planners, suite=suite.name, seed=seed, arm_file=suite.arm_file)
    print_table(records, title=f"suite {suite.name}: {len(runs)} targets, seed {seed}; arm {arm_title(records[0]['arm'])}")
    if args.json:
        write_json(records, args.json)
        print(f"wrote {args.json}", file=sys.stderr)
    if args.out:
        from .plots import plot_arms, plot_success_vs_difficulty

        paths = [plot_success_vs_difficulty(records, os.path.join(args.out, "success_vs_difficulty.png"),
                                            title=suite.name),
                 plot_arms(runs, os.path.join(args.out, "arms.png"), title=suite.name)]
        for p in paths:
            if p:
                print(f"wrote {p}", file=sys.stderr)
    return 0



def _run_path(args) -> int:
    """``--env path``: the path planners on a path suite (module doc)."""
    from gsj_core import arm_title

    from .evaluate_path import DEFAULT_PATH_METHODS, load_path_suite, run_path_suite, run_path_suite_parallel
    from .paths import build_path_planners
    from .report import write_json
    from .report_path import print_path_table, summarize_paths

    methods = args.methods if args.methods is not None else DEFAULT_PATH_METHODS
    seed = int_arg(args.seed, "--seed")
    limit = int_arg(args.limit, "--limit", minimum=1) if args.limit is not None else None
    if args.target is not None:
        raise UserError("--target: not with --env path (the path suite brings its paths)")
    if args.ray is not None:
        raise UserError("--ray: not with --env path (use --workers N for local processes)")
    arm = load_arm(args.arm)
    if args.json:
        check_writable(args.json, "--json")
    if args.out:
        check_dir(args.out, "--out")
    workers = int_arg(args.workers, "--workers", minimum=1) if args.workers is not None else None
    suite = load_path_suite(args.suite, limit=limit, chain=arm)
    planners = build_path_planners(methods, args.model)
    if (workers or 1) > 1:
        runs = run_path_suite_parallel(suite, methods, args.model, seed=seed, workers=workers,
                                       progress=not args.no_progress, desc=suite.name)
    else:
        runs = run_path_suite(suite.worlds, planners, seed=seed, progress=not args.no_progress, desc=suite.name)
    records = summarize_paths(runs, planners, suite=suite.name, seed=seed)
    W = records[0]["n_waypoints"] if records else 0
    print_path_table(records, title=f"path suite {suite.name}: {len(runs)} paths, {W} waypoints, seed {seed}; "
                                    f"arm {arm_title(records[0]['arm'])}")
    if args.json:
        write_json(records, args.json)
        print(f"wrote {args.json}", file=sys.stderr)
    if args.out:
        from .evalpath_plots import plot_path_evaluation

        p = plot_path_evaluation(records, os.path.join(args.out, "paths.png"), title=f"path suite {suite.name}")
        print(f"wrote {p}", file=sys.stderr)
    return 0
