"""``gsj demo``: the main job on embedded defaults, in a few minutes (timings in benchmarks/README.md).

1. a short PPO training run on ``gsj/TunnelReach-v0`` (``--timesteps``, default 120,000; the shipped policy
   trains 5x longer, see docs/training.md), with a progress bar;
2. evaluation on the held-out suites (``heldout``, ``heldout-hard``; ``--limit`` targets each) of the
   baselines and of the freshly trained policy (``policy``, ``policy-search``);
3. the table printed, JSON and pictures written to ``--out`` (default ``demo_out/``).

``--shipped`` skips the training and evaluates the shipped policy instead (for the paper's arm: the
shipped model refuses another arm). ``--arm FILE`` runs all of it for the user's arm (docs/arms.md):
training worlds and suites are built around witnesses of that arm.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from .cli_args import add_arm_argument, check_dir, load_arm
from .errors import EXIT_INTERRUPTED, UserError

__all__ = ["register", "run", "DEFAULTS"]

#: the embedded defaults of the demo
DEFAULTS = {
    "timesteps": 120_000,
    "limit": 40,
    "suites": "heldout,heldout-hard",
    "methods": "random,greedy,grid,policy,policy-search",
    "seed": 0,
    "n_envs": 8,
}


def register(subparsers) -> None:
    """Add the ``demo`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("demo", help="short training, held-out evaluation against the baselines, table and pictures",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="demo_out", help="output folder (default demo_out/)")
    p.add_argument("--timesteps", type=int, default=DEFAULTS["timesteps"], help=f"training steps (default {DEFAULTS['timesteps']:,})")
    p.add_argument("--limit", type=int, default=DEFAULTS["limit"], help=f"targets per suite (default {DEFAULTS['limit']})")
    p.add_argument("--suites", default=DEFAULTS["suites"], help=f"comma-separated suites (default {DEFAULTS['suites']})")
    p.add_argument("--methods", default=DEFAULTS["methods"], help=f"comma-separated methods (default {DEFAULTS['methods']})")
    p.add_argument("--seed", type=int, default=DEFAULTS["seed"], help="training and evaluation seed (default 0)")
    add_arm_argument(p)
    p.add_argument("--shipped", action="store_true", help="no training: evaluate the shipped policy")
    p.add_argument("--no-progress", dest="progress", action="store_false", default=True, help="no progress bars")
    p.set_defaults(func=run)


def run(args) -> int:
    """Short training, held-out evaluation against the baselines, table and pictures.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0, or 130 when the training was interrupted (its model saved).

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    from gsj_core import arm_title

    from . import evaluate as E
    from . import report as R
    from .planners import check_spec, make_planner, parse_spec, uses_model
    from .train import TrainSettings, train

    arm = load_arm(args.arm)
    if args.timesteps < 1:
        raise UserError(f"--timesteps: expected a positive integer, got {args.timesteps}")
    if args.limit < 1:
        raise UserError(f"--limit: expected a positive integer, got {args.limit}")
    if args.seed < 0:
        raise UserError(f"--seed: expected a non-negative integer, got {args.seed}")
    suites = [s.strip() for s in args.suites.split(",") if s.strip()]
    specs = [m.strip() for m in args.methods.split(",") if m.strip()]
    if not suites:
        raise UserError("--suites: expected at least one suite")
    if not specs:
        raise UserError("--methods: expected at least one method")
    check_dir(args.out, "--out")
    loaded = {}
    for name in suites:                         # every suite and method checked before the training
        try:
            loaded[name] = E.load_suite(name, limit=args.limit, chain=arm, arm_file=args.arm)
        except UserError as exc:
            raise UserError(f"--suites: {exc}") from None
    for spec in specs:
        try:
            check_spec(spec)
        except UserError as exc:
            raise UserError(f"--methods: {exc}") from None
    t_all = time.perf_counter()

    model = None
    if any(uses_model(parse_spec(s)[0]) for s in specs) and not args.shipped:
        print(f"[1/3] training PPO for {args.timesteps:,} steps (gsj/TunnelReach-v0, seed {args.seed}"
              + ("" if arm is None else f", arm {args.arm}") + ") ...")
        res = train(TrainSettings(timesteps=args.timesteps, seed=args.seed, out=os.path.join(args.out, "train"),
                                  hyperparams={"n_envs": DEFAULTS["n_envs"]}, eval_freq=0, save_freq=0,
                                  env_kwargs={} if arm is None else {"chain": arm},
                                  progress=args.progress))
        model = res.model_path
        if res.interrupted:                     # Ctrl-C / SIGTERM: the model is saved, nothing is evaluated
            print(f"gsj demo: interrupted at {res.timesteps:,} steps; the model is saved: {model}", file=sys.stderr)
            return EXIT_INTERRUPTED
        print(f"      {res.timesteps:,} steps in {res.train_seconds:.0f} s -> {model}")
    else:
        print("[1/3] no training (" + ("--shipped: the shipped policy" if args.shipped else "no learned method") + ")")

    planners = []
    for spec in specs:
        name, _ = parse_spec(spec)
        opts = {"model": model} if (uses_model(name) and model is not None) else {}
        planners.append(make_planner(spec, **opts))

    all_records = []
    for suite in loaded.values():
        print(f"[2/3] evaluating {', '.join(p.describe() if not uses_model(p.name) else p.name for p in planners)} "
              f"on {suite.name} ({len(suite.worlds)} targets) ...")
        runs = E.run_suite(suite.worlds, planners, seed=args.seed, progress=args.progress, desc=suite.name)
        records = R.summarize(runs, planners, suite=suite.name, seed=args.seed, arm_file=suite.arm_file)
        all_records += records
        R.print_table(records, title=f"{suite.name}: {len(suite.worlds)} held-out targets, seed {args.seed}; "
                                     f"arm {arm_title(records[0]['arm'])}")
        _pictures(runs, records, args.out, suite.name)
    R.write_json(all_records, os.path.join(args.out, "evaluation.json"))
    print(f"[3/3] written: {args.out}/evaluation.json and pictures; total {time.perf_counter() - t_all:.0f} s")
    return 0


def _pictures(runs, records, out, suite_name):
    from . import plots

    safe = suite_name.replace("/", "_")
    p1 = plots.plot_success_vs_difficulty(records, os.path.join(out, f"{safe}_success.png"), title=suite_name)
    p2 = plots.plot_arms(runs, os.path.join(out, f"{safe}_arms.png"), title=suite_name)
    print("      pictures: " + ", ".join(p for p in (p1, p2) if p))
