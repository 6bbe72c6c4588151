"""The arm: n identical universal joints (UJ), n links (paper Section 2, Figure 1).

Link ``i`` has length ``l_i`` and a constant twist ``alpha_i`` about its own axis; UJ ``i`` turns by
``beta_i`` about ``y_{i-1}`` and ``gamma_i`` about ``x_{i-1}`` (Eq. 1). The joint limits are a box per
joint, ``beta_lo[i] <= beta_i <= beta_hi[i]`` and likewise for gamma (the paper: +/-25 deg, a box, not a
cone). ``link_radius`` is the envelope radius delta of every link (Eq. 16), used by collision checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array

__all__ = ["Chain"]

_HALF_PI = np.pi / 2


def _per_joint(name: str, value, n: int) -> np.ndarray:
    arr = finite_array(name, value)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or an array of shape ({n},), got shape {arr.shape}")
    arr = arr.astype(float, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Chain:
    """A 2n-DOF arm of n universal joints.

    Attributes
    ----------
    n : int
        Number of universal joints (and links), ``n >= 3``.
    lengths : (n,) array
        Link lengths ``l_1 .. l_n`` (> 0).
    twists : (n,) array
        Constant twist ``alpha_i`` of link i about its axis, radians, in ``[-pi/2, pi/2]`` (Eq. 5).
    beta_lo, beta_hi, gamma_lo, gamma_hi : (n,) arrays
        Joint limits in radians, strictly inside ``(-pi/2, pi/2)`` (the range of Eq. 6), ``lo < hi``.
    link_radius : float
        Envelope radius delta of every link (> 0).
    """

    n: int
    lengths: np.ndarray
    twists: np.ndarray
    beta_lo: np.ndarray
    beta_hi: np.ndarray
    gamma_lo: np.ndarray
    gamma_hi: np.ndarray
    link_radius: float = 0.2

    def __init__(self, n, lengths, twists, beta_lo, beta_hi, gamma_lo, gamma_hi, link_radius=0.2):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise ValueError(f"n: expected an integer >= 3, got {n!r}")
        n = int(n)
        if n < 3:
            raise ValueError(f"n: expected an integer >= 3 (the closed form needs three joints), got {n}")
        lengths = _per_joint("lengths", lengths, n)
        if np.any(lengths <= 0):
            raise ValueError(f"lengths: expected every link length > 0, got {lengths.tolist()}")
        twists = _per_joint("twists", twists, n)
        if np.any(np.abs(twists) > _HALF_PI):
            raise ValueError(f"twists: expected every alpha in [-pi/2, pi/2], got {twists.tolist()}")
        limits = {}
        for name, value in (("beta_lo", beta_lo), ("beta_hi", beta_hi), ("gamma_lo", gamma_lo), ("gamma_hi", gamma_hi)):
            arr = _per_joint(name, value, n)
            if np.any(np.abs(arr) >= _HALF_PI):
                raise ValueError(f"{name}: expected every limit strictly inside (-pi/2, pi/2), got {arr.tolist()}")
            limits[name] = arr
        for angle in ("beta", "gamma"):
            lo, hi = limits[f"{angle}_lo"], limits[f"{angle}_hi"]
            if np.any(lo >= hi):
                raise ValueError(f"{angle}_lo, {angle}_hi: expected lo < hi at every joint, got lo={lo.tolist()}, hi={hi.tolist()}")
        radius = finite_array("link_radius", link_radius)
        if radius.ndim != 0 or float(radius) <= 0:
            raise ValueError(f"link_radius: expected a positive scalar, got {link_radius!r}")
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "twists", twists)
        for name, arr in limits.items():
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "link_radius", float(radius))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def uniform(cls, n: int, length: float = 1.0, twist: float = np.deg2rad(9.0),
                limit: float = np.deg2rad(25.0), link_radius: float = 0.2) -> "Chain":
        """n identical links and joints; defaults are the paper's (l = 1, alpha = 9 deg, +/-25 deg box,
        envelope 0.2)."""
        lim = finite_array("limit", limit)
        if lim.ndim != 0 or not (0 < float(lim) < _HALF_PI):
            raise ValueError(f"limit: expected a scalar in (0, pi/2), got {limit!r}")
        lim = float(lim)
        return cls(n, length, twist, -lim, lim, -lim, lim, link_radius)

    @classmethod
    def paper(cls) -> "Chain":
        """The arm of the paper's Section 4: n = 5, l_i = 1.0, alpha_i = 9 deg, |beta|, |gamma| <= 25 deg,
        link envelope delta = 0.2."""
        return cls.uniform(5)

    # ------------------------------------------------------------------ derived
    @property
    def n_distances(self) -> int:
        """Number of free distances of the closed form, ``2n - 5`` (Section 3.3.1)."""
        return 2 * self.n - 5

    @property
    def n_sections(self) -> int:
        """Number of sphere intersections (sections i = n-2 .. 1), one branch each: ``n - 2``."""
        return self.n - 2

    @property
    def max_bend(self) -> np.ndarray:
        """Largest bend angle theta at each joint allowed by the box: cos(theta) = cos(beta) cos(gamma)
        (the z axis of frame i in frame i-1 is (s_beta c_gamma, -s_gamma, c_beta c_gamma), Eq. 2)."""
        b = np.maximum(np.abs(self.beta_lo), np.abs(self.beta_hi))
        g = np.maximum(np.abs(self.gamma_lo), np.abs(self.gamma_hi))
        return np.arccos(np.cos(b) * np.cos(g))

    @property
    def reach(self) -> float:
        """Sum of the link lengths."""
        return float(self.lengths.sum())

    def within_limits(self, beta, gamma, tol: float = 1e-9) -> np.ndarray:
        """True where every beta_i, gamma_i of (..., n) arrays lies in the box (with ``tol`` slack)."""
        beta = np.asarray(beta, dtype=float)
        gamma = np.asarray(gamma, dtype=float)
        ok = (beta >= self.beta_lo - tol) & (beta <= self.beta_hi + tol)
        ok &= (gamma >= self.gamma_lo - tol) & (gamma <= self.gamma_hi + tol)
        return np.all(ok, axis=-1)

    def __repr__(self) -> str:
        return (f"Chain(n={self.n}, lengths={np.round(self.lengths, 4).tolist()}, "
                f"twists_deg={np.round(np.rad2deg(self.twists), 3).tolist()}, "
                f"beta=[{np.rad2deg(self.beta_lo).min():.1f}, {np.rad2deg(self.beta_hi).max():.1f}] deg, "
                f"gamma=[{np.rad2deg(self.gamma_lo).min():.1f}, {np.rad2deg(self.gamma_hi).max():.1f}] deg, "
                f"link_radius={self.link_radius})")
