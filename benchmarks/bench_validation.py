"""Model selection on the validation split (not a test): success of planners on the first ``--count``
worlds of ``worlds.generate(family, k, "validation")``, never drawn in training and disjoint from the
``heldout`` / ``heldout-hard`` test suites. This is how the shipped policy was chosen (docs/training.md).

    .venv/bin/python benchmarks/bench_validation.py --count 1000 --methods policy:model=A.zip policy:model=B.zip
    .venv/bin/python benchmarks/bench_validation.py --family hard --count 300 --methods policy-search policy-search:rounds=4:beam=6

Method specs as ``gsj evaluate`` takes them (``name:key=value:key=value``). Every method sees the same worlds in
the same order, seed 0. Prints a markdown table (success, its 95% Wilson interval, collision queries and
decision ms per target).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", nargs="+", required=True, help="planner specs, e.g. policy:model=runs/x/model.zip")
    ap.add_argument("--count", type=int, default=1000, help="validation worlds 0..count-1 (default 1000)")
    ap.add_argument("--family", default="train", choices=("train", "hard"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if args.count < 1:
        ap.error("--count: expected a positive integer")

    from tqdm import tqdm

    from gsj_core import Chain
    from gsj_env import Problem, Sim, worlds

    from agents.errors import UserError
    from agents.report import wilson
    from agents.planners import make_planner

    try:
        planners = [make_planner(spec) for spec in args.methods]
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    stats = [{"ok": 0, "queries": 0, "ms": 0.0} for _ in planners]
    sim = Sim(Chain.paper())                     # the default margin, as gsj evaluate's Problems use
    t0 = time.perf_counter()
    try:
        for k in tqdm(range(args.count), desc=f"{args.family}/validation", unit="world"):
            if k % 50 == 0:
                sim.clear()                      # pybullet frees shapes only on reset (gsj_env.sim)
            prob = Problem(worlds.generate(args.family, k, "validation"), sim=sim)
            for planner, st in zip(planners, stats):
                r = planner.plan(prob, seed=args.seed)
                st["ok"] += bool(r.success)
                st["queries"] += r.queries
                st["ms"] += r.solve_ms
    finally:
        sim.close()
    n = args.count
    print(f"\n{args.family}/validation[0:{n}], seed {args.seed}, {time.perf_counter() - t0:.0f} s\n")
    print("| method | success | 95% CI | queries/target | ms/target |")
    print("|---|---:|---:|---:|---:|")
    for spec, st in zip(args.methods, stats):
        lo, hi = wilson(st["ok"], n)
        print(f"| {spec} | {st['ok'] / n:.1%} | {lo:.1%}-{hi:.1%} | {st['queries'] / n:.0f} | {st['ms'] / n:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
