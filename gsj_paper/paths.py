"""Paths with constant distances (Sections 4.2-4.3), the machinery of :mod:`.fig10_13`: every target
solved (Eq. 9), every start branch combination followed by continuity.

:func:`follow_path` solves the targets of one direction and follows each start combination with
:func:`track_branch` (the +/- labels may swap along a path, MATH.md); :class:`PathLeg` is one direction
from one start, :class:`PathResult` (:func:`summarise_path`) both directions of a path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gsj_core import Chain, solve

from .common import branch_combinations, branch_name
from .eq8 import paper_labels
from .space import Cylinder, link_axis_clearances

__all__ = ["track_branch", "PathLeg", "PathResult", "follow_path", "summarise_path"]


def track_branch(joints, ok, start: int, jump_tol: float = 0.1) -> tuple[np.ndarray, int, str]:
    """Follow one configuration along a path by continuity.

    From candidate ``start`` at point 0, each next point takes the existing candidate nearest (largest
    joint-centre displacement) to the previous one; the +/- labels may swap (MATH.md). Stops where no
    candidate exists ("spheres miss") or the nearest is more than ``jump_tol`` away ("branch lost").

    Parameters
    ----------
    joints : (S, K, n+1, 3) array_like
        The K candidates (branch combinations) at each of S path points, point 0 the start.
    ok : (S, K) array_like of bool
        The candidate exists there.
    start : int
        The candidate followed from point 0 (it must exist there).
    jump_tol : float, optional
        The largest joint displacement between two points still counted as continuous.

    Returns
    -------
    chosen : (S,) int array
        The candidate at each point, -1 after the stop.
    last : int
        The last point reached.
    reason : str
        "end of path", "spheres miss" or "branch lost".
    """
    j = np.asarray(joints, float)
    ok = np.asarray(ok, bool)
    if j.ndim != 4 or ok.shape != j.shape[:2]:
        raise ValueError(f"joints, ok: expected shapes (S, K, n+1, 3) and (S, K), got {j.shape} and {ok.shape}")
    if not 0 <= start < j.shape[1] or not ok[0, start]:
        raise ValueError(f"start: candidate {start!r} does not exist at the first point")
    chosen = np.full(j.shape[0], -1, dtype=int)
    chosen[0] = start
    for s in range(1, j.shape[0]):
        if not ok[s].any():
            return chosen, s - 1, "spheres miss"
        with np.errstate(invalid="ignore"):
            d = np.max(np.linalg.norm(j[s] - j[s - 1, chosen[s - 1]], axis=-1), axis=-1)
        d = np.where(ok[s], d, np.inf)
        k = int(np.argmin(d))
        if d[k] > jump_tol:
            return chosen, s - 1, "branch lost"
        chosen[s] = k
    return chosen, j.shape[0] - 1, "end of path"


def _run_extent(mask: np.ndarray) -> int:
    """Number of leading True values (index of the first False), len if none."""
    bad = np.flatnonzero(~mask)
    return int(bad[0]) if bad.size else int(mask.size)


@dataclass(frozen=True)
class PathLeg:
    """One direction of a path from the start pose, followed from one start branch combination.

    Attributes
    ----------
    start : str
        The name of the start combination.
    s : (S,) float array
        The path parameter (0 at the start pose).
    chosen : (S,) int array
        The candidate index followed; names : (S,) list of str, its combination name.
    names : list of str
        The combination name at each point.
    solvable, within, free : float or None
        How far (in units of s) the followed configuration exists / stays inside the joint box from the
        start / and also clears the Section 4.1 cylinder (d_min > delta); None where that fails at the
        start already.
    reason : str
        Why following stopped.
    limit_reason : str
        What ended ``within`` ('' if it did not end).
    label_swaps : int
        How often the gsj_core +/- label of the followed configuration changed.
    paper_label_swaps : int
        How often the "+"/"-" of Eq. (9) as printed (the larger/smaller p_z root) changed.
    joints : (S, n+1, 3) float array
        The followed configuration; beta, gamma : (S, n) its joint angles.
    beta, gamma : (S, n) float arrays
        Its joint angles, rad.
    ok_limits : (S,) bool array
        Inside the joint box.
    solve_error : float
        The largest position/approach error of gsj_core.solve along it (forward-kinematics check).
    """

    start: str
    s: np.ndarray
    chosen: np.ndarray
    names: list
    solvable: float
    within: float | None
    free: float | None
    reason: str
    limit_reason: str
    label_swaps: int
    paper_label_swaps: int
    joints: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    ok_limits: np.ndarray
    solve_error: float

    def summary(self) -> dict:
        """The leg without its arrays, JSON-ready.

        Returns
        -------
        dict
        """
        return {"start": self.start, "solvable": self.solvable, "within_limits": self.within,
                "collision_free": self.free, "reason": self.reason, "limit_reason": self.limit_reason,
                "label_swaps": self.label_swaps, "paper_label_swaps": self.paper_label_swaps,
                "solve_error": self.solve_error}


@dataclass(frozen=True)
class PathResult:
    """A path in both directions from the start pose.

    Attributes
    ----------
    name : str
        'x', 'y', 'z' or 'circle'.
    unit : str
        'length' or 'deg'.
    step : float
        The spacing of the path parameter.
    distances : (2n-5,) float array
        The distances held.
    legs : dict
        legs[sign][start name] -> PathLeg, sign '+' or '-'.
    best : dict
        Per sign, the largest within-limits extent over the start combinations, which one, and the
        largest solvable extent.
    shown : str
        The start combination drawn (the largest total within-limits extent; ties: ``prefer``, then
        gsj_core order).
    solvable_intervals : list of [float, float]
        Runs of the scanned parameter where some combination exists (connected to the start or not).
    """

    name: str
    unit: str
    step: float
    distances: np.ndarray
    legs: dict
    best: dict
    shown: str
    solvable_intervals: list

    def summary(self) -> dict:
        """The path without its arrays, JSON-ready.

        Returns
        -------
        dict
        """
        return {"name": self.name, "unit": self.unit, "step": self.step, "distances": self.distances.tolist(),
                "best": self.best, "shown": self.shown, "solvable_intervals": self.solvable_intervals,
                "legs": {sg: {nm: leg.summary() for nm, leg in legs.items()} for sg, legs in self.legs.items()}}


def _limit_reason(chain: Chain, beta, gamma) -> str:
    names = []
    for i in range(chain.n):
        if not (chain.beta_lo[i] - 1e-9 <= beta[i] <= chain.beta_hi[i] + 1e-9):
            names.append(f"beta{i + 1} = {np.degrees(beta[i]):.1f} deg")
        if not (chain.gamma_lo[i] - 1e-9 <= gamma[i] <= chain.gamma_hi[i] + 1e-9):
            names.append(f"gamma{i + 1} = {np.degrees(gamma[i]):.1f} deg")
    return "joint limit: " + ", ".join(names) if names else ""


def _leg(chain, sol, clear, labels, br, names, s_values, k0, nm, jump_tol) -> PathLeg:
    """Start combination k0 followed along the solved path ``sol``."""
    chosen, last, reason = track_branch(sol.joints, sol.feasible, k0, jump_tol)
    idx = np.arange(last + 1)
    c = chosen[: last + 1]
    within = sol.within_limits[idx, c]
    free = within & (clear[idx, c] > chain.link_radius)
    n_in, n_free = _run_extent(within), _run_extent(free)
    ext = lambda m: float(abs(s_values[m - 1])) if m > 0 else None       # noqa: E731
    limit_reason = ""
    if n_in <= last:
        limit_reason = _limit_reason(chain, sol.beta[n_in, c[n_in]], sol.gamma[n_in, c[n_in]])
    if reason == "spheres miss" and last + 1 < len(s_values):
        sec = sol.section_feasible[last + 1, c[-1]]
        first_bad = int(np.flatnonzero(~sec)[0]) if (~sec).any() else None
        if first_bad is not None:
            reason = f"spheres miss (section {chain.n - 2 - first_bad})"
    lab = labels[idx, c]
    label_swaps = int(np.sum(np.any(br[c[1:]] != br[c[:-1]], axis=-1)))
    paper_swaps = int(np.sum(np.any(lab[1:] != lab[:-1], axis=-1)))
    return PathLeg(nm, s_values[: last + 1], c, [names[i] for i in c], ext(last + 1), ext(n_in), ext(n_free),
                   reason, limit_reason, label_swaps, paper_swaps, sol.joints[idx, c], sol.beta[idx, c],
                   sol.gamma[idx, c], within,
                   float(max(sol.position_error[idx, c].max(), sol.approach_error[idx, c].max())))


def follow_path(chain: Chain, targets, distances, space: Cylinder, s_values, jump_tol: float = 0.1,
                starts=None) -> tuple[dict, np.ndarray]:
    """Solve every target of a path for constant ``distances`` in every branch combination and follow
    each start combination that exists at the start by continuity (:func:`track_branch`).

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    targets : (S, 4, 4) array_like
        The targets, ``targets[0]`` the start pose.
    distances : (2n-5,) array_like
        The distances held.
    space : Cylinder
        The narrow space (for the collision-free extent).
    s_values : (S,) array_like
        The path parameter of each target.
    jump_tol : float, optional
        Passed to :func:`track_branch`.
    starts : collection of str, optional
        The start combinations followed (names; default all).

    Returns
    -------
    legs : dict
        {start name: PathLeg}.
    solvable : (S,) bool array
        Some combination exists at that target.
    """
    tg = np.asarray(targets, float)
    s_values = np.asarray(s_values, float)
    if tg.ndim != 3 or tg.shape[1:] != (4, 4) or len(tg) != len(s_values):
        raise ValueError(f"targets, s_values: expected (S, 4, 4) and (S,), got {tg.shape} and {s_values.shape}")
    br = branch_combinations(chain)
    names = [branch_name(b) for b in br]
    sol = solve(chain, tg[:, None], distances, br[None])
    clear = link_axis_clearances(space, sol.joints).min(axis=-1)
    labels = paper_labels(sol.joints)                                       # (S, K, n-2) paper's "+"
    legs = {}
    for k0, nm in enumerate(names):
        if (starts is None or nm in starts) and sol.feasible[0, k0]:
            legs[nm] = _leg(chain, sol, clear, labels, br, names, s_values, k0, nm, jump_tol)
    return legs, sol.feasible.any(axis=1)


def _intervals(s_values: np.ndarray, mask: np.ndarray) -> list:
    """[first, last] parameter of each run of True (s_values increasing)."""
    out = []
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        out.append([float(s_values[a]), float(s_values[b - 1])])
    return out


def summarise_path(name: str, unit: str, step: float, distances, legs: dict, masks: dict,
                   prefer: str | None = None) -> PathResult:
    """Both directions of a path, summed up: the best extents, the start combination shown, the solvable
    runs.

    Parameters
    ----------
    name : str
        'x', 'y', 'z' or 'circle'.
    unit : str
        'length' or 'deg'.
    step : float
        The spacing of the path parameter.
    distances : (2n-5,) array_like
        The distances held.
    legs : dict
        legs[sign][start name] -> PathLeg, from :func:`follow_path` for sign '+' and '-'.
    masks : dict
        masks[sign] = (s_values, solvable) of that direction, s_values starting at 0.
    prefer : str, optional
        The start combination shown on a tie.

    Returns
    -------
    PathResult
    """
    best = {}
    totals = {}
    for sg, by_start in legs.items():
        ext = {nm: (leg.within if leg.within is not None else 0.0) for nm, leg in by_start.items()}
        top = max(ext.values()) if ext else 0.0
        winner = next((nm for nm, v in ext.items() if v == top), None)
        solv = max((leg.solvable for leg in by_start.values()), default=0.0)
        best[sg] = {"within_limits": top, "start": winner, "solvable": solv}
        for nm, v in ext.items():
            totals[nm] = totals.get(nm, 0.0) + v
    order = list(totals)
    rank = lambda nm: (totals[nm], nm == prefer, -order.index(nm))                     # noqa: E731
    shown = max(totals, key=rank) if totals else None
    (sp, mp), (sm, mm) = masks["+"], masks["-"]
    s_all = np.r_[sm[::-1], sp[1:]]
    m_all = np.r_[mm[::-1], mp[1:]]
    return PathResult(name, unit, step, np.asarray(distances, float), legs, best, shown,
                      _intervals(s_all + 0.0, m_all))
