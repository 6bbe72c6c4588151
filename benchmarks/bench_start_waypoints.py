"""Reach planners on the first waypoint of every path of a path suite (the start of a path planner).

    .venv/bin/python benchmarks/bench_start_waypoints.py [--suite validation-hard] [--methods dls,oracle] [--limit N]

An insertion path's first waypoint is its most bent configuration; ``continuation`` and the path
``policy-search`` start there with a reach planner (``start=``). Each method plans that waypoint of every
path (the first ``--limit``) in the path's world, seed ``agents.evaluate.target_seed(seed, k)``, its answer
verified as every reach answer is (``Planner.plan``). Prints per method the waypoints solved, the mean and
median decision ms and the mean collision queries, and the load average before and after.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="validation-hard")
    ap.add_argument("--methods", default="dls,oracle")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    from gsj_env import Problem

    from agents.cli_args import build_planners
    from agents.errors import UserError
    from agents.evaluate import target_seed
    from agents.evaluate_path import load_path_suite
    from agents.paths.base import check_path

    try:
        suite = load_path_suite(args.suite, limit=args.limit)
        planners = build_planners(args.methods)
    except UserError as exc:
        ap.error(str(exc))
    load0 = os.getloadavg()[0]
    results = {p.name: [] for p in planners}
    for k, world in enumerate(suite.worlds):
        with Problem(world) as prob:
            prob.use_tip(prob.tip_for(check_path(world.path)[0]))
            for p in planners:
                results[p.name].append(p.plan(prob, seed=target_seed(args.seed, k)))
    print(f"{args.suite}: first waypoints of {len(suite.worlds)} paths, seed {args.seed}")
    print("| method | solved | ms mean | ms median | queries mean |")
    print("|---|---:|---:|---:|---:|")
    for p in planners:
        rs = results[p.name]
        ms = [r.solve_ms for r in rs]
        print(f"| {p.name} | {sum(r.success for r in rs)}/{len(rs)} | {statistics.fmean(ms):.1f} | "
              f"{statistics.median(ms):.1f} | {statistics.fmean(r.queries for r in rs):.0f} |")
    print(f"\nload average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
