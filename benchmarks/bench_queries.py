"""The Sim's per-call costs on procedural worlds: clearance queries at the margin and bounded, the collision
test, and a fan of 13 rays through gsj's tree against pybullet's ``rayTestBatch`` on the same boxes.

Links: the configurations of the ``policy`` planner on the first ``--worlds`` held-out worlds of an arm
(real links in real tunnels, most near a wall), each query timed ``--repeats`` times; rays: a fan of the
observation's 13 directions and length (1.2 l) from each inner joint of those configurations, along its
link (the observation's own frame differs only in the azimuth of the fan). Prints the median us per call of each
kind over the worlds, and checks on the way that the bounded query and the collision test agree with
the full one (equal below the bound; the same verdict) and that the tree's rays equal pybullet's but
at box edges (the largest difference and the share of rays that differ by more than 1e-9).

Usage: .venv/bin/python benchmarks/bench_queries.py [--arm examples/arms/snake8.json] [--worlds 20]
       [--repeats 20]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from agents.cli_args import build_planners, load_arm  # noqa: E402
from agents.errors import UserError  # noqa: E402
from agents.evaluate import load_suite  # noqa: E402
from gsj_env import Problem  # noqa: E402
from gsj_env.observation import FAN_A, RAY_A, fan_directions  # noqa: E402
from gsj_env.sim import COLLIDES_MARGIN, COLLISION_TOL  # noqa: E402


def _per_call(fn, calls: int, repeats: int) -> float:
    t = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t) / (repeats * calls) * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arm", default="examples/arms/snake8.json")
    ap.add_argument("--worlds", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args(argv)
    try:
        chain = load_arm(args.arm)
        suite = load_suite("heldout", limit=args.worlds, chain=chain, arm_file=args.arm)
        policy = build_planners("policy")[0]
    except UserError as exc:
        ap.error(str(exc))
    dirs = np.array(fan_directions(FAN_A))
    cost = {k: [] for k in ("clearance (margin 0.25)", "clearance (bound 0.1)", "collision test", "13 rays, gsj's tree",
                            "13 rays, pybullet rayTestBatch")}
    worst, differing, rays_seen = 0.0, 0, 0
    for i in range(len(suite.worlds)):
        with Problem(suite.worlds[i], chain=chain) as prob:
            policy.check_problem(prob)
            J = policy.plan(prob, seed=0).joints
            if J is None:
                continue
            sim = prob.sim
            sim.activate(prob.slot)
            rows = J.tolist()
            segs = [(rows[k], rows[k + 1], chain.lengths[k]) for k in range(chain.n)]
            for a, b, L in segs:                                   # the cheaper forms give the same answers
                full = sim.segment_clearance(a, b, L)
                bounded = sim.segment_clearance(a, b, L, 0.1)
                assert bounded == min(full, 0.1), (full, bounded)
                assert sim.segment_collides(a, b, L) == (full <= COLLISION_TOL)
            n = len(segs)
            cost["clearance (margin 0.25)"].append(_per_call(lambda: [sim.segment_clearance(a, b, L) for a, b, L in segs], n, args.repeats))
            cost["clearance (bound 0.1)"].append(_per_call(lambda: [sim.segment_clearance(a, b, L, 0.1) for a, b, L in segs], n, args.repeats))
            cost["collision test"].append(_per_call(lambda: [sim.segment_collides(a, b, L) for a, b, L in segs], n, args.repeats))
            fans = []
            for k in range(2, chain.n):                          # a fan from each inner joint along its link
                p1, p2 = J[k - 1], J[k]
                e1 = (p1 - p2) / np.linalg.norm(p1 - p2)
                helper = np.array([1.0, 0, 0]) if abs(e1[0]) < 0.9 else np.array([0, 1.0, 0])
                e2 = np.cross(e1, helper)
                e2 /= np.linalg.norm(e2)
                e3 = np.cross(e1, e2)
                ends = p1 + RAY_A * chain.lengths[k - 1] * (dirs[:, :1] * e1 + dirs[:, 1:2] * e2 + dirs[:, 2:] * e3)
                fans.append(([p1.tolist()] * len(ends), ends.tolist()))
            off = sim.offset
            pyb = [([(x + off[0], y + off[1], z + off[2]) for x, y, z in o], [(x + off[0], y + off[1], z + off[2]) for x, y, z in e])
                   for o, e in fans]
            for (o, e), (po, pe) in zip(fans, pyb):
                tree = np.array(sim.rays(o, e))
                ref = np.array([h[2] if h[0] >= 0 else 1.0 for h in pb.rayTestBatch(po, pe, physicsClientId=sim.client)])
                d = np.abs(tree - ref)
                worst = max(worst, float(d.max()))
                differing += int((d > 1e-9).sum())
                rays_seen += len(d)
            cost["13 rays, gsj's tree"].append(_per_call(lambda: [sim.rays(o, e) for o, e in fans], len(fans), args.repeats))
            cost["13 rays, pybullet rayTestBatch"].append(_per_call(
                lambda: [pb.rayTestBatch(o, e, physicsClientId=sim.client) for o, e in pyb], len(fans), args.repeats))
    print(f"arm {args.arm}: {len(cost['collision test'])} worlds, the policy's links and fans, {args.repeats} repeats")
    print("| call | us per call (median over worlds) |")
    print("| --- | ---: |")
    for k, v in cost.items():
        print(f"| {k} | {statistics.median(v):.1f} |")
    print(f"rays: the tree and pybullet differ by at most {worst:.2g} (box edges); {differing} of {rays_seen} "
          f"differ by more than 1e-9. COLLIDES_MARGIN = {COLLIDES_MARGIN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
