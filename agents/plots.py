"""Pictures of evaluations and solutions (matplotlib, Agg; nothing is shown on screen).

* :func:`plot_success_vs_difficulty`: success rate of each method against the tightness of the tunnel
  (binned witness clearance), beside success against decision time (the trade-off the issue asks about).
* :func:`plot_arms`: solved arms drawn in their tunnels, a few targets spread over the difficulty range.
* :func:`plot_solution`: one solution (``gsj solve --png``): the arm in its walls, the clearance of every
  link, the joint angles against the joint box.
"""

from __future__ import annotations

import math
import os

import numpy as np

from gsj_core.atomic import atomic_path

__all__ = ["plot_success_vs_difficulty", "plot_arms", "plot_solution", "wall_triangles", "METHOD_COLOURS",
           "pyplot", "save_figure", "draw_scene", "draw_arm", "add_axes3d", "GRID_3D"]

#: fixed colours so that a method looks the same in every picture
METHOD_COLOURS = {"random": "#9e9e9e", "greedy": "#1f77b4", "grid": "#ff7f0e", "oracle": "#2ca02c",
                  "policy": "#d62728", "policy-search": "#9467bd"}
_EXTRA = ["#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]
_MARKERS = {"random": "x", "greedy": "o", "grid": "s", "oracle": "^", "policy": "D", "policy-search": "P"}


def _colour(name: str, k: int = 0) -> str:
    """A method's fixed colour; a variant with options (``grid:step=0.001``) gets a colour of its own, so
    that it can be told from its base method in the same picture."""
    if name in METHOD_COLOURS:
        return METHOD_COLOURS[name]
    base = name.split(":")[0]
    if name == base and base in METHOD_COLOURS:
        return METHOD_COLOURS[base]
    return _EXTRA[k % len(_EXTRA)]


def _linestyle(name: str) -> str:
    return "--" if ":" in name else "-"


#: label offsets (points) and alignment around a marker, tried in turn by :func:`_label_points`
_LABEL_SPOTS = (((7, 10), "left"), ((7, -12), "left"), ((-7, 10), "right"), ((-7, -12), "right"),
                ((0, 22), "center"), ((0, -24), "center"))


def _label_points(ax, points, fontsize=8):
    """Annotate (x, y, text) points, each label at the first spot of :data:`_LABEL_SPOTS` whose box
    (estimated from the text's size, in display pixels) overlaps neither a label already placed nor a
    marker; the least-overlapping spot when none is free. The axes limits must be final."""
    fig = ax.figure
    px = fig.dpi / 72.0
    char_w, line_h = 0.6 * fontsize * px, 1.25 * fontsize * px
    marks = [ax.transData.transform((x, y)) for x, y, _ in points]
    boxes = [(mx - 7 * px, my - 7 * px, mx + 7 * px, my + 7 * px) for mx, my in marks]
    bb = ax.get_window_extent()
    frame = (bb.x0, bb.y0, bb.x1, bb.y1)

    def overlap(a, b):
        return max(0.0, min(a[2], b[2]) - max(a[0], b[0])) * max(0.0, min(a[3], b[3]) - max(a[1], b[1]))

    for (x, y, text), (mx, my) in zip(points, marks):
        lines = text.split("\n")
        w, h = char_w * max(len(t) for t in lines), line_h * len(lines)
        best = None
        for (dx, dy), ha in _LABEL_SPOTS:
            cx, cy = mx + dx * px, my + dy * px
            x0 = cx if ha == "left" else (cx - w if ha == "right" else cx - w / 2)
            box = (x0, cy - h / 2, x0 + w, cy + h / 2)
            cost = sum(overlap(box, b) for b in boxes) + (w * h - overlap(box, frame))    # + the part outside
            if best is None or cost < best[0]:
                best = (cost, (dx, dy), ha, box)
            if cost == 0:
                break
        _, offset, ha, box = best
        boxes.append(box)
        ax.annotate(text, (x, y), fontsize=fontsize, va="center", ha=ha, textcoords="offset points", xytext=offset)


def pyplot():
    """matplotlib.pyplot with the Agg backend unless one is chosen (for the other drawing modules).

    Returns
    -------
    module
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str) -> str:
    """Save ``fig`` to ``path`` (its folder created, written atomically) at the pictures' resolution and
    close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str

    Returns
    -------
    str
        ``path``.
    """
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    pyplot().close(fig)
    return path


# ------------------------------------------------------------------------------------------ walls
_BOX_FACES = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])


def _quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _box_quads(centre, half, quat=None):
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    corners = signs * np.asarray(half, float)
    if quat is not None:
        corners = corners @ _quat_matrix(quat).T
    corners = corners + np.asarray(centre, float)
    return corners[_BOX_FACES]


def wall_triangles(world, cutaway: bool = True):
    """The walls of ``world`` as polygons in the base frame, for drawing.

    Boxes (procedural worlds, ``world.boxes`` rows: half extents, centre, quaternion xyzw) become six
    quads each; meshes come as they are.

    Parameters
    ----------
    world : gsj_env.worlds.World
    cutaway : bool, default True
        Leave out the boxes whose display colour has alpha 0 (the side facing the camera).

    Returns
    -------
    list of numpy.ndarray
        Polygons (k, 3); empty when the world exposes no geometry (URDF).
    """
    polys = []
    boxes = world.boxes
    if boxes is not None and len(boxes):
        boxes = np.asarray(boxes, float)
        colours = world.box_colours
        show = np.ones(len(boxes), bool)
        if cutaway and colours is not None and len(colours) == len(boxes):
            show = np.asarray(colours, float)[:, 3] > 0
        for box in boxes[show]:
            polys.extend(_box_quads(box[3:6], box[0:3], box[6:10]))
    for verts, faces in world.meshes:
        verts, faces = np.asarray(verts, float), np.asarray(faces, int)
        if verts.ndim == 2 and faces.ndim == 2 and faces.size:
            polys.extend(verts[faces])
    if not polys and boxes is None:
        verts, faces = world.triangles()
        verts, faces = np.asarray(verts, float), np.asarray(faces, int)
        if faces.size:
            polys.extend(verts[faces])
    return polys


def _near(polys, points, radius):
    """Polygons with a vertex within ``radius`` of the segment chain through ``points`` (declutter)."""
    if not polys or points is None or len(points) < 2:
        return polys
    P = np.asarray(points, float)
    a, b = P[:-1], P[1:]
    keep = []
    for poly in polys:
        c = np.asarray(poly).mean(axis=0)
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
        d = np.linalg.norm(a + t[:, None] * ab - c, axis=1).min()
        if d <= radius:
            keep.append(poly)
    return keep


def _draw_walls(ax, world, focus, radius=1.2, max_polys=4000):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    polys = _near(wall_triangles(world), focus, radius)
    if not polys:
        return False
    if len(polys) > max_polys:
        polys = polys[:: int(math.ceil(len(polys) / max_polys))]
    coll = Poly3DCollection(polys, facecolor=(0.55, 0.6, 0.7, 0.10), edgecolor=(0.35, 0.4, 0.5, 0.18),
                            linewidth=0.3)
    ax.add_collection3d(coll)
    return True


def _set_equal(ax, pts, pad=0.4):
    pts = np.asarray(pts, float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    mid, half = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _side_view(ax, pts, world=None):
    """Look from the world's camera when it has one (its cut-away side faces the eye), else from the side:
    azimuth perpendicular to the arm's horizontal spread."""
    cam = world.camera if world is not None else {}
    if "eye" in cam and "look_at" in cam:
        d = np.asarray(cam["eye"], float) - np.asarray(cam["look_at"], float)
        if np.linalg.norm(d) > 1e-9:
            ax.view_init(elev=math.degrees(math.atan2(d[2], np.hypot(d[0], d[1]))),
                         azim=math.degrees(math.atan2(d[1], d[0])))
            return
    P = np.asarray(pts, float).reshape(-1, 3)
    P = P[np.all(np.isfinite(P), axis=1)]
    d = P[-1] - P[0] if len(P) > 1 else np.array([1.0, 0.0, 0.0])
    azim = math.degrees(math.atan2(d[1], d[0])) + 90.0 if np.hypot(d[0], d[1]) > 1e-6 else -60.0
    ax.view_init(elev=18, azim=azim)


def draw_arm(ax, joints, colour, label=None, lw: float = 3.0, alpha: float = 0.95, style: str = "-") -> None:
    """An arm (its joint centres joined by the links) on a 3D axis.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    joints : array_like
        (n+1, 3).
    colour : str
    label : str, optional
    lw, alpha : float
    style : str, default "-"
    """
    J = np.asarray(joints, float)
    ax.plot(J[:, 0], J[:, 1], J[:, 2], style, color=colour, lw=lw, alpha=alpha, label=label, solid_capstyle="round")
    ax.scatter(J[1:-1, 0], J[1:-1, 1], J[1:-1, 2], color=colour, s=14, depthshade=False, alpha=alpha)


def _draw_target(ax, target, length=0.6):
    T = np.asarray(target, float)
    p, a = T[:3, 3], T[:3, 2]
    ax.scatter(*p, marker="*", s=120, color="black", depthshade=False, zorder=5)
    ax.quiver(*(p - length * a), *(length * a), color="black", lw=1.2, arrow_length_ratio=0.3)
    ax.scatter(0, 0, 0, marker="s", s=40, color="black", depthshade=False)


GRID_3D = (0.85, 0.85, 0.85, 0.5)


def add_axes3d(fig, *args, **kwargs):
    """``fig.add_subplot(*args, projection="3d", **kwargs)`` with the pictures' light grid.

    A 3D axis reads its grid colour from ``rcParams["grid.color"]`` when it is made (``Axes3D.grid`` takes
    no colour), so the axes are made inside an ``rc_context`` with :data:`GRID_3D`.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    *args, **kwargs
        As for ``Figure.add_subplot`` (a position or a grid-spec cell).

    Returns
    -------
    mpl_toolkits.mplot3d.Axes3D
    """
    import matplotlib

    with matplotlib.rc_context({"grid.color": GRID_3D}):
        return fig.add_subplot(*args, projection="3d", **kwargs)


def _tidy3d(ax):
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.pane.set_facecolor((1, 1, 1, 0))
        axis.pane.set_edgecolor((0.8, 0.8, 0.8, 0.6))
    ax.set_xlabel("x", labelpad=-8)
    ax.set_ylabel("y", labelpad=-8)
    ax.set_zlabel("z", labelpad=-8)
    ax.tick_params(labelsize=6, pad=-2)


# ------------------------------------------------------------------------------------------ evaluation
def _bins(x, max_bins=5):
    """Quantile bin edges of the finite values of x (at least ~4 targets per bin)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    nb = int(max(1, min(max_bins, x.size // 4)))
    edges = np.unique(np.quantile(x, np.linspace(0, 1, nb + 1)))
    return edges if edges.size >= 2 else None


def plot_success_vs_difficulty(records, path: str, title: str = "") -> str:
    """Success against difficulty and against decision time, one curve per method.

    Left: success rate per difficulty bin (witness clearance, tighter to the right). Right: overall
    success against mean decision time per target (log scale), with 95% intervals.

    Parameters
    ----------
    records : list of dict
        :func:`agents.report.summarize` (with targets).
    path : str
        The PNG to write.
    title : str, optional

    Returns
    -------
    str
        ``path``.
    """
    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.3), gridspec_kw={"width_ratios": [1.35, 1]})
    diffs = [t["difficulty"] for t in records[0]["targets"]] if records else []
    diffs = np.array([np.nan if d is None else d for d in diffs], float)
    edges = _bins(diffs)
    if edges is not None:
        idx = np.clip(np.searchsorted(edges, diffs, side="right") - 1, 0, edges.size - 2)
        finite = np.isfinite(diffs)
        centres = np.array([np.median(diffs[finite & (idx == b)]) if np.any(finite & (idx == b)) else np.nan
                            for b in range(edges.size - 1)])
        counts = np.array([int(np.sum(finite & (idx == b))) for b in range(edges.size - 1)])
        for k, rec in enumerate(records):
            succ = np.array([t["success"] for t in rec["targets"]], float)
            rate = [succ[finite & (idx == b)].mean() if counts[b] else np.nan for b in range(edges.size - 1)]
            ax.plot(centres, 100 * np.array(rate), marker=_MARKERS.get(rec["method"].split(":")[0], "o"),
                    color=_colour(rec["method"], k), ls=_linestyle(rec["method"]), lw=2, ms=6,
                    label=rec["method"])
        shown = np.isfinite(centres)
        ax.set_xticks(centres[shown])
        ax.set_xticklabels([f"{c:.3f}\n(n={n})" for c, n in zip(centres[shown], counts[shown])], fontsize=8)
        ax.invert_xaxis()
        ax.set_xlabel("witness clearance of the tunnel (tighter \u2192)")
    else:
        names = [r["method"] for r in records]
        bars = ax.bar(names, [100 * r["success_rate"] for r in records],
                      color=[_colour(r["method"], k) for k, r in enumerate(records)])
        for bar, r in zip(bars, records):
            ax.annotate(f"{100 * r['success_rate']:.0f}%", (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                        textcoords="offset points", xytext=(0, 3), ha="center", fontsize=8)
        if max(len(nm) for nm in names) > 8:
            plt.setp(ax.get_xticklabels(), rotation=20, ha="right")
        ax.set_xlabel("method (no difficulty known for these worlds)")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    if edges is not None:
        ax.legend(fontsize=8, loc="center left", framealpha=0.9)
        ax.set_title("success against tunnel difficulty (median of each bin)", fontsize=10)
    else:
        ax.set_title("success per method", fontsize=10)
    points = []
    for k, rec in enumerate(records):
        lo, hi = rec["success_ci95"]
        y = 100 * rec["success_rate"]
        x = max(rec["solve_ms"], 1e-3)
        err = None if lo is None else [[y - 100 * lo], [100 * hi - y]]
        ax2.errorbar([x], [y], yerr=err, fmt=_MARKERS.get(rec["method"].split(":")[0], "o"),
                     color=_colour(rec["method"], k), ms=9, capsize=3)
        points.append((x, y, f"{rec['method']}\n{rec['queries']:.0f} q"))
    ax2.set_xscale("log")
    xs = [max(r["solve_ms"], 1e-3) for r in records]
    if xs:
        ax2.set_xlim(min(xs) / 2.5, max(xs) * 4)
    ax2.set_xlabel("decision time per target (ms, log)")
    ax2.set_ylabel("success rate (%)")
    ax2.set_ylim(-3, 112)
    ax2.grid(alpha=0.3, which="both")
    ax2.set_title("success against cost (q = collision queries per target)", fontsize=10)
    n = records[0]["n_targets"] if records else 0
    fig.suptitle(f"{title}  ({n} targets)" if title else f"{n} targets", fontsize=11)
    fig.tight_layout()
    _label_points(ax2, points)
    return save_figure(fig, path)


def _pick_runs(runs, count):
    """Up to ``count`` runs spread over the difficulty range (hardest included), preferring targets that
    some method solved."""
    solved = [r for r in runs if any(x.success for x in r.results.values())] or list(runs)
    key = [(-r.difficulty if math.isfinite(r.difficulty) else 0.0, r.index) for r in solved]
    order = [solved[i] for i in np.argsort([k[0] for k in key], kind="stable")]
    if len(order) <= count:
        return order
    pick = np.unique(np.linspace(0, len(order) - 1, count).round().astype(int))
    return [order[i] for i in pick]


def plot_arms(runs, path: str, title: str = "", count: int = 6) -> str | None:
    """Solved arms in their tunnels: one 3D panel per target (spread over difficulty).

    Each method's solution in its colour; methods that failed are named, struck, in the panel title.

    Parameters
    ----------
    runs : list of agents.evaluate.Run
    path : str
        The PNG to write.
    title : str, optional
    count : int, default 6
        Panels.

    Returns
    -------
    str or None
        ``path``; None when no run kept its world.
    """
    if not runs or all(r.world is None for r in runs):
        return None
    plt = pyplot()
    chosen = _pick_runs([r for r in runs if r.world is not None], count)
    cols = min(3, len(chosen))
    rows = int(math.ceil(len(chosen) / cols))
    fig = plt.figure(figsize=(4.6 * cols, 4.4 * rows))
    methods = list(chosen[0].results)
    for k, run in enumerate(chosen):
        ax = add_axes3d(fig, rows, cols, k + 1)
        pts = [np.zeros((1, 3)), np.asarray(run.world.target)[:3, 3][None]]
        focus = run.world.witness
        for m, name in enumerate(methods):
            res = run.results[name]
            if res.success:        # earlier methods drawn thicker, so that coinciding arms stay visible
                draw_arm(ax, res.joints, _colour(name, m), label=name, lw=1.8 + 1.7 * (len(methods) - 1 - m))
                pts.append(res.joints)
                focus = res.joints if focus is None else focus
        if focus is None:
            focus = np.vstack(pts)
        _draw_walls(ax, run.world, focus)
        _draw_target(ax, run.world.target)
        _set_equal(ax, np.vstack(pts + [np.asarray(focus).reshape(-1, 3)]))
        _side_view(ax, np.vstack(pts), run.world)
        _tidy3d(ax)
        failed = [name for name in methods if not run.results[name].success]
        d = run.difficulty
        head = f"{run.name}" + (f"  (clearance {d:.3f})" if math.isfinite(d) else "")
        ax.set_title(head + ("\nfailed: " + ", ".join(failed) if failed else "\nall solved"), fontsize=8)
    handles = [plt.Line2D([], [], color=_colour(n, m), lw=1.8 + 1.7 * (len(methods) - 1 - m), label=n)
               for m, n in enumerate(methods)]
    fig.legend(handles=handles, loc="lower center", ncol=len(methods), fontsize=9, frameon=False)
    fig.suptitle(f"solved arms{': ' + title if title else ''}", fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return save_figure(fig, path)


def plot_solution(world, result, path: str, title: str = "", chain=None) -> str:
    """One result: the 3D arm in its walls (left), clearance per link and the joint angles in the box (right).

    Without a solution the best attempt is drawn dashed (if there is one).

    Parameters
    ----------
    world : gsj_env.worlds.World
    result : agents.planners.PlanResult
    path : str
        The PNG to write.
    title : str, optional
    chain : gsj_core.Chain, optional
        For the joint box; default ``world.chain``.

    Returns
    -------
    str
        ``path``.
    """
    plt = pyplot()
    fig = plt.figure(figsize=(11, 5.2))
    gs = fig.add_gridspec(2, 2, width_ratios=[1.4, 1])
    ax = add_axes3d(fig, gs[:, 0])
    target = np.asarray(world.target, float)
    pts = [np.zeros((1, 3)), target[:3, 3][None]]
    colour = _colour(result.method)
    if result.joints is not None:
        draw_arm(ax, result.joints, colour if result.success else "#d62728",
                  style="-" if result.success else "--", label=result.method)
        pts.append(result.joints)
    focus = result.joints if result.joints is not None else np.vstack(pts)
    _draw_walls(ax, world, focus, radius=1.5)
    _draw_target(ax, target)
    _set_equal(ax, np.vstack(pts))
    _side_view(ax, np.vstack(pts), world)
    _tidy3d(ax)
    verdict = "solved" if result.success else f"no solution: {result.reason}"
    ax.set_title(f"{verdict}\n{result.solve_ms:.1f} ms, {result.queries} collision queries", fontsize=9)

    ax1 = fig.add_subplot(gs[0, 1])
    ax2 = fig.add_subplot(gs[1, 1])
    if result.joints is not None and np.size(result.clearance):
        c = np.asarray(result.clearance, float)
        links = np.arange(1, c.size + 1)
        ax1.bar(links, c, color=[colour if v > 0 else "#d62728" for v in c])
        ax1.axhline(0, color="black", lw=0.8)
        ax1.set_xticks(links)
        ax1.set_xlabel("link")
        ax1.set_ylabel("clearance to the walls")
        ax1.set_title("link clearance (capped at the query margin)", fontsize=9)
        b, g = np.degrees(result.beta), np.degrees(result.gamma)
        joints = np.arange(1, b.size + 1)
        ax2.plot(joints - 0.08, b, "o", color=colour, label="beta")
        ax2.plot(joints + 0.08, g, "s", color="0.3", label="gamma")
        if chain is None:
            chain = world.chain
        if chain is not None:
            lo = math.degrees(min(chain.beta_lo.min(), chain.gamma_lo.min()))
            hi = math.degrees(max(chain.beta_hi.max(), chain.gamma_hi.max()))
            ax2.axhspan(lo, hi, color=colour, alpha=0.10, label="joint box")
            for v in (lo, hi):
                ax2.axhline(v, color=colour, lw=0.8, ls="--")
        ax2.set_xlim(0.5, b.size + 0.5)
        ax2.axhline(0, color="black", lw=0.5)
        ax2.set_xticks(joints)
        ax2.set_xlabel("joint")
        ax2.set_ylabel("angle (deg)")
        roll = "" if not math.isfinite(result.roll_error) else f", roll error {math.degrees(result.roll_error):+.1f} deg"
        ax2.set_title(f"joint angles{roll}", fontsize=9)
        ax2.legend(fontsize=7, loc="best")
    else:
        for a in (ax1, ax2):
            a.axis("off")
        ax1.text(0.0, 0.5, result.reason or "no configuration", fontsize=9, wrap=True)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


# ------------------------------------------------------------------------------------------ shared pieces
def draw_scene(ax, world, points, focus=None, radius: float = 1.5, max_polys: int = 4000) -> None:
    """A 3D axis made ready for an arm in ``world``: the walls near ``focus`` (cut-away side left out),
    equal axes around ``points``, the world's camera direction, light panes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    world : gsj_env.worlds.World
    points : array_like
        (..., 3) what must be in view (NaN rows ignored).
    focus : array_like, optional
        (M, 3) a polyline; walls farther than ``radius`` from it are not drawn (default ``points``).
    radius : float, default 1.5
    max_polys : int, default 4000
        At most this many wall polygons (evenly thinned beyond).
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    _draw_walls(ax, world, pts if focus is None else focus, radius=radius, max_polys=max_polys)
    _set_equal(ax, pts)
    _side_view(ax, pts, world)
    _tidy3d(ax)

