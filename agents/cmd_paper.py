"""``gsj paper``: reproduce Section 4 of Lou et al. 2021 (Figures 8-13) and check the paper's claims.

Writes into ``--out DIR``:

* ``fig08_distances.png``  Figure 8: the distance combinations that pass Eq. (10)-(16) and the joint box
* ``fig09_lv4_sweep.png``  Figure 9: l_v4 swept, configurations (3D, radial profile) and joint angles
* ``fig10_path_x.png``, ``fig11_path_y.png``, ``fig12_path_z.png``  Figures 10-12: straight-line paths
* ``fig13_circle.png``     Figure 13: the circle path
* ``summary.json``         every measured number (see agents.paper.reproduce) and the claims
* ``claims.md``            the table of the paper's claims beside the measured values
* ``data.npz``             the arrays behind the pictures

The computations are in :mod:`agents.paper`; this module parses arguments, draws and writes.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np

from .errors import UserError

#: files written into --out, in order
OUTPUTS = ("fig08_distances.png", "fig09_lv4_sweep.png", "fig10_path_x.png", "fig11_path_y.png",
           "fig12_path_z.png", "fig13_circle.png", "summary.json", "claims.md", "data.npz")

MAX_STEP = 0.05


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "paper", help="reproduce the paper's Section 4 (Figures 8-13) and check its claims",
        description="Recompute Section 4 of Lou et al. (2021) for the paper's arm, pose and distances: Figure 8 "
                    "(distance combinations satisfying Eq. 10-16 in the narrow space), Figure 9 (l_v4 sweep), "
                    "Figures 10-12 (x, y, z paths), Figure 13 (circle path); writes PNGs, summary.json, "
                    "claims.md and data.npz.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--step", type=float, default=None, metavar="S",
                   help="grid step of the Figure 8 distances (default 0.005, coarse)")
    g.add_argument("--paper-step", action="store_true",
                   help="use the paper's step 0.001 for Figure 8 (about 2e9 candidates: tens of minutes)")
    p.add_argument("--path-step", type=float, default=0.001, metavar="S",
                   help="spacing of the straight-line paths (default 0.001)")
    p.add_argument("--max-travel", type=float, default=1.0, metavar="L",
                   help="how far the straight-line paths are followed each way (default 1.0)")
    p.add_argument("--circle-step", type=float, default=0.1, metavar="DEG",
                   help="spacing of the circle path in degrees (default 0.1)")
    p.add_argument("--dpi", type=int, default=90, help="resolution of the PNGs (default 90)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def _check_args(args):
    from .paper import DEFAULT_STEP, PAPER_STEP
    step = PAPER_STEP if args.paper_step else (DEFAULT_STEP if args.step is None else args.step)
    for name, value, hi in (("--step", step, MAX_STEP), ("--path-step", args.path_step, 0.1),
                            ("--max-travel", args.max_travel, 5.0), ("--circle-step", args.circle_step, 10.0)):
        if not np.isfinite(value) or value <= 0 or value > hi:
            raise UserError(f"{name}: expected a number in (0, {hi:g}], got {value:g}")
    if step < 1e-4:
        raise UserError(f"--step: {step:g} is finer than 1e-4; the candidates grow like step^-5 "
                        "(0.001 is already about 2e9)")
    if args.path_step > args.max_travel:
        raise UserError(f"--path-step: {args.path_step:g} is larger than --max-travel {args.max_travel:g}")
    if not 30 <= args.dpi <= 400:
        raise UserError(f"--dpi: expected 30..400, got {args.dpi}")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UserError(f"--out: {args.out} exists and is not a directory")
    return step


def run(args) -> int:
    step = _check_args(args)
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise UserError(f"--out: cannot create {args.out}: {exc.strerror}") from None
    from . import paper as P
    t0 = time.perf_counter()
    rep = P.reproduce(step=step, path_step=args.path_step, max_travel=args.max_travel,
                      circle_step_deg=args.circle_step, progress=not args.no_progress)
    rows = P.claims(rep.summary)
    t_compute = time.perf_counter() - t0
    t1 = time.perf_counter()
    written = write_outputs(rep, rows, args.out, args.dpi)
    rep.summary["timings_s"]["plots_and_files"] = time.perf_counter() - t1
    rep.summary["timings_s"]["total"] = time.perf_counter() - t0
    rep.summary["timings_s"]["compute"] = t_compute
    _write_json(rep.summary, rows, os.path.join(args.out, "summary.json"))
    f8 = rep.fig8
    print(f"Figure 8 (step {f8.step:g}): {f8.n_combinations} distance tuples ({f8.n_solutions} with branches) pass "
          f"Eq. (10)-(16) and the joint box; {f8.evaluated} candidates evaluated of "
          f"{f8.full_grid * f8.branches} grid points x branches, {f8.seconds:.1f} s ({f8.cpu_seconds:.1f} s CPU)")
    for nm in ("x", "y", "z", "circle"):
        b = rep.summary["paths"][nm]["best"]
        unit = " deg" if nm == "circle" else ""
        print(f"{nm:>6} path: within limits {b['+']['within_limits']:.3f}{unit} (+), "
              f"{b['-']['within_limits']:.3f}{unit} (-)")
    wrong = sum(r["verdict"] == "wrong" for r in rows)
    print(f"{len(rows)} claims checked, {wrong} wrong as printed (claims.md); wrote {len(written)} files to "
          f"{args.out} in {time.perf_counter() - t0:.1f} s")
    return 0


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def _clean(o):
    """NaN/inf -> None so that the file is strict JSON."""
    if isinstance(o, float):
        return o if np.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def _write_json(summary, rows, path):
    doc = dict(summary)
    doc["claims"] = rows
    doc = _clean(json.loads(json.dumps(doc, default=_json_default)))
    with open(path, "w") as fh:
        json.dump(doc, fh, indent=1, allow_nan=False)


def write_outputs(rep, rows, out, dpi) -> list:
    """Draw every figure and write every file of :data:`OUTPUTS` into ``out``; returns the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from . import paper as P
    paths = []

    def save(fig, name):
        path = os.path.join(out, name)
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)

    space = P.Cylinder.paper()
    save(plot_figure8(rep.fig8, rep.fig8_printed, rep.summary), "fig08_distances.png")
    save(plot_figure9(rep.fig9, space, rep.summary), "fig09_lv4_sweep.png")
    for nm, fname, fig_no in (("x", "fig10_path_x.png", 10), ("y", "fig11_path_y.png", 11),
                              ("z", "fig12_path_z.png", 12), ("circle", "fig13_circle.png", 13)):
        save(plot_path(rep.paths[nm], space, fig_no, rep.summary["arm"]["limit_deg"]), fname)
    _write_json(rep.summary, rows, os.path.join(out, "summary.json"))
    paths.append(os.path.join(out, "summary.json"))
    with open(os.path.join(out, "claims.md"), "w") as fh:
        fh.write(P.claims_markdown(rows))
    paths.append(os.path.join(out, "claims.md"))
    arrays = {"fig8_sample": rep.fig8.sample, "fig9_values": rep.fig9.values, "fig9_beta": rep.fig9.beta,
              "fig9_gamma": rep.fig9.gamma, "fig9_joints": rep.fig9.joints,
              "fig9_within_limits": rep.fig9.within_limits, "branches": rep.fig9.branches}
    for d, (nm, h) in enumerate(zip(rep.fig8.names, rep.fig8.histograms)):
        arrays[f"fig8_grid_{nm}"] = rep.fig8.grids[d]
        arrays[f"fig8_hist_{nm}"] = h
    for nm, p in rep.paths.items():
        for sg, legs in p.legs.items():
            leg = legs[p.shown]
            key = f"path_{nm}_{'plus' if sg == '+' else 'minus'}"
            arrays[key + "_s"], arrays[key + "_beta"], arrays[key + "_gamma"] = leg.s, leg.beta, leg.gamma
            arrays[key + "_joints"], arrays[key + "_within"] = leg.joints, leg.ok_limits
    np.savez_compressed(os.path.join(out, "data.npz"), **arrays)
    paths.append(os.path.join(out, "data.npz"))
    return paths


# ------------------------------------------------------------------------------------ drawing
def _cylinder(ax, space, n_circles=6, color="0.6"):
    """Wireframe of the narrow space on a 3D axis."""
    u = space.axis
    e1 = np.cross(u, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    phi = np.linspace(0, 2 * np.pi, 60)
    ring = space.radius * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
    for t in np.linspace(0, space.length, n_circles):
        c = space.start + t * u + ring
        ax.plot(c[:, 0], c[:, 1], c[:, 2], color=color, lw=0.5)
    for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        off = space.radius * (np.cos(a) * e1 + np.sin(a) * e2)
        seg = np.array([space.start + off, space.end + off])
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=color, lw=0.5)


def _arms_3d(ax, joints, colors, space=None, lw=1.0, title=""):
    from matplotlib.ticker import MaxNLocator
    for j, c in zip(joints, colors):
        if not np.all(np.isfinite(j)):
            continue
        ax.plot(j[:, 0], j[:, 1], j[:, 2], color=c, lw=lw)
        ax.scatter(j[1:-1, 0], j[1:-1, 1], j[1:-1, 2], color=c, s=4)
    if space is not None:
        _cylinder(ax, space)
    pts = joints[np.all(np.isfinite(joints), axis=(-1, -2))].reshape(-1, 3)
    if space is not None:
        pts = np.concatenate([pts, [space.start, space.end]])
    mid = 0.5 * (pts.min(0) + pts.max(0))
    half = max(0.5 * np.ptp(pts[:, :2], axis=0).max(), 0.6) + 0.1      # same scale in x and y
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(min(pts[:, 2].min(), 0) - 0.1, pts[:, 2].max() + 0.1)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(3))
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x", fontsize=8)
    ax.set_ylabel("y", fontsize=8)
    ax.set_zlabel("z", fontsize=8)
    ax.set_box_aspect((1, 1, 1.6))
    ax.view_init(elev=12, azim=-62)
    ax.set_title(title, fontsize=9)


def _radial(ax, joints, colors, space, delta, samples=25, title=""):
    """Distance of every point of every link axis from the cylinder axis against the position along it,
    with the wall (R), the envelope test (R - delta) and Eq. (16) as printed (R - 2 delta)."""
    u = np.linspace(0, 1, samples)
    for j, c in zip(joints, colors):
        if not np.all(np.isfinite(j)):
            continue
        pts = (j[:-1, None, :] + u[:, None] * (j[1:] - j[:-1])[:, None, :]).reshape(-1, 3) - space.start
        t = pts @ space.axis
        rho = np.linalg.norm(pts - t[:, None] * space.axis, axis=-1)
        ax.plot(t, rho, color=c, lw=0.8)
    r = space.radius
    ax.axhline(r, color="k", lw=1.2, label=f"wall R = {r:g}")
    ax.axhline(r - delta, color="tab:orange", ls="--", lw=1, label=f"R - delta = {r - delta:.2f}")
    ax.axhline(r - 2 * delta, color="tab:red", ls=":", lw=1, label=f"R - 2 delta = {r - 2 * delta:.2f} (Eq. 16)")
    ax.set_xlim(0, space.length)
    ax.set_ylim(0, r * 1.15)
    ax.set_xlabel("position along the cylinder axis")
    ax.set_ylabel("distance of the link axes from it")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title, fontsize=9)


def _angles(ax, x, beta, gamma, limit_deg, xlabel, ok=None, title=""):
    colors = [f"C{i}" for i in range(beta.shape[-1])]
    for i, c in enumerate(colors):
        ax.plot(x, np.degrees(beta[:, i]), color=c, lw=1.2, label=f"beta{i + 1}")
        ax.plot(x, np.degrees(gamma[:, i]), color=c, lw=1.2, ls="--", label=f"gamma{i + 1}")
    for s in (-1, 1):
        ax.axhline(s * limit_deg, color="k", ls=":", lw=1)
    if ok is not None and (~ok).any():
        lo, hi = ax.get_xlim()
        bad = ~ok
        ax.fill_between(x, -40, 40, where=bad, color="0.85", step="mid", label="outside the box")
        ax.set_xlim(lo, hi)
    ax.set_ylim(-40, 40)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("joint angle (deg)")
    _angle_legend(ax)
    ax.set_title(title, fontsize=9)


def _angle_legend(ax):
    ax.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)


def plot_figure8(f8, f8_printed, summary):
    """Parallel coordinates of a sample of the passing tuples (each axis scaled to its Eq. (11) interval)
    and the histograms of each distance."""
    import matplotlib.pyplot as plt
    names = list(f8.names)
    lo = np.array([g[0] for g in f8.grids])
    hi = np.array([g[-1] for g in f8.grids])
    fig = plt.figure(figsize=(12, 7.5), layout="constrained")
    gs = fig.add_gridspec(2, len(names), height_ratios=[1.4, 1])
    ax = fig.add_subplot(gs[0, :])
    x = np.arange(len(names))
    paper = np.array(summary["distances"])
    if len(f8.sample):
        y = (f8.sample - lo) / (hi - lo)
        ax.plot(x, y.T, color="tab:blue", alpha=min(0.5, 30.0 / len(y)), lw=0.6)
    ax.plot(x, (paper - lo) / (hi - lo), color="tab:red", lw=2.5, marker="o", label="Section 4.1 distances")
    for k in x:
        ax.axvline(k, color="0.3", lw=0.8)
        ax.text(k, -0.06, f"{lo[k]:.3f}", ha="center", va="top", fontsize=8)
        ax.text(k, 1.06, f"{hi[k]:.3f}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, names)
    ax.set_yticks([])
    ax.set_ylim(-0.15, 1.15)
    ax.set_xlim(-0.3, len(names) - 0.7)
    ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"Figure 8: {f8.n_combinations:,} distance tuples ({f8.n_solutions:,} with branch combinations) pass "
                 f"Eq. (10)-(15), d_min > delta and the joint box (grid step {f8.step:g})\n"
                 f"top: {len(f8.sample)} of them, each axis spanning its Eq. (11) grid; bottom: how many tuples take "
                 f"each value. With d_min > 2 delta (Eq. 16 as printed): {f8_printed.n_combinations} tuples.",
                 fontsize=10)
    for k, nm in enumerate(names):
        a = fig.add_subplot(gs[1, k])
        a.bar(f8.grids[k], f8.histograms[k], width=f8.step, color="tab:blue")
        a.axvline(paper[k], color="tab:red", lw=1.5)
        a.set_xlim(lo[k] - f8.step, hi[k] + f8.step)
        a.set_xlabel(nm)
        a.tick_params(labelsize=7)
        if k == 0:
            a.set_ylabel("passing tuples")
    return fig


def plot_figure9(f9, space, summary):
    """One row per shown configuration family: the gsj_core branch combinations that stay within the
    limits at every solvable l_v4 (continuous), then a fixed all-'+' sign of Eq. (9) as printed (what a
    direct implementation of Eq. 9 draws: it switches configuration where the Eq. 8 denominator changes
    sign)."""
    import matplotlib.pyplot as plt
    shown = [(nm, np.full(len(f9.values), f9.names.index(nm)), f"branch {nm} (Eq. 9 signs "
              f"{summary['figure9']['paper_signs_at_start'][nm]} at the start)") for nm in f9.whole_sweep]
    plus = "+" * f9.branches.shape[1]
    choice = f9.paper_choice[plus]
    shown.append((plus, choice["index"], f"fixed Eq. (9) signs {plus} (switches branch {len(choice['jumps'])} times)"))
    fig = plt.figure(figsize=(15, 5.0 * len(shown)), layout="constrained")
    cmap = plt.get_cmap("viridis")
    vals = f9.values
    colors = cmap((vals - vals.min()) / max(np.ptp(vals), 1e-12))
    limit = summary["arm"]["limit_deg"]
    rows = np.arange(len(vals))
    for r, (nm, idx, label) in enumerate(shown):
        ok_idx = idx >= 0
        k = np.where(ok_idx, idx, 0)
        joints = np.where(ok_idx[:, None, None], f9.joints[rows, k], np.nan)
        beta = np.where(ok_idx[:, None], f9.beta[rows, k], np.nan)
        gamma = np.where(ok_idx[:, None], f9.gamma[rows, k], np.nan)
        within = f9.within_limits[rows, k] & ok_idx
        ax = fig.add_subplot(len(shown), 3, 3 * r + 1, projection="3d")
        _arms_3d(ax, joints, colors, space, title=f"(a) {label}\nl_v4 = {vals[0]:.4f} (purple) to "
                                                  f"{vals[f9.solvable][-1]:.4f} (yellow)")
        ax2 = fig.add_subplot(len(shown), 3, 3 * r + 2)
        _radial(ax2, joints, colors, space, summary["arm"]["delta"],
                title="link axes in the narrow space\n(the Section 4.1 cylinder as placed here)")
        ax3 = fig.add_subplot(len(shown), 3, 3 * r + 3)
        _angles(ax3, vals, beta, gamma, limit, "l_v4", ok=within | ~f9.solvable, title=f"(b) joint angles, {label}")
        if nm in f9.collision_free_range and idx is not choice["index"]:
            free = f9.collision_free_range[nm]
            if free:
                ax3.axvspan(free[0], free[1], color="tab:green", alpha=0.12, label="collision-free (d_min > delta)")
        for a, b, _ in (choice["jumps"] if idx is choice["index"] else []):
            ax3.axvline(0.5 * (a + b), color="k", ls="--", lw=1)
        if idx is choice["index"]:
            ax3.plot([], [], color="k", ls="--", lw=1, label="switches configuration")
        _angle_legend(ax3)
        if (~f9.solvable).any():
            for v in vals[~f9.solvable]:
                ax3.axvline(v, color="tab:red", lw=1)
            ax3.text(vals[~f9.solvable][0], 35, " no solution", color="tab:red", fontsize=8,
                     ha="right" if vals[~f9.solvable][0] >= vals[-1] else "left")
    d = summary["distances"]
    fig.suptitle(f"Figure 9: l_v4 swept from {vals[0]:.4f} to {vals[-1]:.4f}, l_O3, l_v3, l_O2, l_v2 held at "
                 f"{d[1]:.4f}, {d[2]:.4f}, {d[3]:.4f}, {d[4]:.4f}\nrows: the branch combinations within the joint "
                 "limits at every solvable l_v4 (continuous), then the all-'+' choice of Eq. (9) as printed",
                 fontsize=10)
    return fig


def plot_path(path, space, fig_no, limit_deg):
    import matplotlib.pyplot as plt
    nm = path.shown
    minus, plus = path.legs["-"].get(nm), path.legs["+"].get(nm)
    parts = [leg for leg in (minus, plus) if leg is not None]
    s = np.concatenate([minus.s[::-1], plus.s[1:]]) if minus and plus else parts[0].s
    cat = lambda f: np.concatenate([f(minus)[::-1], f(plus)[1:]]) if minus and plus else f(parts[0])  # noqa: E731
    joints, beta, gamma = cat(lambda L: L.joints), cat(lambda L: L.beta), cat(lambda L: L.gamma)
    ok = cat(lambda L: L.ok_limits)
    fig = plt.figure(figsize=(15, 5.4), layout="constrained")
    cmap = plt.get_cmap("viridis")
    colors = cmap((s - s.min()) / max(np.ptp(s), 1e-12))
    every = max(1, len(s) // 25)
    pick = np.unique(np.r_[np.arange(0, len(s), every), len(s) - 1, int(np.argmin(np.abs(s)))])
    unit = "deg" if path.unit == "deg" else ""
    label = "angle on the circle (deg)" if path.unit == "deg" else f"displacement along {path.name}"
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    _arms_3d(ax, joints[pick], colors[pick], space,
             title=f"(a) branch {nm}: {s.min() + 0.0:+.3f} (purple) to {s.max() + 0.0:+.3f} {unit} (yellow)\n"
                   f"black: the tip's path")
    tips = joints[:, -1]
    ax.plot(tips[:, 0], tips[:, 1], tips[:, 2], color="k", lw=1.5)
    ax2 = fig.add_subplot(1, 3, 2)
    _radial(ax2, joints[pick], colors[pick], space, 0.2,
            title="link axes against the Section 4.1 cylinder\n(placed for the start pose; the paper claims no clearance here)")
    ax3 = fig.add_subplot(1, 3, 3)
    _angles(ax3, s, beta, gamma, limit_deg, label, ok=ok, title=f"(b) joint angles, branch {nm}")
    ax3.axvline(0, color="k", lw=0.8)
    b = path.best
    if path.unit == "deg":
        r = float(np.hypot(*joints[int(np.argmin(np.abs(s))), -1, :2]))
        what = f"circle path (radius {r:.4f} about the z axis, z and orientation held)"
    else:
        what = f"straight-line path along {path.name}"
    tag = "" if path.unit == "deg" else path.name
    fig.suptitle(f"Figure {fig_no}: {what}, distances held at {', '.join(f'{d:.4f}' for d in path.distances)}.\n"
                 f"Some branch stays within the limits for {b['+']['within_limits']:.3f} {unit} in +{tag} and "
                 f"{b['-']['within_limits']:.3f} {unit} in -{tag}; beyond that the spheres miss.", fontsize=10)
    return fig
