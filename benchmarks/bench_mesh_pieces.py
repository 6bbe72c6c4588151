"""Where a capsule query against a dense mesh spends its time, and what splitting it into pieces buys.

A straight pipe (radius ``--radius``, 6 m, open) triangulated at each ``--triangles`` count; capsules of
the paper's links (length 1, radius 0.2) at random positions near the wall (axis offset 0.2-0.36 from the
pipe's axis, random tilt up to 45 deg: seed 0). Per query, in one process on one core, medians:

* ``exact``: the whole mesh as one concave triangle mesh in pybullet (what gsj_env.sim did before
  gsj_env.meshbvh);
* ``pieces``: the triangles binned into cubes of ``--cell`` by centroid, each bin's vertices one convex
  hull (a superset of its triangles, so distances are never larger: conservative), 64 hulls per
  multibody; a query asks pybullet's broadphase for the hulls whose boxes meet the capsule's box
  (getOverlappingObjects) and calls getClosestPoints once per overlapped multibody.

For each: us/query at margins 0.05 and 0.25, the getClosestPoints calls per query, and for ``pieces`` the
largest amount by which it reads below ``exact`` over the same queries where ``exact`` clears (> 0.001),
and how often it reads above ``exact`` (never, if conservative).

Usage: .venv/bin/python benchmarks/bench_mesh_pieces.py [--triangles 10000 100000 1000000] [--cell 0.06]
       [--queries 100]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402

LINKS = 64


def straight_pipe(triangles: int, radius: float, z0=-0.5, z1=5.5):
    """An open pipe along z of about ``triangles`` faces (near-square quads)."""
    h = np.sqrt(2 * np.pi * radius * (z1 - z0) / (triangles / 2))
    sides = max(8, int(round(2 * np.pi * radius / h)))
    rings = max(2, int(round(triangles / 2 / sides)) + 1)
    a = 2 * np.pi * np.arange(sides) / sides
    z = np.linspace(z0, z1, rings)
    V = np.stack([np.broadcast_to(radius * np.cos(a), (rings, sides)), np.broadcast_to(radius * np.sin(a), (rings, sides)),
                  np.broadcast_to(z[:, None], (rings, sides))], -1).reshape(-1, 3)
    idx = np.arange(rings * sides).reshape(rings, sides)
    a0, a1, b0, b1 = idx[:-1], np.roll(idx[:-1], -1, 1), idx[1:], np.roll(idx[1:], -1, 1)
    return V, np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])


def cell_pieces(V, F, cell: float) -> list:
    """The vertices of the triangles of each cube of side ``cell`` (binned by centroid)."""
    key = np.floor(V[F].mean(axis=1) / cell).astype(np.int64)
    _, lab = np.unique(key, axis=0, return_inverse=True)
    lab = lab.reshape(-1)
    order = np.argsort(lab, kind="stable")
    starts = np.flatnonzero(np.r_[True, lab[order][1:] != lab[order][:-1]])
    ends = np.r_[starts[1:], len(order)]
    return [V[np.unique(F[order[s:e]].ravel())] for s, e in zip(starts, ends)]


def build_exact(c, V, F):
    if len(V) <= 20000:
        col = pb.createCollisionShape(pb.GEOM_MESH, vertices=V.tolist(), indices=F.ravel().tolist(),
                                      flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
    else:
        fd, path = tempfile.mkstemp(suffix=".obj")
        with os.fdopen(fd, "w") as fh:
            fh.write("".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in V))
            fh.write("".join(f"f {a + 1} {b + 1} {d + 1}\n" for a, b, d in F))
        col = pb.createCollisionShape(pb.GEOM_MESH, fileName=path, flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
        os.unlink(path)
    body = pb.createMultiBody(0, col, -1, physicsClientId=c)
    pb.changeDynamics(body, -1, collisionMargin=0.0, physicsClientId=c)
    return [body]


def build_pieces(c, pieces):
    centres = np.array([p.mean(axis=0) for p in pieces])
    order = np.lexsort((centres[:, 0], centres[:, 1], np.floor(centres[:, 2] / 0.3)))   # spatially local groups
    pieces = [pieces[i] for i in order]
    bodies = []
    for k in range(0, len(pieces), LINKS + 1):
        cols = [pb.createCollisionShape(pb.GEOM_MESH, vertices=g.tolist(), physicsClientId=c) for g in pieces[k:k + LINKS + 1]]
        m = len(cols) - 1
        b = pb.createMultiBody(0, cols[0], -1, linkMasses=[0] * m, linkCollisionShapeIndices=cols[1:],
                               linkVisualShapeIndices=[-1] * m, linkPositions=[[0, 0, 0]] * m,
                               linkOrientations=[[0, 0, 0, 1]] * m, linkInertialFramePositions=[[0, 0, 0]] * m,
                               linkInertialFrameOrientations=[[0, 0, 0, 1]] * m, linkParentIndices=[0] * m,
                               linkJointTypes=[pb.JOINT_FIXED] * m, linkJointAxis=[[0, 0, 1]] * m, physicsClientId=c)
        for link in range(-1, m):
            pb.changeDynamics(b, link, collisionMargin=0.0, physicsClientId=c)
        bodies.append(b)
    return bodies


def queries(c, cap, bodies, poses, margin, broadphase):
    bset = set(bodies)
    out, calls, ts = [], [], []
    for pos, orn in poses:
        t = time.perf_counter()
        pb.resetBasePositionAndOrientation(cap, pos, orn, physicsClientId=c)
        if broadphase:
            lo, hi = pb.getAABB(cap, physicsClientId=c)
            ov = pb.getOverlappingObjects([x - margin for x in lo], [x + margin for x in hi], physicsClientId=c) or []
            hit = {b for b, _ in ov if b in bset}
        else:
            hit = bodies
        best = margin
        for b in hit:
            for pt in pb.getClosestPoints(cap, b, margin, physicsClientId=c):
                best = min(best, pt[8])
        ts.append(time.perf_counter() - t)
        out.append(best)
        calls.append(len(hit))
    return np.array(out), float(np.median(ts) * 1e6), float(np.mean(calls))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--triangles", type=int, nargs="+", default=[10000, 100000, 1000000])
    ap.add_argument("--cell", type=float, default=0.06)
    ap.add_argument("--radius", type=float, default=0.55)
    ap.add_argument("--queries", type=int, default=100)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    poses = []
    for _ in range(args.queries):
        ang = rng.uniform(0, 2 * np.pi)
        off = rng.uniform(0.2, 0.36)
        tilt, az = rng.uniform(0, np.pi / 4), rng.uniform(0, 2 * np.pi)
        q = pb.getQuaternionFromEuler([tilt * np.cos(az), tilt * np.sin(az), 0.0])
        poses.append(([off * np.cos(ang), off * np.sin(ang), rng.uniform(1.0, 4.0)], q))
    print("| triangles | kind | pieces | build s | margin | us/query | calls/query | max error | error > 0 |")
    print("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for tri in args.triangles:
        V, F = straight_pipe(tri, args.radius)
        c = pb.connect(pb.DIRECT)
        cap = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_CAPSULE, radius=0.2, height=1.0, physicsClientId=c),
                                 -1, basePosition=[0, 0, -100], physicsClientId=c)
        t = time.perf_counter()
        exact = build_exact(c, V, F)
        t_exact = time.perf_counter() - t
        t = time.perf_counter()
        pcs = cell_pieces(V, F, args.cell)
        pieces = build_pieces(c, pcs)
        t_pieces = time.perf_counter() - t
        for b in exact + pieces:                       # each kind queried alone: park the other far away
            pb.resetBasePositionAndOrientation(b, [0, 0, 1000], [0, 0, 0, 1], physicsClientId=c)
        pb.performCollisionDetection(physicsClientId=c)
        for margin in (0.05, 0.25):
            res = {}
            for kind, bodies, broad in (("exact", exact, False), ("pieces", pieces, True)):
                for b in bodies:
                    pb.resetBasePositionAndOrientation(b, [0, 0, 0], [0, 0, 0, 1], physicsClientId=c)
                pb.performCollisionDetection(physicsClientId=c)
                res[kind] = queries(c, cap, bodies, poses, margin, broad)
                for b in bodies:
                    pb.resetBasePositionAndOrientation(b, [0, 0, 1000], [0, 0, 0, 1], physicsClientId=c)
                pb.performCollisionDetection(physicsClientId=c)
            d_exact = res["exact"][0]
            for kind, n, build in (("exact", 1, t_exact), ("pieces", len(pcs), t_pieces)):
                d, us, calls = res[kind]
                free = d_exact > 1e-3                  # errors where the link clears (penetration depths differ)
                err = (d_exact - d)[free]
                print(f"| {len(F)} | {kind} | {n} | {build:.1f} | {margin} | {us:.0f} | {calls:.1f} | "
                      f"{err.max() if err.size else 0.0:.2e} | {int((err < -1e-9).sum())} |", flush=True)
        pb.disconnect(c)
    return 0


if __name__ == "__main__":
    sys.exit(main())
