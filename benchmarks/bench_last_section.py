"""Where the policy fails, and what a perfect last section could rescue (an analysis, not a test).

For every target the learned policy fails, its placements before the last section (i = 1) are kept and
the last section is scanned: ``--bends`` bends spread over its admissible interval (the last section's
circle is one-dimensional: the bend fixes O_1) on both branches, each complete arm verified by
``Problem.evaluate``. A failure is *rescuable at the last section* when some scanned arm succeeds; the
rest were lost earlier (a link placed before the last section touches a wall, or no completion is both
collision-free and inside the joint box). This bounds what any change to the last decision alone (a
look-ahead in the observation, a repair at decision time: ``policy-search``'s ``repair``) can gain.

    .venv/bin/python benchmarks/bench_last_section.py --suite heldout
    .venv/bin/python benchmarks/bench_last_section.py --family train --count 400     # validation worlds

Prints one line per failure and a summary; seeds play no part (the policy is deterministic).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def scan_last_section(problem, J, bends: int) -> tuple:
    """(successes, within the box, candidates) over ``bends`` bends x 2 branches of section 1 from the
    partial arm J (every row but O_1 placed)."""
    a0 = np.linspace(-1.0, 1.0, bends)
    acts = np.concatenate([np.stack([a0, np.zeros(bends), np.full(bends, b)], axis=1) for b in (-1.0, 1.0)])
    wins = inside = total = 0
    for a in acts:
        pl = problem.place(1, J, a)
        if not pl.ok:
            continue
        ev = problem.evaluate(problem.with_joint(J, 1, pl.joint))
        total += 1
        wins += bool(ev.success)
        inside += bool(ev.within_limits)
    return wins, inside, total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default=None, help="a built-in test suite (heldout, heldout-hard, ...)")
    ap.add_argument("--family", default="train", choices=("train", "hard"),
                    help="without --suite: the family's validation worlds")
    ap.add_argument("--count", type=int, default=200, help="first COUNT worlds (default 200)")
    ap.add_argument("--bends", type=int, default=81, help="bends scanned per branch (default 81)")
    ap.add_argument("--model", default=None, help="policy model (default: the shipped one)")
    args = ap.parse_args(argv)
    if args.count < 1 or args.bends < 2:
        ap.error("--count: expected >= 1; --bends: expected >= 2")

    from tqdm import tqdm

    from gsj_core import Chain
    from gsj_env import Problem, Sim, worlds
    from gsj_env.sim import COLLISION_TOL

    from agents.model import load_policy
    from agents.observer import Observer

    policy, observe = load_policy(args.model), Observer()
    if args.suite is not None:
        suite = worlds.suite(args.suite)
        count = min(args.count, len(suite))
        world_at, label = (lambda k: suite[k]), f"{args.suite}[0:{count}]"
    else:
        count = args.count
        world_at, label = (lambda k: worlds.generate(args.family, k, "validation")), \
            f"{args.family}/validation[0:{count}]"
    sim = Sim(Chain.paper())
    kinds = {"success": 0, "dead end before the last section": 0, "lost before the last section": 0,
             "rescuable at the last section": 0, "not rescuable at the last section": 0}
    lines = []
    try:
        for k in tqdm(range(count), desc=label, unit="world"):
            if k % 50 == 0:
                sim.clear()                          # pybullet frees shapes only on reset (gsj_env.sim)
            prob = Problem(world_at(k), sim=sim)
            J, lost, sections = prob.start(), None, tuple(prob.sections)
            for section in sections[:-1]:
                pl = prob.place(section, J, policy.act(observe(prob, section, J)))
                if not pl.ok:
                    lost = "dead end before the last section"
                    break
                J = prob.with_joint(J, section, pl.joint)
            if lost is None:
                pl = prob.place(1, J, policy.act(observe(prob, 1, J)))
                ev = prob.evaluate(prob.with_joint(J, 1, pl.joint)) if pl.ok else None
                if ev is not None and ev.success:
                    kinds["success"] += 1
                    continue
                early = ev is not None and bool(np.any(np.asarray(ev.clearance)[2:] <= COLLISION_TOL))
                wins, inside, total = scan_last_section(prob, J, args.bends)
                lost = ("lost before the last section" if early and not wins else
                        "rescuable at the last section" if wins else "not rescuable at the last section")
                why = "dead end" if ev is None else ", ".join(
                    w for w, bad in (("collides", not ev.collision_free), ("outside the box", not ev.within_limits))
                    if bad)
                lines.append(f"{k:5d}  policy: {why:26s} scan: {wins:3d} of {total} succeed, {inside:3d} in the box"
                             f"  -> {lost}")
            else:
                lines.append(f"{k:5d}  policy: {lost}")
            kinds[lost] += 1
    finally:
        sim.close()
    print(f"\n{label}: the policy's failures, the last section scanned ({args.bends} bends x 2 branches)\n")
    print("\n".join(lines))
    fails = count - kinds["success"]
    print(f"\n| outcome | targets | share of {count} |\n|---|---:|---:|")
    for name, v in kinds.items():
        print(f"| {name} | {v} | {v / count:.1%} |")
    best = kinds["success"] + kinds["rescuable at the last section"]
    print(f"\npolicy alone {kinds['success'] / count:.1%}; with a perfect last section at most {best / count:.1%} "
          f"({kinds['rescuable at the last section']} of {fails} failures)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
