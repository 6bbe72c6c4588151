"""The classical planners on the built-in suites: success, decision time and collision queries per target.

For each suite (default heldout, heldout-hard, paper) every method solves every target with the seed
``target_seed(seed, t)`` (agents.evaluate), exactly as ``gsj evaluate`` does, in one process on one
core. Prints one table per suite and a Markdown table for docs/planners.md / the README; ``--json``
writes {suite: [records]} (the records of ``gsj evaluate --json``).

Usage: .venv/bin/python benchmarks/bench_planners.py [--suites heldout heldout-hard paper]
       [--methods random,greedy,grid,oracle] [--limit N] [--seed 0] [--json out.json] [--out DIR]
       [--arm examples/arms/snake8.json]

``--arm FILE`` (an arm file, gsj_core.Chain.from_file): the built-in suites built around witnesses of
that arm (gsj_env.worlds.suite(name, chain)), solved for that arm; the suite is named ``name[file]``.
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

from agents.cli_args import build_planners  # noqa: E402
from agents.evaluate import load_suite, print_table, run_suite, summarize  # noqa: E402


class _First:
    """The first ``count`` worlds of a lazy suite, still built on access."""

    def __init__(self, seq, count):
        self.seq, self.count = seq, count

    def __len__(self):
        return self.count

    def __getitem__(self, k):
        if not 0 <= k < self.count:
            raise IndexError(k)
        return self.seq[k]


def markdown(all_records: dict) -> str:
    lines = ["| suite | method | success | collision | limits | dead end | mean clearance | ms/target | queries/target |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for suite, records in all_records.items():
        for r in records:
            clr = "-" if r["mean_clearance"] is None else f"{r['mean_clearance']:.3f}"
            lines.append(f"| {suite} ({r['n_targets']}) | {r['planner']} | {100 * r['success_rate']:.1f}% | "
                         f"{100 * r['collision_rate']:.1f}% | {100 * r['limit_violation_rate']:.1f}% | "
                         f"{100 * r['dead_end_rate']:.1f}% | {clr} | {r['solve_ms']:.1f} | {r['queries']:.0f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suites", nargs="+", default=["heldout", "heldout-hard", "paper"])
    ap.add_argument("--methods", default="random,greedy,grid,oracle")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default=None, help="pictures per suite in DIR/<suite>/")
    ap.add_argument("--arm", default=None, help="an arm file: the suites built for that arm")
    args = ap.parse_args(argv)
    chain = None
    if args.arm:
        from gsj_core import Chain

        chain = Chain.from_file(args.arm)
    planners = build_planners(args.methods)
    all_records = {}
    t0 = time.perf_counter()
    for name in args.suites:
        if chain is None:
            suite = load_suite(name, limit=args.limit)
            worlds, label = suite.worlds, suite.name
        else:
            from gsj_env import worlds as W

            full = W.suite(name, chain)
            count = len(full) if args.limit is None else min(args.limit, len(full))
            worlds = _First(full, count)
            label = f"{name}[{os.path.basename(args.arm)}]"
        runs = run_suite(worlds, planners, seed=args.seed, desc=label, chain=chain)
        records = summarize(runs, planners, suite=label, seed=args.seed)
        print_table(records, title=f"{label}: {len(runs)} targets, seed {args.seed}")
        all_records[label] = records
        if args.out:
            from agents.plots import plot_arms, plot_success_vs_difficulty

            d = os.path.join(args.out, label)
            plot_success_vs_difficulty(records, os.path.join(d, "success_vs_difficulty.png"), title=label)
            plot_arms(runs, os.path.join(d, "arms.png"), title=label)
    print()
    print(markdown(all_records))
    print(f"\n{platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"{time.perf_counter() - t0:.0f} s in all")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(all_records, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
