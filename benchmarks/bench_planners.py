"""The classical planners on the built-in suites: success, decision time and collision queries per target.

For each suite (default heldout, heldout-hard, paper) every method solves every target with the seed
``target_seed(seed, t)`` (agents.evaluate), exactly as ``gsj evaluate`` does: in one process on one
core, or with ``--workers N`` in N processes and with ``--ray [ADDRESS|local]`` as Ray actors
(agents.parallel; the same answers). Prints one table per suite and a Markdown table for docs/planners.md / the README; ``--json``
writes {suite: [records]} (the records of ``gsj evaluate --json``).

``--arm FILE [FILE ...]``: the suites built for each arm file in turn (default the paper's arm);
the Markdown table then has an arm column.

Usage: .venv/bin/python benchmarks/bench_planners.py [--suites heldout heldout-hard paper]
       [--methods random,greedy,grid,oracle] [--limit N] [--seed 0] [--arm FILE ...] [--json out.json]
       [--out DIR] [--workers N] [--ray [ADDRESS|local]]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from agents.cli_args import build_planners, load_arm  # noqa: E402
from agents.errors import UserError  # noqa: E402
from gsj_core import arm_title  # noqa: E402
from agents.evaluate import load_suite, run_suite  # noqa: E402
from agents.report import print_table, summarize  # noqa: E402
from agents.parallel import LocalWorkers, default_start_method, run_suite_parallel  # noqa: E402


def markdown(all_records: dict, with_arm: bool = False) -> str:
    head = "| arm " if with_arm else ""
    lines = [head + "| suite | method | success | collision | limits | dead end | mean clearance | ms/target | queries/target |",
             ("| --- " if with_arm else "") + "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for key, records in all_records.items():
        for r in records:
            clr = "-" if r["mean_clearance"] is None else f"{r['mean_clearance']:.3f}"
            arm = f"| n = {r['arm']['n']} ({r['arm']['file'] or 'paper'}) " if with_arm else ""
            lines.append(f"{arm}| {r['suite']} ({r['n_targets']}) | {r['planner']} | {100 * r['success_rate']:.1f}% | "
                         f"{100 * r['collision_rate']:.1f}% | {100 * r['limit_violation_rate']:.1f}% | "
                         f"{100 * r['dead_end_rate']:.1f}% | {clr} | {r['solve_ms']:.1f} | {r['queries']:.0f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suites", nargs="+", default=["heldout", "heldout-hard", "paper"])
    ap.add_argument("--methods", default="random,greedy,grid,oracle")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--arm", nargs="+", default=None, metavar="FILE", help="arm files (default the paper's arm)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default=None, help="pictures per suite in DIR/<suite>/")
    ap.add_argument("--workers", type=int, default=None, help="N local processes, this one included (or N Ray actors with --ray, beside this one)")
    ap.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS|local",
                    help="Ray actors: 'local' starts a Ray here, ADDRESS joins a cluster")
    args = ap.parse_args(argv)
    try:
        planners = build_planners(args.methods)
        arms = [(f, load_arm(f)) for f in args.arm] if args.arm else [(None, None)]
        suites = {(arm_file, name): load_suite(name, limit=args.limit, chain=chain, arm_file=arm_file)
                  for arm_file, chain in arms for name in args.suites}   # a bad --suite / --limit: before any work
    except UserError as exc:
        ap.error(str(exc))
    all_records = {}
    t0 = time.perf_counter()
    # spawned workers start now and serve every suite; forked ones start per suite holding it (agents.parallel)
    pool = (LocalWorkers(args.workers - 1) if args.ray is None and (args.workers or 1) > 1
            and default_start_method(say=True) == "spawn" else None)
    try:
        _suites(args, arms, suites, planners, pool, all_records)
    finally:
        if pool is not None:
            pool.close()
    print()
    print(markdown(all_records, with_arm=args.arm is not None))
    where = f"Ray {args.ray}" if args.ray is not None else f"{args.workers or 1} process(es)"
    print(f"\n{platform.processor() or platform.machine()}, python {platform.python_version()}, {where}, "
          f"{time.perf_counter() - t0:.0f} s in all (load average {os.getloadavg()[0]:.2f})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(all_records, fh, indent=1)
    return 0


def _suites(args, arms, suites, planners, pool, all_records) -> None:
    """Every suite for every arm (``suites``: loaded per (arm file, name); the local processes of ``pool``,
    started once, serve them all)."""
    for arm_file, chain in arms:
        for name in args.suites:
            suite = suites[(arm_file, name)]
            if args.ray is not None or (args.workers or 1) > 1:
                runs = run_suite_parallel(suite, args.methods, seed=args.seed, chain=chain, workers=args.workers,
                                          ray=args.ray, desc=name, keep_worlds=bool(args.out), pool=pool)
            else:
                runs = run_suite(suite.worlds, planners, seed=args.seed, desc=name)
            records = summarize(runs, planners, suite=suite.name, seed=args.seed, arm_file=arm_file)
            print_table(records, title=f"{suite.name}: {len(runs)} targets, seed {args.seed}; "
                                       f"arm {arm_title(records[0]['arm'])}")
            key = suite.name if arm_file is None else f"{arm_file}:{suite.name}"
            all_records[key] = records
            if args.out:
                _pictures(runs, records, os.path.join(args.out, key.replace("/", "_").replace(":", "_")), suite.name)


def _pictures(runs, records, d, title):
    from agents.plots import plot_arms, plot_success_vs_difficulty

    plot_success_vs_difficulty(records, os.path.join(d, "success_vs_difficulty.png"), title=title)
    plot_arms(runs, os.path.join(d, "arms.png"), title=title)


if __name__ == "__main__":
    sys.exit(main())
