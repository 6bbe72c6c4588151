"""The Sim's per-call costs on procedural worlds: clearance queries at the margin and bounded, the collision
test (gsj_env.boxes, numba), each against pybullet's ``getClosestPoints`` on the same boxes (the previous
backend: compounds built by ``gsj_env.sim.build_boxes`` in a client of this script's own), and a fan of 13
rays as the Sim casts them (the boxes' slabs, ``gsj_env.boxes.boxes_rays``) against the previous ways: a
``gsj_env.meshbvh`` tree of the boxes' triangles (``gsj_env.meshrays.bvh_rays``) and pybullet's
``rayTestBatch``.

Links: the configurations of the ``policy`` planner on the first ``--worlds`` held-out worlds of an arm
(real links in real tunnels, most near a wall), each query timed ``--repeats`` times; rays: a fan of the
observation's 13 directions and length (1.2 l) from each inner joint of those configurations, along its
link (the observation's own frame differs only in the azimuth of the fan). Prints the median us per call of each
kind over the worlds, and checks on the way that the bounded query and the collision test agree with
the full one (equal below the bound; the same verdict) and the batched one the one-by-one ones (to the bit),
that the clearances equal pybullet's (the largest
difference where the link's axis stays outside the boxes), that the Sim's rays equal the tree's (the
largest difference) and pybullet's but at box edges (the largest difference and the share of rays that
differ by more than 1e-9).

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
from gsj_env.meshbvh import build_bvh  # noqa: E402
from gsj_env.meshrays import bvh_rays  # noqa: E402
from gsj_env.geometry import link_quaternion  # noqa: E402
from gsj_env.sim import COLLIDES_MARGIN, COLLISION_TOL, build_boxes  # noqa: E402


def _per_call(fn, calls: int, repeats: int) -> float:
    t = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t) / (repeats * calls) * 1e6


class _Bullet:
    """pybullet's clearance query on a world's boxes, as the Sim asked it before gsj_env.boxes."""

    def __init__(self, world, chain):
        self.c = pb.connect(pb.DIRECT)
        self.bodies = build_boxes(self.c, world.boxes, world.groups)
        self.caps = {}
        for length in set(float(x) for x in chain.lengths):
            shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=chain.link_radius, height=length, physicsClientId=self.c)
            self.caps[length] = pb.createMultiBody(0, shape, physicsClientId=self.c)

    def clearance(self, a, b, length, margin):
        dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        d = (dx * dx + dy * dy + dz * dz) ** 0.5
        body = self.caps[length]
        pb.resetBasePositionAndOrientation(body, (a[0] + 0.5 * dx, a[1] + 0.5 * dy, a[2] + 0.5 * dz),
                                           link_quaternion(dx / d, dy / d, dz / d), physicsClientId=self.c)
        best = margin
        for wb in self.bodies:
            for pt in pb.getClosestPoints(body, wb, margin, physicsClientId=self.c):
                if pt[8] < best:
                    best = pt[8]
        return best

    def close(self):
        pb.disconnect(physicsClientId=self.c)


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
    cost = {k: [] for k in ("clearance (margin 0.25)", "clearance (margin 0.25), pybullet", "clearance (bound 0.1)",
                            "clearance, the links at once (Sim.segments_clearance)", "collision test",
                            "collision test (bound 0.01), pybullet", "13 rays (the Sim: boxes_rays)",
                            "13 rays, a tree of the boxes' triangles (bvh_rays)", "13 rays, pybullet rayTestBatch")}
    worst, differing, rays_seen, worst_clearance, worst_tree = 0.0, 0, 0, 0.0, 0.0
    for i in range(len(suite.worlds)):
        with Problem(suite.worlds[i], chain=chain) as prob:
            policy.check_problem(prob)
            J = policy.plan(prob, seed=0).joints
            if J is None:
                continue
            sim = prob.sim
            sim.activate(prob.slot)
            bullet = _Bullet(suite.worlds[i], chain)
            rows = J.tolist()
            segs = [(rows[k], rows[k + 1], float(chain.lengths[k])) for k in range(chain.n)]
            for a, b, L in segs:                                   # the cheaper forms give the same answers
                full = sim.segment_clearance(a, b, L)
                bounded = sim.segment_clearance(a, b, L, 0.1)
                assert bounded == min(full, 0.1), (full, bounded)
                assert sim.segment_collides(a, b, L) == (full <= COLLISION_TOL)
                ref = bullet.clearance(a, b, L, sim.margin)
                if ref > -chain.link_radius:                       # the axis outside the boxes (module gsj_env.boxes)
                    worst_clearance = max(worst_clearance, abs(ref - full))
            n = len(segs)
            cost["clearance (margin 0.25)"].append(_per_call(lambda: [sim.segment_clearance(a, b, L) for a, b, L in segs], n, args.repeats))
            cost["clearance (margin 0.25), pybullet"].append(_per_call(
                lambda: [bullet.clearance(a, b, L, sim.margin) for a, b, L in segs], n, args.repeats))
            cost["clearance (bound 0.1)"].append(_per_call(lambda: [sim.segment_clearance(a, b, L, 0.1) for a, b, L in segs], n, args.repeats))
            A = np.array([a for a, _, _ in segs])
            B = np.array([b for _, b, _ in segs])
            assert np.array_equal(sim.segments_clearance(A, B), [sim.segment_clearance(a, b) for a, b, _ in segs])
            cost["clearance, the links at once (Sim.segments_clearance)"].append(
                _per_call(lambda: sim.segments_clearance(A, B), n, args.repeats))
            cost["collision test"].append(_per_call(lambda: [sim.segment_collides(a, b, L) for a, b, L in segs], n, args.repeats))
            cost["collision test (bound 0.01), pybullet"].append(_per_call(
                lambda: [bullet.clearance(a, b, L, COLLIDES_MARGIN) <= COLLISION_TOL for a, b, L in segs], n, args.repeats))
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
            tree = build_bvh(*suite.worlds[i].triangles())
            arrays = [(np.array(o), np.array(e)) for o, e in fans]
            for o, e in fans:
                got = np.array(sim.rays(o, e))
                ref = np.array([h[2] if h[0] >= 0 else 1.0 for h in pb.rayTestBatch(o, e, physicsClientId=bullet.c)])
                via_tree = bvh_rays(tree.tri, tree.box, tree.node, np.array(o), np.array(e))
                worst_tree = max(worst_tree, float(np.abs(got - via_tree).max()))
                d = np.abs(got - ref)
                worst = max(worst, float(d.max()))
                differing += int((d > 1e-9).sum())
                rays_seen += len(d)
            cost["13 rays (the Sim: boxes_rays)"].append(_per_call(lambda: [sim.rays(o, e) for o, e in fans], len(fans), args.repeats))
            cost["13 rays, a tree of the boxes' triangles (bvh_rays)"].append(_per_call(
                lambda: [bvh_rays(tree.tri, tree.box, tree.node, o, e).tolist() for o, e in arrays], len(fans), args.repeats))
            cost["13 rays, pybullet rayTestBatch"].append(_per_call(
                lambda: [pb.rayTestBatch(o, e, physicsClientId=bullet.c) for o, e in fans], len(fans), args.repeats))
            bullet.close()
    print(f"arm {args.arm}: {len(cost['collision test'])} worlds, the policy's links and fans, {args.repeats} repeats")
    print("| call | us per call (median over worlds) |")
    print("| --- | ---: |")
    for k, v in cost.items():
        print(f"| {k} | {statistics.median(v):.1f} |")
    print(f"clearances: gsj_env.boxes and pybullet differ by at most {worst_clearance:.2g} (axes outside the boxes)")
    print(f"rays: the Sim's and the tree's differ by at most {worst_tree:.2g}; the Sim's and pybullet's by at most "
          f"{worst:.2g} (box edges); {differing} of {rays_seen} "
          f"differ by more than 1e-9. COLLIDES_MARGIN = {COLLIDES_MARGIN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
