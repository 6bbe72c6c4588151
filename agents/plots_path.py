"""Pictures of a followed path: ``gsj follow --png`` (:func:`plot_path`) and ``--gif`` (:func:`animate_path`).

Both take the world, the (W, 4, 4) target poses and an :class:`agents.paths.PathResult`; unsolved
waypoints are marked (a red cross on the tip path), never drawn as if solved.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from gsj_core.atomic import atomic_path

from .plots import add_axes3d, draw_arm, draw_scene, pyplot, save_figure

__all__ = ["plot_path", "animate_path", "GIF_SECONDS"]

#: the length of an animation (s), whatever the number of waypoints (frames are repeated or skipped)
GIF_SECONDS = 4.0
#: frames per second of an animation
GIF_FPS = 10
#: wall polygons drawn at most in an animation (a small file)
GIF_POLYS = 1200
#: the progress bar appears once an animation has taken this long (s)
PROGRESS_AFTER = 2.0


def _scene_points(poses, result):
    tips = np.asarray(poses, float)[:, :3, 3]
    J = result.joints[result.complete] if result.complete.any() else np.zeros((0, 3))
    return tips, np.vstack([np.zeros((1, 3)), tips, J.reshape(-1, 3)])


def _path_line(ax, tips, result):
    ax.plot(tips[:, 0], tips[:, 1], tips[:, 2], "--", color="black", lw=1.0, alpha=0.8, label="target path")
    bad = ~np.asarray(result.waypoint_success, bool)
    if bad.any():
        ax.scatter(tips[bad, 0], tips[bad, 1], tips[bad, 2], marker="x", s=40, color="#d62728",
                   depthshade=False, label="unsolved waypoint")
    ax.scatter(0, 0, 0, marker="s", s=40, color="black", depthshade=False)


def plot_path(world, poses, result, path: str, title: str = "", chain=None, arms: int = 5) -> str:
    """The path in its world with the arm at a few waypoints (left), the joint angles along the path in
    the joint box (top right), the joint step and the smallest clearance per waypoint (bottom right).

    Parameters
    ----------
    world : gsj_env.worlds.World
    poses : array_like
        (W, 4, 4) the targets.
    result : agents.paths.PathResult
    path : str
        The PNG to write.
    title : str, optional
    chain : gsj_core.Chain, optional
        For the joint box; default ``world.chain``.
    arms : int, default 5
        Arms drawn (evenly spaced over the solved waypoints).

    Returns
    -------
    str
        ``path``.
    """
    plt = pyplot()
    from matplotlib import colormaps

    chain = chain if chain is not None else world.chain
    fig = plt.figure(figsize=(11, 5.2))
    gs = fig.add_gridspec(2, 2, width_ratios=[1.4, 1])
    ax = add_axes3d(fig, gs[:, 0])
    tips, pts = _scene_points(poses, result)
    draw_scene(ax, world, pts, focus=np.vstack([np.zeros((1, 3)), tips]))
    _path_line(ax, tips, result)
    W = result.n_waypoints
    solved = np.flatnonzero(result.waypoint_success)
    cmap = colormaps["viridis"]
    if solved.size:
        pick = solved[np.unique(np.round(np.linspace(0, solved.size - 1, min(arms, solved.size))).astype(int))]
        for t in pick:
            draw_arm(ax, result.joints[t], cmap(t / max(W - 1, 1)), label=f"waypoint {t}", lw=2.2, alpha=0.85)
    ax.legend(fontsize=7, loc="upper left")
    verdict = "followed" if result.success else f"{result.completed} of {W} waypoints in order"
    ax.set_title(f"{title}\n{verdict}; largest joint step {result.max_joint_step_deg:.2f} deg; "
                 f"{result.ms_per_waypoint:.1f} ms a waypoint", fontsize=9)

    ax1 = fig.add_subplot(gs[0, 1])
    t = np.arange(W)
    for k in range(result.beta.shape[1]):
        c = cmap(k / max(result.beta.shape[1] - 1, 1))
        ax1.plot(t, np.degrees(result.beta[:, k]), "-", color=c, lw=1.2, label=f"beta{k + 1}")
        ax1.plot(t, np.degrees(result.gamma[:, k]), ":", color=c, lw=1.2, label=f"gamma{k + 1}")
    if chain is not None:
        lo = math.degrees(min(chain.beta_lo.min(), chain.gamma_lo.min()))
        hi = math.degrees(max(chain.beta_hi.max(), chain.gamma_hi.max()))
        ax1.axhspan(lo, hi, color="0.5", alpha=0.08)
        ax1.axhline(lo, color="0.5", lw=0.6)
        ax1.axhline(hi, color="0.5", lw=0.6)
    ax1.set_ylabel("joint angle (deg)")
    ax1.set_title("joint angles along the path (solid beta, dotted gamma; grey: the joint box)", fontsize=8)
    ax1.legend(fontsize=5, ncol=5, loc="lower right")

    ax2 = fig.add_subplot(gs[1, 1])
    if W > 1:
        ax2.bar(t[1:], result.joint_steps_deg, color="#1f77b4", alpha=0.7, label="joint step (deg)")
        ax2.axhline(5.0, color="#d62728", lw=0.8, ls="--", label="5 deg")
    ax2.set_xlabel("waypoint")
    ax2.set_ylabel("largest joint step (deg)")
    ax3 = ax2.twinx()
    ax3.plot(t, result.min_clearance, "o-", color="0.25", ms=3, lw=1.0, label="min clearance")
    ax3.set_ylabel("smallest link clearance")
    h1, l1 = ax2.get_legend_handles_labels()
    h2, l2 = ax3.get_legend_handles_labels()
    ax2.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path)


def animate_path(world, poses, result, path: str, title: str = "", seconds: float = GIF_SECONDS,
                 fps: int = GIF_FPS, progress: bool = True) -> str:
    """An animated GIF of the arm along the path in its world (matplotlib, Pillow writer).

    The walls near the path and the target path are drawn once; each frame shows the arm at one
    waypoint (waypoints repeated or skipped to last ``seconds``), in red with a cross where the waypoint
    is not solved (its proposed configuration, or nothing when there is none). A progress bar on stderr
    appears once writing takes more than PROGRESS_AFTER seconds.

    Parameters
    ----------
    world : gsj_env.worlds.World
    poses : array_like
        (W, 4, 4) the targets.
    result : agents.paths.PathResult
    path : str
        The GIF to write.
    title : str, optional
    seconds : float, default GIF_SECONDS
    fps : int, default GIF_FPS
    progress : bool, default True

    Returns
    -------
    str
        ``path``.
    """
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    W = result.n_waypoints
    frames = max(2, int(round(seconds * fps)))
    which = np.minimum((np.arange(frames) * W) // frames, W - 1)
    fig = plt.figure(figsize=(4.0, 3.8), dpi=72)
    ax = add_axes3d(fig)
    tips, pts = _scene_points(poses, result)
    draw_scene(ax, world, pts, focus=np.vstack([np.zeros((1, 3)), tips]), max_polys=GIF_POLYS)
    _path_line(ax, tips, result)
    (line,) = ax.plot([], [], [], "-", lw=3.0, color="#1f77b4", solid_capstyle="round")
    (dots,) = ax.plot([], [], [], "o", ms=3.5, color="#1f77b4")
    (tipm,) = ax.plot([], [], [], "*", ms=10, color="black")
    head = fig.text(0.5, 0.985, "", ha="center", va="top", fontsize=7)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.9)

    def draw(k):
        t = int(which[k])
        ok = bool(result.waypoint_success[t])
        colour = "#1f77b4" if ok else "#d62728"
        J = result.joints[t] if result.complete[t] else np.full((2, 3), np.nan)
        line.set_data_3d(J[:, 0], J[:, 1], J[:, 2])
        line.set_color(colour)
        line.set_linestyle("-" if ok else "--")
        dots.set_data_3d(J[1:-1, 0], J[1:-1, 1], J[1:-1, 2])
        dots.set_color(colour)
        tipm.set_data_3d(tips[t:t + 1, 0], tips[t:t + 1, 1], tips[t:t + 1, 2])
        state = "solved" if ok else "NOT solved"
        head.set_text(f"{title}\nwaypoint {t + 1}/{W}: {state}")
        return line, dots, tipm, head

    t0 = time.perf_counter()
    shown = [False]

    def report(i, n):
        if not progress:
            return
        if time.perf_counter() - t0 < PROGRESS_AFTER and not shown[0]:
            return
        shown[0] = True
        done = int(30 * (i + 1) / n)
        sys.stderr.write(f"\r--gif {'#' * done}{'.' * (30 - done)} {i + 1}/{n} frames")
        if i + 1 == n:
            sys.stderr.write("\n")
        sys.stderr.flush()

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    with atomic_path(path) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps), progress_callback=report)
    plt.close(fig)
    return path
