"""Where policy-search's time goes, by how each target was solved (not a test): the policy's own arm (", detoured"
when a detour of step 1 re-chose one of its sections), its repair, the beam (by rounds; ``o`` when the
oracle between rounds solved it, ``r`` when the beam's repair did), against the oracle on the same targets
in the same run.

    .venv/bin/python benchmarks/ps_breakdown.py --arm examples/arms/snake8.json [--suite heldout] [--limit 200]

For issue 11's ">= 10x faster than the oracle": the mean decision time of policy-search is the share of
each way of solving times its cost, so the table shows which part bounds the ratio (e.g. a few beam targets
at several ms each cost more than every policy arm together).
"""

from __future__ import annotations

import argparse
import collections
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def kind(info: dict) -> str:
    """How policy-search solved a target, from its ``info``."""
    detoured = ", detoured" if info.get("detours") else ""
    if info.get("policy_arm"):
        return f"policy arm{detoured}"
    if info.get("repaired"):
        return f"repair{detoured}"
    tag = "o" if info.get("oracle_solved") else ("r" if info.get("beam_repaired") else "")
    return f"beam round {info.get('rounds', 0)}{tag}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arm", required=True, help="an arm file (docs/arms.md)")
    ap.add_argument("--suite", default="heldout")
    ap.add_argument("--limit", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    from gsj_core import Chain
    from gsj_env import Problem

    from agents.evaluate import load_suite, one_blas_thread, target_seed, target_sim
    from agents.planners import make_planner

    chain = Chain.from_file(args.arm)
    suite = load_suite(args.suite, limit=args.limit, chain=chain)
    ps, oracle = make_planner("policy-search"), make_planner("oracle")
    times = collections.defaultdict(list)
    oracle_ms, ok = [], 0
    with one_blas_thread():
        for i, world in enumerate(suite.worlds):
            with Problem(world, chain, sim=target_sim(chain)) as problem:
                seed = target_seed(args.seed, i)
                r = ps.plan(problem, seed=seed)
                ok += r.success
                times[kind(r.info)].append(r.solve_ms)
                oracle_ms.append(oracle.plan(problem, seed=seed).solve_ms)
    n = len(suite.worlds)
    total = sum(sum(v) for v in times.values())
    print(f"{args.suite}, {n} targets, arm {args.arm}: policy-search {ok}/{n} solved")
    print("| solved by | targets | mean ms | share of policy-search's time |")
    print("| --- | ---: | ---: | ---: |")
    for k in sorted(times):
        v = times[k]
        print(f"| {k} | {len(v)} | {np.mean(v):.2f} | {sum(v) / total:.0%} |")
    print(f"policy-search {total / n:.3f} ms a target, oracle {np.mean(oracle_ms):.3f}: "
          f"{np.mean(oracle_ms) / (total / n):.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
