"""User meshes against the built-in box worlds: solve time per target, per collision query and per ray.

For each of the first ``--worlds`` worlds of a built-in suite (default heldout) the tunnel's centreline
and ring radii (``World.centreline``, ``World.radius``) are swept into a smooth open pipe, triangulated at
each ``--triangles`` count (rings x sides chosen for near-square faces), written to a temporary .obj and
loaded with ``load_world`` at the suite's target (the path a user takes). Pipes whose own witness
collides are skipped (the smooth pipe is not the box tunnel). Then, in one process on one core, per world
and per kind (``boxes`` = the built-in world itself, ``pipe-<F>`` = the pipe of F triangles):

* ``ms/target``: ``Planner.plan`` time of each ``--methods`` planner (its ``solve_ms``; the median of
  ``--plan-repeats`` plans with the same seed), median over the worlds, with its success rate and
  queries / rays per target;
* ``us/query``: one clearance query (``Problem.segment_clearance`` over the witness's links, repeated);
* ``us/ray``: one ray of the observation's fans (``Problem.observe`` at the first section, repeated).

Interleaved: each world runs every kind in turn before the next world, so drifts of the shared machine
hit all kinds alike. Prints a Markdown table (benchmarks/README.md).

Usage: .venv/bin/python benchmarks/bench_mesh.py [--suite heldout] [--worlds 5]
       [--triangles 10000 100000 1000000] [--methods policy-search,oracle] [--repeats 30] [--plan-repeats 1]
       [--json out.json]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from agents.cli_args import build_planners  # noqa: E402
from gsj_env import Problem  # noqa: E402
from gsj_env import worlds as W  # noqa: E402


def pipe_mesh(centreline, radius, triangles: int, pad: float = 0.0):
    """An open pipe swept along a polyline (parallel-transported frames), about ``triangles`` faces.

    Parameters
    ----------
    centreline : numpy.ndarray
        (M, 3) stations.
    radius : numpy.ndarray
        (M,) radius at each station (interpolated by arc length), plus ``pad``.
    triangles : int
        Target face count (2 per quad; rings x sides with near-square quads).
    pad : float

    Returns
    -------
    tuple of numpy.ndarray
        Vertices (V, 3), faces (F, 3).
    """
    c = np.asarray(centreline, float)
    r = np.asarray(radius, float) + pad
    seg = np.linalg.norm(np.diff(c, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    length, mean_r = float(s[-1]), float(r.mean())
    # quads of side ~ h: rings * sides = triangles / 2, sides = 2 pi r / h, rings = length / h
    h = np.sqrt(2 * np.pi * mean_r * length / (triangles / 2))
    sides = max(8, int(round(2 * np.pi * mean_r / h)))
    rings = max(2, int(round(triangles / 2 / sides)) + 1)
    t = np.linspace(0.0, length, rings)
    p = np.stack([np.interp(t, s, c[:, k]) for k in range(3)], axis=1)
    rr = np.interp(t, s, r)
    tang = np.gradient(p, axis=0)
    tang /= np.linalg.norm(tang, axis=1)[:, None]
    u = np.empty_like(p)
    ref = np.array([1.0, 0.0, 0.0]) if abs(tang[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u[0] = ref - tang[0] @ ref * tang[0]
    u[0] /= np.linalg.norm(u[0])
    for k in range(1, rings):                                  # parallel transport of the normal
        x = u[k - 1] - tang[k] @ u[k - 1] * tang[k]
        u[k] = x / np.linalg.norm(x)
    v = np.cross(tang, u)
    a = 2 * np.pi * np.arange(sides) / sides
    verts = (p[:, None] + rr[:, None, None] * (np.cos(a)[None, :, None] * u[:, None] +
                                               np.sin(a)[None, :, None] * v[:, None])).reshape(-1, 3)
    idx = np.arange(rings * sides).reshape(rings, sides)
    a0, a1 = idx[:-1], np.roll(idx[:-1], -1, axis=1)
    b0, b1 = idx[1:], np.roll(idx[1:], -1, axis=1)
    faces = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])
    return verts, faces


def write_obj(path, verts, faces) -> None:
    """A Wavefront .obj of a triangle mesh."""
    with open(path, "w") as fh:
        fh.write("".join(f"v {x:.7f} {y:.7f} {z:.7f}\n" for x, y, z in verts))
        fh.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))


def per_query_us(prob, joints, repeats=30):
    rows = np.asarray(joints, float)
    n = prob.chain.n
    t = time.perf_counter()
    for _ in range(repeats):
        for k in range(n):
            prob.segment_clearance(rows[k].tolist(), rows[k + 1].tolist(), k + 1)
    return (time.perf_counter() - t) / (repeats * n) * 1e6


def per_ray_us(prob, repeats=30):
    J = prob.start()
    s = prob.sections[0]
    r0 = prob.ray_count
    t = time.perf_counter()
    for _ in range(repeats):
        prob.observe(s, J)
    dt = time.perf_counter() - t
    return dt / max(prob.ray_count - r0, 1) * 1e6


def measure(world, planners, seed, repeats=30, plan_repeats=1):
    out = {}
    with Problem(world) as prob:
        witness = world.witness
        out["us_query"] = per_query_us(prob, witness, repeats)
        out["us_ray"] = per_ray_us(prob, repeats)
        for pl in planners:
            runs = []
            for _ in range(plan_repeats):            # the same seed: the same plan, timed again
                prob.reset_counts()
                runs.append(pl.plan(prob, seed=seed))
            res = runs[0]
            out[pl.name] = {"ms": float(np.median([r.solve_ms for r in runs])), "success": bool(res.success),
                            "queries": res.queries, "rays": res.rays}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="heldout")
    ap.add_argument("--worlds", type=int, default=5)
    ap.add_argument("--triangles", type=int, nargs="+", default=[10000, 100000, 1000000])
    ap.add_argument("--methods", default="policy-search,oracle")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=30, help="repetitions of the per-query / per-ray timings")
    ap.add_argument("--plan-repeats", type=int, default=1, help="plans per planner and world (median time)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    planners = build_planners(args.methods)
    suite = W.suite(args.suite)
    kinds = ["boxes"] + [f"pipe-{f}" for f in args.triangles]
    rows = {k: [] for k in kinds}
    load_s = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(min(args.worlds, len(suite))):
            box = suite[i]
            rows["boxes"].append(measure(box, planners, args.seed, args.repeats, args.plan_repeats))
            for f in args.triangles:
                v, fc = pipe_mesh(box.centreline, box.radius, f)
                path = os.path.join(tmp, f"pipe{i}_{f}.obj")
                write_obj(path, v, fc)
                t = time.perf_counter()
                try:
                    world = W.load_world(path, box.target)
                except ValueError as exc:
                    print(f"world {i} pipe-{f}: skipped ({exc})", file=sys.stderr)
                    continue
                world = replace(world, witness=box.witness)
                load_s[f"pipe-{f}"].append(time.perf_counter() - t)
                with Problem(world) as prob:
                    if prob.check(box.witness).collides:
                        print(f"world {i} pipe-{f}: skipped (the witness touches the smooth pipe)", file=sys.stderr)
                        continue
                rows[f"pipe-{f}"].append(measure(world, planners, args.seed, args.repeats, args.plan_repeats))
            print(f"world {i} done", file=sys.stderr, flush=True)
    names = [p.name for p in planners]
    lines = ["| world | worlds | load s | us/query | us/ray | " + " | ".join(f"{n} ms/target (success, queries, rays)" for n in names) + " |",
             "| --- | ---: | ---: | ---: | ---: | " + " | ".join("---:" for _ in names) + " |"]
    summary = {}
    for k in kinds:
        rs = rows[k]
        if not rs:
            continue
        cells = []
        summary[k] = {"worlds": len(rs), "us_query": float(np.median([r["us_query"] for r in rs])),
                      "us_ray": float(np.median([r["us_ray"] for r in rs])),
                      "load_s": float(np.median(load_s[k])) if load_s[k] else None}
        for n in names:
            ms = float(np.median([r[n]["ms"] for r in rs]))
            succ = float(np.mean([r[n]["success"] for r in rs]))
            q = float(np.median([r[n]["queries"] for r in rs]))
            ry = float(np.median([r[n]["rays"] for r in rs]))
            summary[k][n] = {"ms": ms, "success": succ, "queries": q, "rays": ry}
            cells.append(f"{ms:.1f} ({100 * succ:.0f}%, {q:.0f}, {ry:.0f})")
        ld = "-" if summary[k]["load_s"] is None else f"{summary[k]['load_s']:.1f}"
        lines.append(f"| {k} | {len(rs)} | {ld} | {summary[k]['us_query']:.0f} | {summary[k]['us_ray']:.1f} | "
                     + " | ".join(cells) + " |")
    print("\n".join(lines))
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
