"""The arm: n identical universal joints (UJ), n links (paper Section 2, Figure 1).

Link ``i`` has length ``l_i`` and a constant twist ``alpha_i`` about its own axis; UJ ``i`` turns by
``beta_i`` about ``y_{i-1}`` and ``gamma_i`` about ``x_{i-1}`` (Eq. 1). The joint limits are a box per
joint, ``beta_lo[i] <= beta_i <= beta_hi[i]`` and likewise for gamma (the paper: +/-25 deg, a box, not a
cone). ``link_radius`` is the envelope radius delta of every link (Eq. 16), used by collision checks.

Arm files (docs/arms.md): :meth:`Chain.from_dict`, :meth:`Chain.to_dict`, :meth:`Chain.from_file` and
:meth:`Chain.to_file` read and write an arm as a dict, JSON or YAML, e.g. the short form
``{"n": 8, "length": 1.0, "twist_deg": 9, "limit_deg": 25, "link_radius": 0.2}``; ``ARM_KEYS`` lists
every key by the quantity it sets, ``ARM_DEFAULTS`` the paper's values taken for absent keys.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._validate import finite_array
from .atomic import write_text_atomic
from .arm_file import ARM_DEFAULTS, ARM_KEYS, ArmKeyError, arm_kwargs, arm_text, read_arm_mapping

__all__ = ["Chain", "ARM_KEYS", "ARM_DEFAULTS"]

_HALF_PI = np.pi / 2
_ARRAY_FIELDS = ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi")


def _all_equal(arr: np.ndarray) -> bool:
    return bool(np.all(arr == arr[0]))


def _degrees(rad: np.ndarray) -> np.ndarray:
    """Degrees of each angle: the shortest decimal (<= 15 digits) that np.deg2rad maps back to it, else
    np.rad2deg's value."""
    out = np.rad2deg(rad)
    for k, (r, x) in enumerate(zip(rad.tolist(), out.tolist())):
        for digits in range(1, 16):
            y = float(f"{x:.{digits}g}")
            if float(np.deg2rad(y)) == r:
                out[k] = y
                break
    return out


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
    """A 2n-DOF arm of n universal joints (Eq. 1-3).

    Parameters
    ----------
    n : int
        Number of universal joints, ``n >= 3``.
    lengths, twists, beta_lo, beta_hi, gamma_lo, gamma_hi : float or array_like of shape (n,)
        One value for every joint or one per joint (radians for the angles), as the attributes below.
    link_radius : float, default 0.2
        The envelope radius delta of every link.

    Raises
    ------
    ValueError
        Naming the argument: n not an integer >= 3, a value not finite or of the wrong shape, a length
        <= 0, a twist outside ``[-pi/2, pi/2]``, a limit not strictly inside ``(-pi/2, pi/2)``, ``lo >= hi``,
        a link radius <= 0.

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
        envelope 0.2).

        Parameters
        ----------
        n : int
            Number of universal joints, ``n >= 3``.
        length : float, default 1.0
            Every link's length (> 0).
        twist : float, default deg2rad(9)
            Every link's twist alpha, radians.
        limit : float, default deg2rad(25)
            The symmetric box ``-limit <= beta, gamma <= limit`` at every joint, radians in ``(0, pi/2)``.
        link_radius : float, default 0.2
            The envelope radius delta.

        Returns
        -------
        Chain
        """
        lim = finite_array("limit", limit)
        if lim.ndim != 0 or not (0 < float(lim) < _HALF_PI):
            raise ValueError(f"limit: expected a scalar in (0, pi/2), got {limit!r}")
        lim = float(lim)
        return cls(n, length, twist, -lim, lim, -lim, lim, link_radius)

    @classmethod
    def paper(cls) -> "Chain":
        """The arm of the paper's Section 4: n = 5, l_i = 1.0, alpha_i = 9 deg, |beta|, |gamma| <= 25 deg,
        link envelope delta = 0.2.

        Returns
        -------
        Chain
        """
        return cls.uniform(5)

    # ------------------------------------------------------------------ arm files (dicts, JSON, YAML)
    @classmethod
    def from_dict(cls, d: Mapping, source: str | None = None) -> "Chain":
        """The arm described by a dict in the arm-file format (docs/arms.md).

        Parameters
        ----------
        d : Mapping
            ``n`` (required, integer >= 3) and optionally: the links ``length`` (one for all) or
            ``lengths`` (one per link), the twists ``twist_deg`` / ``twists_deg`` (or in radians
            ``twist`` / ``twists``), the joint limits ``limit_deg`` (symmetric, every angle) and
            ``beta_limits_deg`` / ``gamma_limits_deg`` (one ``[lo, hi]`` for all joints or one pair per
            joint; in radians ``limit``, ``beta_limits``, ``gamma_limits``), and ``link_radius`` (the
            envelope delta, Eq. 16). Absent keys take the paper's values (l = 1, alpha = 9 deg,
            +/-25 deg, delta = 0.2), as :meth:`uniform` does. ``limit_deg`` sets the angle whose own
            limits key is absent.
        source : str, optional
            Where the dict came from (a file name), put in front of every error message.

        Returns
        -------
        Chain

        Raises
        ------
        ValueError
            One line naming the key and what was expected: an unknown key, a missing ``n``, a value that
            is not a number, not finite, out of range, a list of the wrong length, ``lo >= hi``, or two
            keys for the same quantity.
        """
        where = f"{source}: " if source else ""
        try:
            kwargs = arm_kwargs(d)
        except ArmKeyError as exc:
            raise ValueError(f"{where}{exc}") from None
        try:
            return cls(**kwargs)
        except ValueError as exc:      # Chain's own checks: a backstop, arm_kwargs checks every key first
            raise ValueError(f"{where}arm: {exc}") from None

    def to_dict(self, degrees: bool = False) -> dict:
        """The arm as an arm-file dict (plain Python numbers): ``Chain.from_dict(c.to_dict())``
        rebuilds ``c`` exactly (every float to full precision).

        Parameters
        ----------
        degrees : bool, default False
            Angles in degrees (``twist_deg``, ``limit_deg``, ...), the form people write: each the
            shortest decimal whose ``np.deg2rad`` is the angle when there is one of at most 15 digits
            (30.0, not 29.999999999999996), else ``np.rad2deg`` of it, which may read back one bit off.
            The radians form (``twist``, ``limit``, ...) always round-trips exactly.

        Returns
        -------
        dict
            The shortest form: one value where every joint has the same (``length``, ``twist``,
            ``limit`` for a symmetric box equal for beta and gamma, one ``[lo, hi]`` for
            ``beta_limits`` / ``gamma_limits``), else one value per joint.
        """
        conv = _degrees if degrees else (lambda a: a)
        suffix = "_deg" if degrees else ""
        out = {"n": self.n}
        if _all_equal(self.lengths):
            out["length"] = float(self.lengths[0])
        else:
            out["lengths"] = self.lengths.tolist()
        tw = conv(self.twists)
        if _all_equal(tw):
            out["twist" + suffix] = float(tw[0])
        else:
            out["twists" + suffix] = tw.tolist()
        lims = [conv(a) for a in (self.beta_lo, self.beta_hi, self.gamma_lo, self.gamma_hi)]
        b_lo, b_hi, g_lo, g_hi = lims
        if (_all_equal(np.concatenate(lims[1::2]))
                and np.array_equal(b_lo, -b_hi) and np.array_equal(g_lo, -g_hi)):
            out["limit" + suffix] = float(b_hi[0])
        else:
            for angle, lo, hi in (("beta", b_lo, b_hi), ("gamma", g_lo, g_hi)):
                if _all_equal(lo) and _all_equal(hi):
                    out[f"{angle}_limits{suffix}"] = [float(lo[0]), float(hi[0])]
                else:
                    out[f"{angle}_limits{suffix}"] = np.stack([lo, hi], axis=1).tolist()
        out["link_radius"] = self.link_radius
        return out

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "Chain":
        """The arm of an arm file: JSON (``.json``) or YAML (``.yaml``, ``.yml``), format as
        :meth:`from_dict`.

        Parameters
        ----------
        path : str or os.PathLike
            The file.

        Returns
        -------
        Chain

        Raises
        ------
        ValueError
            One line naming the file: missing or unreadable, not valid JSON/YAML, a repeated key, not a
            mapping at the top, or any error of :meth:`from_dict`.
        """
        return cls.from_dict(read_arm_mapping(path), source=str(os.fspath(path)))

    def to_file(self, path: str | os.PathLike, degrees: bool = False) -> None:
        """Write :meth:`to_dict` as JSON (``.json``) or YAML (``.yaml``, ``.yml``); with ``degrees=False``
        :meth:`from_file` reads back exactly this arm.

        Parameters
        ----------
        path : str or os.PathLike
            The file (its suffix picks the format); overwritten.
        degrees : bool, default False
            As in :meth:`to_dict`.

        Raises
        ------
        ValueError
            An unknown suffix, or a file that cannot be written (naming the file).
        """
        text = arm_text(path, self.to_dict(degrees=degrees))
        try:
            write_text_atomic(os.fspath(path), text)
        except OSError as exc:
            raise ValueError(f"{os.fspath(path)}: cannot write the arm file ({exc.strerror or exc})") from None

    def same_as(self, other: "Chain") -> bool:
        """True when ``other`` is a Chain with exactly (bit for bit) the same n, lengths, twists, limits and
        link radius.

        Parameters
        ----------
        other : Chain

        Returns
        -------
        bool
        """
        if not isinstance(other, Chain) or other.n != self.n or other.link_radius != self.link_radius:
            return False
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in _ARRAY_FIELDS)

    # ------------------------------------------------------------------ derived
    @property
    def n_distances(self) -> int:
        """int: Number of free distances of the closed form, ``2n - 5`` (Section 3.3.1)."""
        return 2 * self.n - 5

    @property
    def n_sections(self) -> int:
        """int: Number of sphere intersections (sections i = n-2 .. 1, Eq. 7-9), one branch each: ``n - 2``."""
        return self.n - 2

    @property
    def max_bend(self) -> np.ndarray:
        """(n,) ndarray: Largest bend angle theta at each joint allowed by the box, radians:
        cos(theta) = cos(beta) cos(gamma) (the z axis of frame i in frame i-1 is
        (s_beta c_gamma, -s_gamma, c_beta c_gamma), Eq. 2)."""
        b = np.maximum(np.abs(self.beta_lo), np.abs(self.beta_hi))
        g = np.maximum(np.abs(self.gamma_lo), np.abs(self.gamma_hi))
        return np.arccos(np.cos(b) * np.cos(g))

    @property
    def reach(self) -> float:
        """float: Sum of the link lengths (the distance of O_n from O_0 for the straight arm)."""
        return float(self.lengths.sum())

    def within_limits(self, beta, gamma, tol: float = 1e-9) -> np.ndarray:
        """True where every beta_i, gamma_i of (..., n) arrays lies in the box (with ``tol`` slack).

        Parameters
        ----------
        beta, gamma : array_like of shape (..., n)
            Joint angles, radians.
        tol : float, default 1e-9
            Slack allowed outside the box, radians.

        Returns
        -------
        ndarray of bool, shape (...)
        """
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

