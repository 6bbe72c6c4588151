"""Decision time per waypoint of path planners, interleaved path by path (the machine's load drifts: only
times measured side by side compare).

    .venv/bin/python benchmarks/bench_path_times.py --suite heldout --limit 20 --methods policy,policy-search,continuation

For every path of the suite (the first ``--limit``) every method follows it in turn (the order rotating
from path to path), each in its own Problem, warmed by one follow outside the clock on the first path;
prints per method the median and the mean of ms per waypoint over paths, the followed rate and the
queries per waypoint.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="heldout")
    ap.add_argument("--limit", type=int, default=20)
    ap.add_argument("--methods", default="policy,policy-search,continuation")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    from gsj_env import Problem

    from agents.evaluate import target_seed
    from agents.evaluate_path import load_path_suite
    from agents.paths import build_path_planners

    suite = load_path_suite(args.suite, limit=args.limit)
    planners = build_path_planners(args.methods)
    ms = {p.name: [] for p in planners}
    fol = {p.name: 0 for p in planners}
    q = {p.name: [] for p in planners}
    for k in range(len(suite.worlds)):
        world = suite.worlds[k]
        order = planners[k % len(planners):] + planners[:k % len(planners)]
        for p in order:
            with Problem(world) as prob:
                if k == 0:
                    p.follow(prob, world.path, seed=0)          # warm-up (imports, caches, ray mesh)
                r = p.follow(prob, world.path, seed=target_seed(args.seed, k))
            ms[p.name].append(r.ms_per_waypoint)
            q[p.name].append(r.queries_per_waypoint)
            fol[p.name] += r.followed()
    n = len(suite.worlds)
    print(f"{args.suite}: {n} paths, load {os.getloadavg()[0]:.1f}")
    for name in ms:
        print(f"  {name:16s} ms/waypoint median {statistics.median(ms[name]):8.2f}  mean {statistics.mean(ms[name]):8.2f}"
              f"  followed {fol[name]}/{n}  queries/waypoint {statistics.mean(q[name]):7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
