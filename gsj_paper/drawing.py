"""Drawing pieces shared by Figures 9-13 (matplotlib, imported by the caller): the narrow space and arms
in 3D, the link axes' distance from the cylinder axis, the joint angles along a sweep or a path."""

from __future__ import annotations

import numpy as np

from .space import Cylinder

__all__ = ["draw_cylinder", "draw_arms_3d", "draw_radial", "draw_angles", "angle_legend"]


def draw_cylinder(ax, space: Cylinder, n_circles: int = 6, color: str = "0.6") -> None:
    """A wireframe of the narrow space on a 3D axis.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        The axis drawn on.
    space : Cylinder
        The narrow space.
    n_circles : int, optional
        Rings along the axis.
    color : str, optional
        A matplotlib colour.
    """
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


def draw_arms_3d(ax, joints: np.ndarray, colors, space: Cylinder | None = None, lw: float = 1.0,
                 title: str = "") -> None:
    """Configurations as polylines of their joint centres on a 3D axis (same scale in x and y), with the
    narrow space.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        The axis drawn on.
    joints : (S, n+1, 3) float array
        Joint centres; configurations with a NaN are skipped.
    colors : sequence of colours
        One per configuration.
    space : Cylinder, optional
        Drawn as a wireframe and included in the limits.
    lw : float, optional
        Line width.
    title : str, optional
        The axis title.
    """
    from matplotlib.ticker import MaxNLocator
    for j, c in zip(joints, colors):
        if not np.all(np.isfinite(j)):
            continue
        ax.plot(j[:, 0], j[:, 1], j[:, 2], color=c, lw=lw)
        ax.scatter(j[1:-1, 0], j[1:-1, 1], j[1:-1, 2], color=c, s=4)
    if space is not None:
        draw_cylinder(ax, space)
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


def draw_radial(ax, joints: np.ndarray, colors, space: Cylinder, delta: float, samples: int = 25,
                title: str = "") -> None:
    """The distance of every point of every link axis from the cylinder axis against the position along
    it, with the wall (R), the envelope test (R - delta) and Eq. (16) as printed (R - 2 delta).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axis drawn on.
    joints : (S, n+1, 3) float array
        Joint centres; configurations with a NaN are skipped.
    colors : sequence of colours
        One per configuration.
    space : Cylinder
        The narrow space.
    delta : float
        The link envelope radius.
    samples : int, optional
        Points per link.
    title : str, optional
        The axis title.
    """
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


def draw_angles(ax, x: np.ndarray, beta: np.ndarray, gamma: np.ndarray, limit_deg: float, xlabel: str,
                ok: np.ndarray | None = None, title: str = "") -> None:
    """The joint angles along a sweep or a path, the joint limits, and (shaded) where the box is left.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axis drawn on.
    x : (S,) float array
        The swept parameter.
    beta, gamma : (S, n) float arrays
        The joint angles, rad.
    limit_deg : float
        The joint limit, deg.
    xlabel : str
        The label of x.
    ok : (S,) bool array, optional
        Inside the box; the rest is shaded.
    title : str, optional
        The axis title.
    """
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
    angle_legend(ax)
    ax.set_title(title, fontsize=9)


def angle_legend(ax) -> None:
    """The legend of :func:`draw_angles`, below the axis in one block.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axis.
    """
    ax.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
