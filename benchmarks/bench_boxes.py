"""gsj_env.boxes against pybullet deep in a wall, and what a target's set-up costs (the figures of
benchmarks/README.md, "Box clearance in numba" and "Forked workers, one Sim per process, one BLAS thread").

    .venv/bin/python benchmarks/bench_boxes.py [--cases 3000] [--worlds 50] [--part depth|setup|first]

1. ``--cases`` random boxes and capsules whose axis enters the box: how often pybullet's EPA depth equals
   gsj_env.boxes' (to 1e-9), and, where it does not, the brute-force minimum over 2 million directions
   of the translation that separates the axis from the shrunk box (it lies at or above the exact one).
2. On ``--worlds`` ``heldout-hard`` worlds: a Problem with a pybullet client of its own against one in
   ``agents.evaluate.target_sim`` (emptied per target), ms per target; ``pb.connect`` + ``disconnect``.
3. The first targets of an evaluation in a fresh process (the first pays numba's first calls).

Each part runs in a fresh process of its own (``--part`` runs one here): what a process has allocated
before changes what a pybullet client costs (a fresh process maps the client's buffers anew each time).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from gsj_env.boxes import BOX_MARGIN, boxes_clearance, pack_boxes, segment_box_depth  # noqa: E402
from gsj_env.geometry import link_quaternion  # noqa: E402


def _depths(cases: int) -> None:
    c = pb.connect(pb.DIRECT)
    rng = np.random.default_rng(0)
    dirs = rng.normal(size=(2_000_000, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    agree, apart = 0, []
    for _ in range(cases):
        h = rng.uniform(0.05, 1.0, 3)
        length, r = rng.uniform(0.2, 1.5), rng.uniform(0.02, 0.3)
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        a = rng.uniform(-1, 1, 3) * h - 0.5 * length * u     # the axis' midpoint inside the box
        pb.resetSimulation(physicsClientId=c)
        box = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=h.tolist(), physicsClientId=c),
                                 physicsClientId=c)
        cap = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_CAPSULE, radius=r, height=length,
                                                            physicsClientId=c), physicsClientId=c)
        pb.resetBasePositionAndOrientation(cap, (a + 0.5 * length * u).tolist(), link_quaternion(*u), physicsClientId=c)
        ref = min(p[8] for p in pb.getClosestPoints(cap, box, 2.0, physicsClientId=c))
        packed = pack_boxes(np.concatenate([h, [0, 0, 0, 0, 0, 0, 1.0]])[None])
        ours = boxes_clearance(packed, *a, *(a + length * u), r, 2.0)
        if abs(ref - ours) <= 1e-9:
            agree += 1
            continue
        d = length * u
        core = h - BOX_MARGIN
        s0, s1 = dirs @ a, dirs @ (a + d)
        reach = np.abs(dirs) @ core
        brute = np.min(np.minimum(np.maximum(s0, s1) + reach, reach - np.minimum(s0, s1)))
        apart.append((ref - ours, brute - segment_box_depth(*a, *d, *core)))
    pb.disconnect(physicsClientId=c)
    print(f"axis inside the box, {cases} cases: pybullet's depth equals gsj_env.boxes' to 1e-9 on {agree}")
    for diff, above in apart:
        print(f"  pybullet {diff:.4g} less deep; the brute-force minimum {above:.2g} above gsj_env.boxes' depth")


def _set_up(worlds: int) -> None:
    from agents.evaluate import load_suite, target_sim
    from gsj_core import Chain
    from gsj_env import Problem

    suite = load_suite("heldout-hard", limit=worlds)
    ws = [suite.worlds[i] for i in range(worlds)]
    with Problem(ws[0]):
        pass
    t = time.perf_counter()
    for w in ws:
        with Problem(w):
            pass
    own = (time.perf_counter() - t) / worlds * 1e3
    arm = Chain.paper()
    t = time.perf_counter()
    for w in ws:
        Problem(w, arm, sim=target_sim(arm))
    shared = (time.perf_counter() - t) / worlds * 1e3
    t = time.perf_counter()
    for _ in range(worlds):
        pb.disconnect(physicsClientId=pb.connect(pb.DIRECT))
    connect = (time.perf_counter() - t) / worlds * 1e3
    print(f"a target's set-up, {worlds} heldout-hard worlds: a Problem with its own Sim {own:.1f} ms, in "
          f"target_sim's {shared:.1f} ms; pb.connect + disconnect {connect:.1f} ms")


def _first_target() -> None:
    from agents.cli_args import build_planners
    from agents.evaluate import load_suite, solve_target

    suite = load_suite("heldout-hard", limit=4)
    planners = build_planners("oracle,policy-search")
    times = []
    for i in range(4):
        t = time.perf_counter()
        solve_target(suite.worlds, i, planners, seed=0)
        times.append((time.perf_counter() - t) * 1e3)
    print("the first targets of an evaluation in a fresh process (oracle, policy-search), ms: "
          + ", ".join(f"{x:.1f}" for x in times) + " (the first: numba's first calls)")


def main(argv=None) -> int:
    import subprocess

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=3000)
    ap.add_argument("--worlds", type=int, default=50)
    ap.add_argument("--part", choices=("depth", "setup", "first"), default=None,
                    help="run one part in this process (default: each in a fresh process of its own)")
    args = ap.parse_args(argv)
    if args.cases < 1 or args.worlds < 1:
        ap.error(f"--cases, --worlds: expected positive integers, got {args.cases}, {args.worlds}")
    if args.part == "depth":
        _depths(args.cases)
    elif args.part == "setup":
        _set_up(args.worlds)
    elif args.part == "first":
        _first_target()
    else:
        for part in ("depth", "setup", "first"):
            cmd = [sys.executable, os.path.abspath(__file__), "--part", part, "--cases", str(args.cases),
                   "--worlds", str(args.worlds)]
            if subprocess.run(cmd).returncode != 0:
                return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
