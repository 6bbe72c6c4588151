"""Path planners on path suites (issue 12): how many paths each method follows, how smoothly, at what cost;
and the paper's Section 4 paths (how far each method follows each direction).

Suites (``--suites``):

* ``heldout``, ``heldout-hard``: gsj_env's held-out path suites (insertion paths along procedural tunnels,
  10 waypoints, a continuous witness path for each);
* ``pipes``: pipes the project never saw, made here (``unseen_pipes``): for each k, joint angles
  ``q_t = q_mid + (t - 7) dq`` (t = 0..14, seeds ``[2612, k]``; q_mid within 0.6 of the paper's box, every
  joint moving at most 0.7 deg a waypoint), a tube (triangle mesh, read back through ``load_world`` like a
  user's .obj) of radius link radius + the witnesses' largest deviation + 0.03 around the middle
  configuration's joint polyline; a pipe is kept only when every witness configuration clears it
  (pybullet), so every waypoint is solvable with a continuous witness path.

A path counts as **followed** when every waypoint is solved (collision-free, in the joint box, position
and approach met; verified by ``Problem.evaluate``) and no joint moves more than 5 deg between consecutive
waypoints (``agents.paths.MAX_STEP_DEG``). Columns: followed, all solved (steps ignored), mean completed
fraction (waypoints solved in order from the first), median of the largest joint step, median time and
queries a waypoint (whole path / W), and for continuation the median time a waypoint after the start
planner (``info["start_ms"]`` taken off).

``--paper``: the lines along +-x, +-y, +-z from the Section 4.1 pose in its 0.55 cylinder (up to
``--travel``, step ``--step``) and the circle both ways (up to ``--arc`` deg, step 1 deg): per method the
extent followed (all waypoints solved and every step <= 5 deg from the start), and the bound no method can
pass: the first waypoint whose last link (fixed by the target, Eq. 4) touches the cylinder or which is
out of reach (gsj_env.worlds.check_reach). ``--png`` draws the extents (docs/img/paths_paper.png).

Usage: .venv/bin/python benchmarks/bench_paths.py [--suites heldout heldout-hard pipes] [--methods continuation,independent]
       [--limit N] [--pipes 16] [--paper] [--travel 1.0] [--step 0.01] [--arc 60] [--png FILE] [--json FILE]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from gsj_core import Chain, forward  # noqa: E402
from gsj_env import Problem  # noqa: E402
from gsj_env.sim import COLLISION_TOL  # noqa: E402
from gsj_env.worlds import check_reach, load_world, paper_world, path_suite  # noqa: E402

from agents.paths import MAX_STEP_DEG, build_path_planners  # noqa: E402

PIPE_POINTS = 15
PIPE_STEP_DEG = 0.7
#: the tube's radius beyond the link radius and the witnesses' largest deviation
PIPE_CLEARANCE = 0.03


def _tube_writer():
    spec = importlib.util.spec_from_file_location("make_examples", os.path.join(ROOT, "examples", "make_examples.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.tube, mod.write_obj


def _joints(chain, q):
    F = forward(chain, q[..., :chain.n], q[..., chain.n:])
    J = F[..., :3, 3].copy()
    J[..., 0, :] = 0.0
    return F[..., -1, :, :], J


def _polyline_distance(points, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    out = []
    for p in points:
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        out.append(np.linalg.norm(a + t[:, None] * ab - p, axis=1).min())
    return np.array(out)


def unseen_pipes(count: int, folder: str):
    """(world, poses, witness joints) of the pipes of the module doc (kept ones only) and how many were made."""
    chain = Chain.paper()
    tube, write_obj = _tube_writer()
    lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
    hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
    out, made, k = [], 0, 0
    while len(out) < count and made < 4 * count:
        rng = np.random.default_rng([2612, k])
        k += 1
        made += 1
        q_mid = rng.uniform(0.6 * lo, 0.6 * hi)
        d = rng.standard_normal(2 * chain.n)
        dq = np.deg2rad(PIPE_STEP_DEG) * d / np.abs(d).max()
        ts = np.arange(PIPE_POINTS) - (PIPE_POINTS - 1) / 2
        qs = q_mid[None] + ts[:, None] * dq[None]
        poses, J = _joints(chain, qs)
        _, mid = _joints(chain, q_mid)
        dev = max(_polyline_distance(j[1:], mid).max() for j in J)
        radius = float(chain.link_radius) + dev + PIPE_CLEARANCE
        v, f = tube(mid, radius, 20, 4, before=0.6, after=0.6)
        path = os.path.join(folder, f"pipe_{k - 1}.obj")
        write_obj(path, v, f, "bench_paths.py unseen pipe")
        world = load_world(path, poses[0], chain=chain)
        with Problem(world) as prob:
            clear = min(prob.check(j).clearance.min() for j in J)
        if clear > 0.005:
            out.append((world, poses, J))
    return out, made


def _suite(name, limit, folder, pipes):
    if name == "pipes":
        items, made = unseen_pipes(pipes, folder)
        print(f"pipes: {len(items)} kept of {made} made (every witness configuration clear)", flush=True)
        return [(f"pipe_{i}", w, p) for i, (w, p, _) in enumerate(items)]
    s = path_suite(name)
    n = len(s) if limit is None else min(limit, len(s))
    return [(s[i].name, s[i], s[i].path) for i in range(n)]


def run_suite(name, items, planners, seed):
    rows = {p.name: [] for p in planners}
    for label, world, poses in items:
        with Problem(world) as prob:
            for p in planners:                      # interleaved: every method on a path before the next path
                r = p.follow(prob, poses, seed=seed)
                W = r.n_waypoints
                start_ms = float(r.info.get("start_ms", 0.0))
                rows[p.name].append({"path": label, "followed": r.followed(), "success": bool(r.success),
                                     "completed": r.completed / W, "max_step": r.max_joint_step_deg,
                                     "ms_wp": r.ms_per_waypoint, "q_wp": r.queries_per_waypoint,
                                     "ms_wp_after_start": (r.solve_ms - start_ms) / W, "reason": r.reason})
    return rows


def print_suite(name, rows):
    print(f"\n{name}")
    print(f"{'method':<14}{'paths':>6}{'followed':>10}{'all solved':>12}{'completed':>11}{'max step':>10}"
          f"{'ms/wp':>8}{'ms/wp cont.':>13}{'queries/wp':>12}")
    md = []
    for m, rs in rows.items():
        n = len(rs)
        fol = 100 * np.mean([r["followed"] for r in rs])
        suc = 100 * np.mean([r["success"] for r in rs])
        comp = 100 * np.mean([r["completed"] for r in rs])
        step = np.median([r["max_step"] for r in rs])
        ms = np.median([r["ms_wp"] for r in rs])
        msc = np.median([r["ms_wp_after_start"] for r in rs])
        q = np.median([r["q_wp"] for r in rs])
        cont = f"{msc:.1f}" if m.startswith("continuation") else "-"
        print(f"{m:<14}{n:>6}{fol:>9.1f}%{suc:>11.1f}%{comp:>10.1f}%{step:>10.2f}{ms:>8.1f}{cont:>13}{q:>12.0f}")
        md.append(f"| {name} ({n}) | {m} | {fol:.1f}% | {suc:.1f}% | {comp:.1f}% | {step:.2f} | {ms:.1f} | {cont} | {q:.0f} |")
    return md


# ------------------------------------------------------------------------------------------ the paper's paths
#: the paper's constant distances (docs/paper.md, "The paths"): how far the followed configuration stays inside
#: the joint box, and inside the box and the Section 4.1 cylinder (best start combination; None: not stated)
PAPER_CONSTANT = {"+x": (0.001, None), "-x": (0.734, 0.174), "+y": (0.433, 0.039), "-y": (0.0, 0.0), "+z": (0.006, None),
                  "-z": (0.118, 0.029), "circle +": (1.1, 1.1), "circle -": (5.8, 5.8)}


def paper_paths(travel, step, arc):
    """name -> (parameter values, poses) from the Section 4.1 pose: lines +-x, +-y, +-z, the circle both ways."""
    pose0 = np.asarray(paper_world().target, float)
    out = {}
    s = np.arange(0.0, travel + 1e-9, step)
    for axis, name in enumerate("xyz"):
        for sign in (1.0, -1.0):
            P = np.repeat(pose0[None], len(s), axis=0)
            P[:, axis, 3] += sign * s
            out[f"{'+' if sign > 0 else '-'}{name}"] = (s, P)
    p5 = pose0[:3, 3]
    rho, phi0 = math.hypot(p5[0], p5[1]), math.atan2(p5[1], p5[0])
    deg = np.arange(0.0, arc + 1e-9, 1.0)
    for sign, name in ((1.0, "circle +"), (-1.0, "circle -")):
        P = np.repeat(pose0[None], len(deg), axis=0)
        P[:, 0, 3] = rho * np.cos(phi0 + sign * np.radians(deg))
        P[:, 1, 3] = rho * np.sin(phi0 + sign * np.radians(deg))
        out[name] = (deg, P)
    return out


def bound_of(prob, s, poses):
    """The first parameter value with no solution for any method: link n touches a wall, or out of reach."""
    chain = prob.chain
    for k, T in enumerate(poses):
        try:
            check_reach(chain, T)
        except ValueError:
            return float(s[k]), "out of reach"
        tip = prob.tip_for(T)
        prob.use_tip(tip)
        if prob.tip_clearance <= COLLISION_TOL:
            return float(s[k]), f"link {chain.n} (fixed by the target) touches the cylinder"
    return None, "none within the scan"


def followed_extent(r, s):
    ok = np.asarray(r.waypoint_success, bool)
    steps = np.r_[0.0, np.nan_to_num(r.joint_steps_deg, nan=np.inf)]
    good = ok & (steps <= MAX_STEP_DEG)
    k = int(np.argmin(good)) if not good.all() else len(good)
    return float(s[k - 1]) if k > 0 else None


def run_paper(planners, seed, travel, step, arc):
    world = paper_world()
    out = {}
    with Problem(world) as prob:
        for name, (s, poses) in paper_paths(travel, step, arc).items():
            bound, why = bound_of(prob, s, poses)
            row = {"bound": bound, "bound_reason": why, "methods": {}, "constant": PAPER_CONSTANT.get(name)}
            for p in planners:
                t0 = time.perf_counter()
                r = p.follow(prob, poses, seed=seed)
                row["methods"][p.name] = {"extent": followed_extent(r, s), "solved": int(r.waypoint_success.sum()),
                                          "waypoints": len(s), "reason": r.reason,
                                          "seconds": time.perf_counter() - t0}
            out[name] = row
            print(f"{name:<10} bound {bound} ({why})", flush=True)
            for m, v in row["methods"].items():
                print(f"    {m:<14} followed to {v['extent']}; {v['solved']}/{v['waypoints']} waypoints solved; "
                      f"{v['seconds']:.1f} s; {v['reason'][:160]}", flush=True)
    return out


def draw_paper(res, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(res)
    methods = list(next(iter(res.values()))["methods"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [3, 1]})
    labelled = [False]
    for ax, group in ((axes[0], [n for n in names if not n.startswith("circle")]),
                      (axes[1], [n for n in names if n.startswith("circle")])):
        y = np.arange(len(group))
        h = 0.8 / (len(methods) + 1)
        for j, m in enumerate(methods):
            vals = [res[n]["methods"][m]["extent"] or 0.0 for n in group]
            ax.barh(y + j * h, vals, height=h, label=m)
        bounds = [res[n]["bound"] for n in group]
        for k, (yy, b) in enumerate(zip(y, bounds)):
            if b is not None:
                ax.plot([b, b], [yy - 0.1, yy + 0.8], "k--", lw=1.0)
            const = PAPER_CONSTANT.get(group[k], (None, None))[1]
            if const is not None:
                ax.plot([const], [yy + 0.35], "kx", ms=7,
                        label=None if labelled[0] else "constant distances (also in the cylinder; docs/paper.md)")
                labelled[0] = True
        ax.set_yticks(y + 0.4 - h / 2)
        ax.set_yticklabels(group)
        ax.invert_yaxis()
    axes[0].set_xlabel("distance followed from the Section 4.1 pose")
    axes[1].set_xlabel("arc followed (deg)")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.suptitle("The paper's paths in its 0.55 cylinder: how far each method follows (every joint step <= 5 deg); "
                 "dashed: link n touches the cylinder / out of reach", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"picture {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suites", nargs="*", default=["heldout", "heldout-hard", "pipes"])
    ap.add_argument("--methods", default="continuation,independent")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--pipes", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--travel", type=float, default=1.0)
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--arc", type=float, default=60.0)
    ap.add_argument("--png", default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--redraw", default=None, metavar="JSON", help="only draw --png from the paper part of a --json file")
    args = ap.parse_args(argv)
    if args.redraw:
        with open(args.redraw) as fh:
            draw_paper(json.load(fh)["paper"], args.png)
        return 0
    planners = build_path_planners(args.methods)
    print(f"load average {os.getloadavg()}", flush=True)
    out, md = {}, []
    with tempfile.TemporaryDirectory() as folder:
        for name in args.suites:
            items = _suite(name, args.limit, folder, args.pipes)
            t0 = time.perf_counter()
            rows = run_suite(name, items, planners, args.seed)
            md += print_suite(name, rows)
            print(f"({time.perf_counter() - t0:.0f} s)", flush=True)
            out[name] = rows
    if md:
        print("\n| suite | method | followed | all solved | completed | max step (deg, median) | ms/waypoint | "
              "ms/waypoint after the start | queries/waypoint |")
        print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        print("\n".join(md))
    if args.paper:
        out["paper"] = run_paper(planners, args.seed, args.travel, args.step, args.arc)
        if args.png:
            draw_paper(out["paper"], args.png)
    print(f"load average {os.getloadavg()}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
