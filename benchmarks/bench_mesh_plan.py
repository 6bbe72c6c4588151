"""policy-search per target on the pipes of bench_mesh.py, many plans per world (a steadier figure).

``bench_mesh.py`` times one target per world (its ``--plan-repeats`` plans again with the same seed),
after loading each pipe through ``load_world``. Here each held-out tunnel's pipe is built at each
``--triangles`` count directly as a ``World`` (no .obj round trip, no load checks: the same triangles),
and ``Planner.plan`` of ``--method`` is timed ``--repeats`` times per world and kind after one warm-up
plan, the kinds of one world in turn (boxes, then the pipes), ``--rounds`` times over: medians of
``solve_ms`` per kind, then over the worlds. Prints a Markdown table.

Usage: .venv/bin/python benchmarks/bench_mesh_plan.py [--worlds 3] [--triangles 10000 100000 1000000]
       [--method policy-search] [--repeats 5] [--rounds 3]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from agents.cli_args import build_planners  # noqa: E402
from bench_mesh import pipe_mesh  # noqa: E402
from gsj_env import Problem  # noqa: E402
from gsj_env import worlds as W  # noqa: E402
from gsj_env.worlds.world import World  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=int, default=3)
    ap.add_argument("--triangles", type=int, nargs="+", default=[10000, 100000, 1000000])
    ap.add_argument("--method", default="policy-search")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    planner = build_planners(args.method)[0]
    suite = W.suite("heldout")
    kinds = ["boxes"] + [f"pipe-{f}" for f in args.triangles]
    per_world = {k: [] for k in kinds}
    success = {k: [] for k in kinds}
    for i in range(min(args.worlds, len(suite))):
        box = suite[i]
        worlds = {"boxes": box}
        for f in args.triangles:
            v, fc = pipe_mesh(box.centreline, box.radius, f)
            worlds[f"pipe-{f}"] = World(name=f"pipe{i}_{f}", target=box.target, meshes=((v, fc),), split="user",
                                        chain=box.chain, witness=box.witness)
        probs = {k: Problem(w) for k, w in worlds.items()}
        try:
            times = {k: [] for k in kinds}
            for k in kinds:
                success[k].append(bool(planner.plan(probs[k], seed=args.seed).success))     # warm-up
            for _ in range(args.rounds):
                for k in kinds:
                    times[k] += [planner.plan(probs[k], seed=args.seed).solve_ms for _ in range(args.repeats)]
            for k in kinds:
                per_world[k].append(float(np.median(times[k])))
        finally:
            for p in probs.values():
                p.close()
        print(f"world {i} done", file=sys.stderr, flush=True)
    lines = [f"| world | worlds | {args.method} ms/target (median of {args.rounds} x {args.repeats} plans) | x pipe-"
             f"{args.triangles[0]} | success |", "| --- | ---: | ---: | ---: | ---: |"]
    ref = float(np.median(per_world[kinds[1]])) if len(kinds) > 1 else float("nan")
    for k in kinds:
        ms = float(np.median(per_world[k]))
        lines.append(f"| {k} | {len(per_world[k])} | {ms:.2f} | {ms / ref:.2f} | {100 * np.mean(success[k]):.0f}% |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
