"""Write the example worlds of examples/ (deterministic: the same bytes on every run).

* ``pipe.obj``: an open tube of radius 0.45 around a witness configuration of the paper's arm (joint
  angles well inside its +/-25 deg box), ~2.6k triangles. Its target, the witness's tip:
  position 1.1046 -0.9718 4.7188, approach 0.3554 -0.3255 0.8762.
* ``bay.urdf`` with ``bay_walls.obj``: a static URDF whose collision mesh is concave (a tube of radius
  1.3 around the z axis with a shelf), marked ``concave="yes"`` so that pybullet keeps the triangles
  (without it pybullet would use the convex hull, and load_world warns: ConcaveMeshWarning). Its
  target is the tip pose of a second witness (BAY_BETA, BAY_GAMMA), written in suite.json.
* ``engine_bay.obj``: an engine-bay-like clutter of >= 100k triangles: an open-top box with closed
  spheres and capped hoses (cylinders) placed at random (seed 0), none closer than 0.08 to the link
  capsules of the same witness as pipe.obj (same target).
* ``suite.json``: a suite file of pipe.obj, bay.urdf and engine_bay.obj with their targets.
* ``pipe_path.json`` and ``pipe_path.csv``: a path for ``gsj follow`` in pipe.obj: the tip goes round a
  circle of radius PATH_RADIUS about the witness's tip, in the plane normal to its approach vector (held),
  PATH_POINTS waypoints from the witness's tip and back to it.

Usage: .venv/bin/python examples/make_examples.py [--out examples]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gsj_core import Chain, forward, joint_centres  # noqa: E402

#: the witness of pipe.obj and engine_bay.obj (radians), inside the paper's box
WITNESS_BETA = np.deg2rad([8.0, -6.0, 10.0, 7.0, -5.0])
WITNESS_GAMMA = np.deg2rad([5.0, 9.0, -4.0, 6.0, 8.0])
#: the witness of bay.urdf: a gentler bend, inside the bay's tube of radius 1.3
BAY_BETA = np.deg2rad([4.0, -3.0, 5.0, 3.0, -4.0])
BAY_GAMMA = np.deg2rad([3.0, 5.0, -2.0, 4.0, 3.0])
#: the example path in pipe.obj: a circle of this radius about the witness's tip, this many waypoints
PATH_RADIUS = 0.12
PATH_POINTS = 25


def tube(centres, radius, sides, rings_per_segment, before=0.0, after=0.0):
    """An open tube around a polyline (rings normal to the local tangent, transported frame)."""
    P = np.asarray(centres, float)
    t0 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    t1 = (P[-1] - P[-2]) / np.linalg.norm(P[-1] - P[-2])
    P = np.vstack(([P[0] - before * t0] if before > 0 else []) + [P] + ([P[-1] + after * t1] if after > 0 else []))
    pts = np.concatenate([a + np.linspace(0, 1, rings_per_segment, endpoint=False)[:, None] * (b - a)
                          for a, b in zip(P[:-1], P[1:])] + [P[-1:]])
    tang = np.gradient(pts, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.array([1.0, 0.0, 0.0]) if abs(tang[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = ref - ref @ tang[0] * tang[0]
    ang = 2 * np.pi * np.arange(sides) / sides
    verts = []
    for c, t in zip(pts, tang):
        u = u - u @ t * t
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        verts.append(c + radius * (np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v))
    verts = np.concatenate(verts)
    idx = np.arange(len(pts) * sides).reshape(len(pts), sides)
    a0, a1, b0, b1 = idx[:-1], np.roll(idx[:-1], -1, 1), idx[1:], np.roll(idx[1:], -1, 1)
    faces = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])
    return verts, faces


def uv_sphere(centre, radius, n_lon, n_lat):
    """A closed UV sphere (poles are single vertices)."""
    th = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    ph = 2 * np.pi * np.arange(n_lon) / n_lon
    ring = np.stack([np.sin(th)[:, None] * np.cos(ph), np.sin(th)[:, None] * np.sin(ph),
                     np.repeat(np.cos(th)[:, None], n_lon, 1)], -1).reshape(-1, 3)
    verts = np.vstack([[0, 0, 1], ring, [0, 0, -1]]) * radius + centre
    idx = 1 + np.arange(len(th) * n_lon).reshape(len(th), n_lon)
    nxt = np.roll(idx, -1, 1)
    faces = [np.stack([np.zeros(n_lon, int), idx[0], nxt[0]], 1)]
    faces.append(np.stack([idx[:-1], idx[1:], nxt[1:]], -1).reshape(-1, 3))
    faces.append(np.stack([idx[:-1], nxt[1:], nxt[:-1]], -1).reshape(-1, 3))
    faces.append(np.stack([np.full(n_lon, len(verts) - 1), nxt[-1], idx[-1]], 1))
    return verts, np.concatenate(faces)


def hose(a, b, radius, sides, rings):
    """A capped cylinder from a to b (closed: the caps are fans)."""
    v, f = tube(np.array([a, b]), radius, sides, rings)
    n = len(v)
    ca, cb = len(v), len(v) + 1
    k = np.arange(sides)
    cap_a = np.stack([np.full(sides, ca), (k + 1) % sides, k], 1)
    last = n - sides
    cap_b = np.stack([np.full(sides, cb), last + k, last + (k + 1) % sides], 1)
    return np.vstack([v, a, b]), np.concatenate([f, cap_a, cap_b])


def open_box(lo, hi):
    """Floor and four side walls of a box (no lid), two triangles per face."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    V = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], float)
    quads = [(0, 1, 2, 3), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    return V, np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])


def merge(parts):
    verts, faces, off = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + off)
        off += len(v)
    return np.concatenate(verts), np.concatenate(faces)


def write_obj(path, verts, faces, comment):
    with open(path, "w", newline="\n") as fh:
        fh.write(f"# {comment}\n")
        fh.write("".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in verts))
        fh.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))


def polyline_distance(points, poly):
    """Distance of each point to a polyline."""
    p = np.asarray(points, float)[:, None, :]
    a, b = poly[:-1][None], poly[1:][None]
    e = b - a
    t = np.clip(np.einsum("psk,psk->ps", p - a, e) / np.einsum("psk,psk->ps", e, e), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * e), axis=2).min(axis=1)


def engine_bay(witness, link_radius, min_triangles=100_000, gap=0.08, seed=0):
    rng = np.random.default_rng(seed)
    parts = [open_box((-1.6, -2.6, -0.6), (2.6, 1.6, 6.2))]
    count = len(parts[0][1])
    free = link_radius + gap
    while count < min_triangles:
        if rng.random() < 0.45:
            c = rng.uniform([-1.4, -2.4, 0.0], [2.4, 1.4, 6.0])
            r = rng.uniform(0.12, 0.4)
            if polyline_distance(c[None], witness)[0] - r < free:
                continue
            v, f = uv_sphere(c, r, 40, 21)
        else:
            a = rng.uniform([-1.4, -2.4, 0.0], [2.4, 1.4, 6.0])
            d = rng.normal(size=3)
            b = a + d / np.linalg.norm(d) * rng.uniform(0.4, 1.8)
            r = rng.uniform(0.04, 0.12)
            axis = a + np.linspace(0, 1, 60)[:, None] * (b - a)
            if polyline_distance(axis, witness).min() - r < free + 0.02:     # + the sampling's spacing
                continue
            v, f = hose(a, b, r, 32, 20)
        parts.append((v, f))
        count += len(f)
    return merge(parts)


def pipe_path(tip):
    """The waypoints (PATH_POINTS, 6) of pipe_path.*: x y z ax ay az, rounded to 6 decimals. The circle
    lies on the base's side of the witness's tip (its centre offset from the tip towards the base, in the
    plane normal to the approach), so that every waypoint is nearer the base than the witness's tip."""
    p, a = tip[:3, 3], tip[:3, 2]
    w = -(p - (p @ a) * a)
    w /= np.linalg.norm(w)                     # in the plane normal to a, towards the base
    v = np.cross(a, w)
    ang = np.linspace(0.0, 2.0 * np.pi, PATH_POINTS)
    centre = p + PATH_RADIUS * w
    pts = centre - PATH_RADIUS * (np.cos(ang)[:, None] * w + np.sin(ang)[:, None] * v)
    return np.round(np.hstack([pts, np.tile(a, (PATH_POINTS, 1))]), 6)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    chain = Chain.paper()
    witness = joint_centres(chain, WITNESS_BETA, WITNESS_GAMMA)
    tip = forward(chain, WITNESS_BETA, WITNESS_GAMMA)[-1]
    target = [round(float(x), 4) for x in np.concatenate([tip[:3, 3], tip[:3, 2]])]

    v, f = tube(witness, 0.45, 20, 4, before=0.6, after=0.6)
    write_obj(out / "pipe.obj", v, f, "an open tube of radius 0.45 around a witness of the paper's arm (make_examples.py)")

    wv, wf = tube(np.array([[0, 0, -0.5], [0, 0, 5.5]]), 1.3, 64, 24)
    shelf = open_box((-1.2, 0.3, 2.0), (-0.5, 1.1, 2.1))
    v, f = merge([(wv, wf), shelf])
    write_obj(out / "bay_walls.obj", v, f, "a tube of radius 0.9 with a shelf: concave (make_examples.py)")
    (out / "bay.urdf").write_text(
        '<?xml version="1.0"?>\n'
        '<!-- a static bay: its collision mesh is concave, so it says concave="yes" (make_examples.py) -->\n'
        '<robot name="bay">\n  <link name="walls">\n'
        '    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>\n'
        '    <visual><geometry><mesh filename="bay_walls.obj"/></geometry></visual>\n'
        '    <collision concave="yes"><geometry><mesh filename="bay_walls.obj"/></geometry></collision>\n'
        '  </link>\n</robot>\n', newline="\n")

    v, f = engine_bay(witness, float(chain.link_radius))
    write_obj(out / "engine_bay.obj", v, f, f"an engine-bay-like clutter, {len(f)} triangles (make_examples.py)")

    bay_tip = forward(chain, BAY_BETA, BAY_GAMMA)[-1]
    bay_pose = [[round(float(x), 6) for x in row] for row in bay_tip]
    suite = {"name": "examples", "worlds": [
        {"world": "pipe.obj", "target": target, "name": "pipe"},
        {"world": "bay.urdf", "pose": bay_pose, "name": "bay"},
        {"world": "engine_bay.obj", "target": target, "name": "engine-bay"}]}
    (out / "suite.json").write_text(json.dumps(suite, indent=1) + "\n", newline="\n")
    rows = pipe_path(tip)
    body = ",\n".join("    [" + ", ".join(f"{x:.6f}" for x in r) + "]" for r in rows)
    (out / "pipe_path.json").write_text('{"waypoints": [\n' + body + "\n]}\n", newline="\n")
    (out / "pipe_path.csv").write_text("x,y,z,ax,ay,az\n" + "".join(",".join(f"{x:.6f}" for x in r) + "\n"
                                                                    for r in rows), newline="\n")
    print("target of pipe.obj and engine_bay.obj:", " ".join(f"{x:g}" for x in target))
    return 0


if __name__ == "__main__":
    sys.exit(main())
