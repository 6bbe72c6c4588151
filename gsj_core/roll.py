"""The roll the closed form leaves free, and how to zero it (beyond the paper; MATH.md).

The closed form meets p_n and a_n (5 constraints); n_n and s_n follow from the chosen distances. A user
who needs the full 6-DOF pose can hold all distances but one and search that one for a root of the roll
error: :func:`zero_roll` scans the distance's interval with one batched solve, brackets a sign change of
the roll error (ignoring the +/-pi wrap), and bisects it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import bool_array, finite_array, pose_array
from .chain import Chain
from .distances import distance_bounds
from .solve import Solution, solve

__all__ = ["RollFix", "zero_roll"]


@dataclass(frozen=True)
class RollFix:
    """Result of :func:`zero_roll`.

    Attributes
    ----------
    found : bool
        A root was bracketed and refined.
    value : float
        The distance value (NaN if not found).
    distances : numpy.ndarray
        (2n-5,) the full distances vector with ``value`` in place.
    solution : Solution or None
        The Solution at ``distances`` (roll_error ~ 0 when found).
    bracket : tuple or None
        (lo, hi) of the refined sign change.
    reason : str
        Why nothing was found ('' when found).
    """

    found: bool
    value: float
    distances: np.ndarray
    solution: Solution | None
    bracket: tuple | None
    reason: str


def zero_roll(chain: Chain, tip_pose, distances, branches, index: int, interval=None,
              samples: int = 256, tol: float = 1e-12, require_limits: bool = True) -> RollFix:
    """Find distances[index] so that the roll error of :func:`gsj_core.solve` is zero.

    Parameters
    ----------
    chain : Chain
        The arm.
    tip_pose : array_like
        (4, 4) one target.
    distances : array_like
        (2n-5,) distances in the paper's order; all but ``index`` are held.
    branches : array_like
        (n-2,) booleans.
    index : int
        Which distance to search, 0 <= index < 2n-5.
    interval : tuple of float, optional
        (lo, hi) to search, 0 < lo < hi; default the Eq. (11) bounds of that distance.
    samples : int, optional
        Grid points of the scan (>= 4).
    tol : float, optional
        Relative width at which the bisection stops.
    require_limits : bool, optional
        Use only brackets whose ends are within the joint limits.

    Returns
    -------
    RollFix
        Of several roots, the one nearest the given distance.

    Raises
    ------
    ValueError
        Naming the argument: wrong shapes, a bad ``index``, ``interval`` or ``samples``.
    """
    tip = pose_array("tip_pose", tip_pose)
    if tip.shape != (4, 4):
        raise ValueError(f"tip_pose: expected one 4x4 pose, got shape {tip.shape}")
    dist = finite_array("distances", distances)
    if dist.shape != (chain.n_distances,):
        raise ValueError(f"distances: expected shape ({chain.n_distances},), got {dist.shape}")
    br = bool_array("branches", branches)
    if br.shape != (chain.n_sections,):
        raise ValueError(f"branches: expected shape ({chain.n_sections},), got {br.shape}")
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < chain.n_distances:
        raise ValueError(f"index: expected an integer in [0, {chain.n_distances - 1}], got {index!r}")
    if samples < 4:
        raise ValueError(f"samples: expected at least 4, got {samples}")
    if interval is None:
        b = distance_bounds(chain)
        lo, hi = float(b.lower[index]), float(b.upper[index])
    else:
        lo, hi = (float(v) for v in finite_array("interval", interval).reshape(2))
        if not 0 < lo < hi:
            raise ValueError(f"interval: expected 0 < lo < hi, got {interval!r}")
    grid = np.linspace(lo, hi, samples)
    cand = np.repeat(dist[None, :], samples, axis=0)
    cand[:, index] = grid
    sol = solve(chain, tip, cand, br)
    ok = sol.within_limits if require_limits else sol.feasible
    r = sol.roll_error
    pair_ok = ok[:-1] & ok[1:] & (np.sign(r[:-1]) != np.sign(r[1:])) & (np.abs(r[:-1]) < np.pi / 2) \
        & (np.abs(r[1:]) < np.pi / 2)
    if not np.any(pair_ok):
        why = "no admissible value" if not np.any(ok) else "the roll error does not change sign on the interval"
        return RollFix(False, float("nan"), dist, None, None, why)
    idx = np.flatnonzero(pair_ok)
    k = idx[np.argmin(np.abs(grid[idx] - dist[index]))]
    a, b_ = grid[k], grid[k + 1]
    ra = r[k]

    def roll_at(x):
        d = dist.copy()
        d[index] = x
        return solve(chain, tip, d, br), d

    for _ in range(200):
        m = 0.5 * (a + b_)
        s, _ = roll_at(m)
        rm = float(s.roll_error)
        if not np.isfinite(rm):      # left the feasible set inside the bracket: stop at the best end
            break
        if np.sign(rm) == np.sign(ra):
            a, ra = m, rm
        else:
            b_ = m
        if b_ - a <= tol * max(1.0, abs(m)):
            break
    x = 0.5 * (a + b_)
    s, d = roll_at(x)
    return RollFix(True, float(x), d, s, (float(a), float(b_)), "")
