"""A distribution of arms for training one policy on many chains (the ``arms=`` kwarg of TunnelReach).

:class:`ArmSampler` draws a :class:`gsj_core.Chain` from a generator with explicit ranges: the number of
universal joints n, the link lengths (mixed within an arm: each link drawn on its own), one twist per
arm, one symmetric joint limit per arm (the same for beta and gamma), and the link radius delta as a
fraction of the arm's mean link length (the Eq. 16 envelope). Every range is closed ``(lo, hi)`` with
``lo <= hi`` (``lo == hi`` fixes the quantity).
"""

from __future__ import annotations

import math

import numpy as np

from gsj_core import Chain

__all__ = ["ArmSampler", "MIXED", "arm_sampler"]

#: the ranges of issue 11's distribution: n 4-16, lengths 0.5-1.5, twist 0-20 deg, limits 15-35 deg,
#: link radius 0.1-0.3 of the mean link length
MIXED = {"n": (4, 16), "length": (0.5, 1.5), "twist_deg": (0.0, 20.0), "limit_deg": (15.0, 35.0),
         "radius_frac": (0.1, 0.3)}


def _pair(name, v, lo_ok, hi_ok, integer=False):
    if (not isinstance(v, (tuple, list)) or len(v) != 2
            or not all(isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) for x in v)):
        raise ValueError(f"arms[{name!r}]: expected a pair (lo, hi) of numbers, got {v!r}")
    lo, hi = v
    if integer and (int(lo) != lo or int(hi) != hi):
        raise ValueError(f"arms[{name!r}]: expected integers, got {v!r}")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo_ok <= lo <= hi <= hi_ok):
        raise ValueError(f"arms[{name!r}]: expected {lo_ok} <= lo <= hi <= {hi_ok}, got {v!r}")
    return (int(lo), int(hi)) if integer else (float(lo), float(hi))


class ArmSampler:
    """Draws arms uniformly within explicit ranges.

    Parameters
    ----------
    n : tuple of int
        (lo, hi) number of universal joints, inclusive, 4 <= lo <= hi <= 64.
    length : tuple of float
        (lo, hi) of every link length (drawn per link), 0 < lo.
    twist_deg : tuple of float
        (lo, hi) of the arm's twist alpha (deg, one per arm), within [0, 90].
    limit_deg : tuple of float
        (lo, hi) of the arm's symmetric joint limit (deg, beta and gamma in [-lim, lim]), within [1, 60].
    radius_frac : tuple of float
        (lo, hi) of the link radius as a fraction of the arm's mean link length, within [0, 0.45].

    Attributes
    ----------
    ranges : dict of str to tuple
        The ranges above, validated.
    """

    def __init__(self, n=MIXED["n"], length=MIXED["length"], twist_deg=MIXED["twist_deg"],
                 limit_deg=MIXED["limit_deg"], radius_frac=MIXED["radius_frac"]):
        self.ranges = {"n": _pair("n", n, 4, 64, integer=True), "length": _pair("length", length, 1e-6, 1e6),
                       "twist_deg": _pair("twist_deg", twist_deg, 0.0, 90.0),
                       "limit_deg": _pair("limit_deg", limit_deg, 1.0, 60.0),
                       "radius_frac": _pair("radius_frac", radius_frac, 0.0, 0.45)}

    def sample(self, rng: np.random.Generator) -> Chain:
        """One arm drawn from ``rng``.

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        gsj_core.Chain
        """
        r = self.ranges
        n = int(rng.integers(r["n"][0], r["n"][1] + 1))
        lengths = rng.uniform(r["length"][0], r["length"][1], n)
        twist = math.radians(rng.uniform(*r["twist_deg"]))
        lim = math.radians(rng.uniform(*r["limit_deg"]))
        radius = float(rng.uniform(*r["radius_frac"]) * lengths.mean())
        lo, hi = np.full(n, -lim), np.full(n, lim)
        return Chain(n, lengths, np.full(n, twist), lo, hi, lo.copy(), hi.copy(), radius)

    def to_dict(self) -> dict:
        """The ranges as plain lists (JSON, model metadata)."""
        return {k: list(v) for k, v in self.ranges.items()}

    def __repr__(self) -> str:
        return f"ArmSampler({', '.join(f'{k}={v}' for k, v in self.ranges.items())})"


def arm_sampler(arms) -> ArmSampler:
    """An :class:`ArmSampler` from the ``arms=`` kwarg as a user writes it.

    Parameters
    ----------
    arms : str or dict or ArmSampler
        ``"mixed"`` (:data:`MIXED`), a dict of some of :data:`MIXED`'s keys (the rest from MIXED), or a
        sampler.

    Returns
    -------
    ArmSampler

    Raises
    ------
    ValueError
        For anything else, or an unknown key.
    """
    if isinstance(arms, ArmSampler):
        return arms
    if isinstance(arms, str):
        if arms != "mixed":
            raise ValueError(f"arms: expected 'mixed', a dict of ranges {sorted(MIXED)} or an ArmSampler, got {arms!r}")
        return ArmSampler()
    if isinstance(arms, dict):
        bad = sorted(set(arms) - set(MIXED))
        if bad:
            raise ValueError(f"arms: unknown key {bad[0]!r} (expected some of {sorted(MIXED)})")
        return ArmSampler(**{**MIXED, **arms})
    raise ValueError(f"arms: expected 'mixed', a dict of ranges or an ArmSampler, got {type(arms).__name__}")
