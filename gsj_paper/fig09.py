"""Figure 9: l_v4 swept, the other distances held, every branch combination solved and checked
(:func:`figure9`, :class:`Fig9Result`), and its drawing (:func:`draw`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from dataclasses import dataclass

import numpy as np

from gsj_core import Chain, Solution, solve

from .common import branch_code, branch_combinations, branch_name
from .drawing import angle_legend, draw_angles, draw_arms_3d, draw_radial
from .eq8 import paper_labels
from .space import Cylinder, link_axis_clearances

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIG9_LAST", "Fig9Result", "figure9", "draw"]

#: the printed end of the Figure 9 sweep; 1.9989 - 1.9573 = 0.0416 is not a multiple of the printed 0.001
#: step, so gsj_core.paper.FIG9_LV4 stops at 1.9983 and the sweep here appends 1.9989
FIG9_LAST = 1.9989


@dataclass(frozen=True)
class Fig9Result:
    """Figure 9: l_v,n-1 swept (S values), the other distances held, every branch combination (K).

    Attributes
    ----------
    values : (S,) float array
        The swept distance.
    distances : (S, 2n-5) float array
        The distance vectors solved.
    branches : (K, n-2) bool array
        The combinations.
    names : list of str
        Their names.
    joints : (S, K, n+1, 3) float array
        Joint centres.
    beta, gamma : (S, K, n) float arrays
        Joint angles, rad.
    feasible, within_limits, collision_free : (S, K) bool arrays
        Solved; inside the joint box; feasible and d_min > delta.
    min_clearance : (S, K) float array
        The smallest link clearance.
    roll_error : (S, K) float array
        The roll about a_n left free, rad.
    pose_error : (S, K) float array
        The larger of the position and approach errors of the forward kinematics of the solved angles.
    solvable : (S,) bool array
        Some combination exists at that value.
    edges : list of float
        The values (refined by bisection) where solvability changes between samples.
    whole_sweep : list of str
        The combinations within the limits at every solvable value (what the paper's text says its
        figure shows).
    collision_free_range : dict
        Per name, the (first, last) value of the longest run of values within the limits and
        collision-free, or None.
    last_link_motion : float
        The largest displacement of O_{n-1} and O_n over the sweep ("link 5 unchanged").
    paper_choice : dict
        Per combination of Eq. (9) signs as printed (a fixed "+"/"-" per section, what a direct
        implementation of Eq. 9 returns): {'index': (S,) the gsj_core combination it picks at each value
        (-1: none), 'within_limits': how many solvable values are inside the box, 'jumps': [(value
        before, value after, largest joint displacement)] where it switches configuration}.
    """

    values: np.ndarray
    distances: np.ndarray
    branches: np.ndarray
    names: list
    joints: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    feasible: np.ndarray
    within_limits: np.ndarray
    collision_free: np.ndarray
    min_clearance: np.ndarray
    roll_error: np.ndarray
    pose_error: np.ndarray
    solvable: np.ndarray
    edges: list
    whole_sweep: list
    collision_free_range: dict
    last_link_motion: float
    paper_choice: dict


def _longest_run(mask: np.ndarray):
    """(first, last) index of the longest run of True, or None."""
    best, cur, start = None, 0, 0
    for i, m in enumerate(mask):
        if m:
            if cur == 0:
                start = i
            cur += 1
            if best is None or cur > best[1] - best[0] + 1:
                best = (start, i)
        else:
            cur = 0
    return best


def _solvability_edges(chain, tip_pose, vals, oth, index, br, solvable) -> list:
    """Where solvability changes between two samples, refined by bisection on the swept distance."""
    edges = []
    for k in np.flatnonzero(solvable[1:] != solvable[:-1]):
        a, b = vals[k], vals[k + 1]
        fa = solvable[k]
        for _ in range(60):
            mid = 0.5 * (a + b)
            d = np.insert(oth, index, mid)
            if solve(chain, tip_pose, d, br).feasible.any() == fa:
                a = mid
            else:
                b = mid
        edges.append(float(0.5 * (a + b)))
    return edges


def _paper_choice(s: Solution, br: np.ndarray, vals: np.ndarray) -> dict:
    """What each fixed choice of Eq. (9) signs as printed picks along the sweep (Fig9Result.paper_choice)."""
    labels = branch_code(paper_labels(s.joints))                      # (S, K) the Eq. (9) signs as printed
    choice = {}
    for c, b in enumerate(br):
        hit = (labels == c) & s.feasible
        idx = np.where(hit.any(axis=1), np.argmax(hit, axis=1), -1)
        rows = np.flatnonzero(idx >= 0)
        inside = int(sum(s.within_limits[r, idx[r]] for r in rows))
        jumps = []
        for r0, r1 in zip(rows[:-1], rows[1:]):
            if idx[r0] != idx[r1]:
                disp = np.linalg.norm(s.joints[r1, idx[r1]] - s.joints[r0, idx[r0]], axis=-1).max()
                jumps.append((float(vals[r0]), float(vals[r1]), float(disp)))
        choice[branch_name(b)] = {"index": idx, "within_limits": inside, "jumps": jumps}
    return choice


def figure9(chain: Chain, tip_pose, space: Cylinder, values, others, index: int = 0) -> Fig9Result:
    """Section 4.1, Figure 9: one distance swept, the others held; every branch combination solved
    (Eq. 9) and checked (joint box, Eq. 16).

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    tip_pose : (4, 4) array_like
        The target ^0T_n.
    space : Cylinder
        The narrow space.
    values : (S,) array_like
        The values of ``distances[index]`` (the paper: l_v4 = 1.9573 .. 1.9989 step 0.001).
    others : (2n-6,) array_like
        The other distances, paper order without that one (the paper: 2.9249, 1.9706, 1.9730, 1.9690).
    index : int, optional
        Which distance is swept (0 = l_v,n-1).

    Returns
    -------
    Fig9Result
    """
    vals = np.asarray(values, float).ravel()
    oth = np.asarray(others, float).ravel()
    if vals.size == 0:
        raise ValueError("values: expected at least one value")
    if oth.size != chain.n_distances - 1:
        raise ValueError(f"others: expected {chain.n_distances - 1} distances, got {oth.size}")
    dist = np.insert(np.broadcast_to(oth, (vals.size, oth.size)), index, vals, axis=1)
    br = branch_combinations(chain)
    s = solve(chain, tip_pose, dist[:, None, :], br[None])
    clear = link_axis_clearances(space, s.joints).min(axis=-1)
    free = s.feasible & (clear > chain.link_radius)
    names = [branch_name(b) for b in br]
    solvable = s.feasible.any(axis=1)
    edges = _solvability_edges(chain, tip_pose, vals, oth, index, br, solvable)
    whole = [nm for k, nm in enumerate(names) if solvable.any() and s.within_limits[solvable, k].all()]
    rng = {}
    for k, nm in enumerate(names):
        run = _longest_run(s.within_limits[:, k] & free[:, k])
        rng[nm] = None if run is None else (float(vals[run[0]]), float(vals[run[1]]))
    j = s.joints[:, :, -2:, :]
    motion = float(np.nanmax(np.linalg.norm(j - j[:1], axis=-1))) if np.isfinite(j).any() else float("nan")
    return Fig9Result(vals, dist, br, names, s.joints, s.beta, s.gamma, s.feasible, s.within_limits, free, clear,
                      s.roll_error, np.maximum(s.position_error, s.approach_error), solvable, edges, whole, rng,
                      motion, _paper_choice(s, br, vals))


def _draw_row(fig, f9, space, summary, colors, n_rows, r, idx, nm, label, choice):
    """One row of the drawing: (a) the configurations in 3D, the link axes against the cylinder, (b) the
    joint angles along the sweep."""
    vals = f9.values
    rows = np.arange(len(vals))
    ok_idx = idx >= 0
    k = np.where(ok_idx, idx, 0)
    joints = np.where(ok_idx[:, None, None], f9.joints[rows, k], np.nan)
    beta = np.where(ok_idx[:, None], f9.beta[rows, k], np.nan)
    gamma = np.where(ok_idx[:, None], f9.gamma[rows, k], np.nan)
    within = f9.within_limits[rows, k] & ok_idx
    ax = fig.add_subplot(n_rows, 3, 3 * r + 1, projection="3d")
    draw_arms_3d(ax, joints, colors, space, title=f"(a) {label}\nl_v4 = {vals[0]:.4f} (purple) to "
                                                  f"{vals[f9.solvable][-1]:.4f} (yellow)")
    ax2 = fig.add_subplot(n_rows, 3, 3 * r + 2)
    draw_radial(ax2, joints, colors, space, summary["arm"]["delta"],
                title="link axes in the narrow space\n(the Section 4.1 cylinder as placed here)")
    ax3 = fig.add_subplot(n_rows, 3, 3 * r + 3)
    draw_angles(ax3, vals, beta, gamma, summary["arm"]["limit_deg"], "l_v4", ok=within | ~f9.solvable,
                title=f"(b) joint angles, {label}")
    if nm in f9.collision_free_range and idx is not choice["index"]:
        free = f9.collision_free_range[nm]
        if free:
            ax3.axvspan(free[0], free[1], color="tab:green", alpha=0.12, label="collision-free (d_min > delta)")
    for a, b, _ in (choice["jumps"] if idx is choice["index"] else []):
        ax3.axvline(0.5 * (a + b), color="k", ls="--", lw=1)
    if idx is choice["index"]:
        ax3.plot([], [], color="k", ls="--", lw=1, label="switches configuration")
    angle_legend(ax3)
    if (~f9.solvable).any():
        for v in vals[~f9.solvable]:
            ax3.axvline(v, color="tab:red", lw=1)
        ax3.text(vals[~f9.solvable][0], 35, " no solution", color="tab:red", fontsize=8,
                 ha="right" if vals[~f9.solvable][0] >= vals[-1] else "left")


def draw(f9: Fig9Result, space: Cylinder, summary: dict) -> "Figure":
    """Figure 9 drawn, one row per configuration family: the gsj_core branch combinations that stay within
    the limits at every solvable l_v4 (continuous), then a fixed all-'+' sign of Eq. (9) as printed (what
    a direct implementation of Eq. 9 draws: it switches configuration where the Eq. 8 denominator
    changes sign).

    Parameters
    ----------
    f9 : Fig9Result
        The sweep.
    space : Cylinder
        The narrow space.
    summary : dict
        The :func:`gsj_paper.reproduce.reproduce` summary (arm, distances, figure9).

    Returns
    -------
    matplotlib.figure.Figure
    """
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
    for r, (nm, idx, label) in enumerate(shown):
        _draw_row(fig, f9, space, summary, colors, len(shown), r, idx, nm, label, choice)
    d = summary["distances"]
    fig.suptitle(f"Figure 9: l_v4 swept from {vals[0]:.4f} to {vals[-1]:.4f}, l_O3, l_v3, l_O2, l_v2 held at "
                 f"{d[1]:.4f}, {d[2]:.4f}, {d[3]:.4f}, {d[4]:.4f}\nrows: the branch combinations within the joint "
                 "limits at every solvable l_v4 (continuous), then the all-'+' choice of Eq. (9) as printed",
                 fontsize=10)
    return fig
