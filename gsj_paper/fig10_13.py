"""Figures 10-13 (Sections 4.2-4.3): the tip moved along the base x, y, z axes (:func:`straight_path`)
and on the horizontal circle about the z axis (:func:`circle_path`), orientation and distances held, and
the drawing of one path (:func:`draw`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gsj_core import Chain

from .common import positive
from .drawing import draw_angles, draw_arms_3d, draw_radial
from .paths import PathResult, follow_path, summarise_path
from .space import Cylinder

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["straight_path", "circle_path", "draw"]


def straight_path(chain: Chain, tip_pose, distances, space: Cylinder, axis: int, step: float = 0.001,
                  max_travel: float = 1.0, jump_tol: float = 0.1, prefer: str | None = None) -> PathResult:
    """Figures 10-12: the tip moves along base axis ``axis`` from ``tip_pose``, the orientation and
    ``distances`` held (Section 4.2); both directions, every start combination followed by continuity.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    tip_pose : (4, 4) array_like
        The start pose.
    distances : (2n-5,) array_like
        The distances held.
    space : Cylinder
        The narrow space.
    axis : int
        0, 1, 2 = x, y, z.
    step : float, optional
        The spacing of the path (> 0, <= max_travel).
    max_travel : float, optional
        How far each direction is followed (> 0).
    jump_tol : float, optional
        Passed to :func:`gsj_paper.paths.track_branch`.
    prefer : str, optional
        The start combination shown on a tie.

    Returns
    -------
    PathResult
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"axis: expected 0, 1 or 2 (x, y, z), got {axis!r}")
    step = positive("step", step)
    max_travel = positive("max_travel", max_travel)
    if step > max_travel:
        raise ValueError(f"step: {step:g} is larger than max_travel {max_travel:g}")
    m = int(np.floor(max_travel / step + 1e-9))
    tip = np.asarray(tip_pose, float)
    legs, masks = {}, {}
    for sign, label in ((1, "+"), (-1, "-")):
        s = sign * step * np.arange(m + 1)
        tg = np.repeat(tip[None], m + 1, axis=0)
        tg[:, axis, 3] += s
        legs[label], mask = follow_path(chain, tg, distances, space, s, jump_tol)
        masks[label] = (s, mask)
    return summarise_path("xyz"[axis], "length", step, distances, legs, masks, prefer)


def circle_path(chain: Chain, tip_pose, distances, space: Cylinder, step_deg: float = 0.1,
                max_deg: float = 180.0, jump_tol: float = 0.1, prefer: str | None = None) -> PathResult:
    """Figure 13: the tip moves on the horizontal circle about the base z axis through p_n (radius
    sqrt(x^2 + y^2), z constant), the orientation and ``distances`` held (Section 4.3).

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    tip_pose : (4, 4) array_like
        The start pose (not on the z axis).
    distances : (2n-5,) array_like
        The distances held.
    space : Cylinder
        The narrow space.
    step_deg : float, optional
        The spacing of the path, deg (> 0, <= max_deg).
    max_deg : float, optional
        How far each direction is followed, deg (+ = counter-clockwise seen from +z).
    jump_tol : float, optional
        Passed to :func:`gsj_paper.paths.track_branch`.
    prefer : str, optional
        The start combination shown on a tie.

    Returns
    -------
    PathResult
    """
    step_deg = positive("step_deg", step_deg)
    max_deg = positive("max_deg", max_deg)
    if step_deg > max_deg:
        raise ValueError(f"step_deg: {step_deg:g} is larger than max_deg {max_deg:g}")
    tip = np.asarray(tip_pose, float)
    r = float(np.hypot(tip[0, 3], tip[1, 3]))
    if r <= 0:
        raise ValueError("tip_pose: the target is on the z axis; the circle has radius 0")
    th0 = float(np.arctan2(tip[1, 3], tip[0, 3]))
    m = int(np.floor(max_deg / step_deg + 1e-9))
    legs, masks = {}, {}
    for sign, label in ((1, "+"), (-1, "-")):
        s = sign * step_deg * np.arange(m + 1)
        th = th0 + np.radians(s)
        tg = np.repeat(tip[None], m + 1, axis=0)
        tg[:, 0, 3] = r * np.cos(th)
        tg[:, 1, 3] = r * np.sin(th)
        legs[label], mask = follow_path(chain, tg, distances, space, s, jump_tol)
        masks[label] = (s, mask)
    return summarise_path("circle", "deg", step_deg, distances, legs, masks, prefer)


def draw(path: PathResult, space: Cylinder, fig_no: int, limit_deg: float, delta: float) -> "Figure":
    """One of Figures 10-13 drawn for the start combination ``path.shown``, both directions joined:
    (a) configurations in 3D with the tip's path, the link axes against the cylinder, (b) joint angles.

    Parameters
    ----------
    path : PathResult
        The path.
    space : Cylinder
        The narrow space.
    fig_no : int
        The paper's figure number (title).
    limit_deg : float
        The joint limit, deg.
    delta : float
        The link envelope radius, drawn against the wall.

    Returns
    -------
    matplotlib.figure.Figure
    """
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
    draw_arms_3d(ax, joints[pick], colors[pick], space,
                 title=f"(a) branch {nm}: {s.min() + 0.0:+.3f} (purple) to {s.max() + 0.0:+.3f} {unit} (yellow)\n"
                       f"black: the tip's path")
    tips = joints[:, -1]
    ax.plot(tips[:, 0], tips[:, 1], tips[:, 2], color="k", lw=1.5)
    ax2 = fig.add_subplot(1, 3, 2)
    draw_radial(ax2, joints[pick], colors[pick], space, delta,
                title="link axes against the Section 4.1 cylinder\n"
                      "(placed for the start pose; the paper claims no clearance here)")
    ax3 = fig.add_subplot(1, 3, 3)
    draw_angles(ax3, s, beta, gamma, limit_deg, label, ok=ok, title=f"(b) joint angles, branch {nm}")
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
