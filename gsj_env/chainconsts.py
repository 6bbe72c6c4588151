"""The per-chain numbers of the hot path (:class:`ChainConstants`, computed once per chain and shared
between Problems) and :func:`chain_key`, the hashable identity of a chain's parameters."""

from __future__ import annotations

import math

import numpy as np

from gsj_core import Chain, distance_bounds

from . import geometry as geo
from .geometry_batch import intervals_batch

__all__ = ["ChainConstants", "chain_key", "SHARED_CHAINS"]

#: how many chains' constants :meth:`ChainConstants.shared` keeps (the oldest is dropped beyond)
SHARED_CHAINS = 32
_SHARED: dict = {}


class ChainConstants:
    """Per-chain numbers of the hot path as Python floats (computed once; share between Problems).

    Parameters
    ----------
    chain : gsj_core.Chain

    Attributes
    ----------
    lengths : list of float
        l_1..l_n. ``twists_cs``: (cos, sin) of every twist; ``beta_lo`` ... ``gamma_hi``: the joint box.
    max_bend : list of float
        max_bend[k], the bend cone of UJ k+1 (Eq. 11's l_v bound).
    inscribed : list of float
        inscribed[k], the largest bend of UJ k+1 that every direction realises inside the box (min of the
        |limits|: a bend up to it can never violate the box).
    lO_min, lO_max : dict of int to float
        The Eq. 11 l_O bounds per section; ``bounds`` the gsj_core.distance_bounds they come from.
    reach : float
        sum l_k; ``prefix_reach[k]`` = l_1 + ... + l_k.
    sections : tuple of int
        n-2, ..., 1, the order of placement.
    """

    def __init__(self, chain: Chain):
        if not isinstance(chain, Chain):
            raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
        self.chain = chain
        self._last_interval = None      # (arguments, Interval) of the last interval() call
        self.n = chain.n
        self.lengths = [float(x) for x in chain.lengths]
        self.twists_cs = [(math.cos(a), math.sin(a)) for a in chain.twists]
        self.beta_lo = [float(x) for x in chain.beta_lo]
        self.beta_hi = [float(x) for x in chain.beta_hi]
        self.gamma_lo = [float(x) for x in chain.gamma_lo]
        self.gamma_hi = [float(x) for x in chain.gamma_hi]
        self.max_bend = [float(x) for x in chain.max_bend]
        self.inscribed = [min(-self.beta_lo[k], self.beta_hi[k], -self.gamma_lo[k], self.gamma_hi[k], self.max_bend[k])
                          for k in range(self.n)]
        self.inscribed = [max(0.0, x) for x in self.inscribed]
        b = distance_bounds(chain)
        self.bounds = b
        self.lO_min = {i: float(b.lO_min[i]) for i in b.lO_min}
        self.lO_max = {i: float(b.lO_max[i]) for i in b.lO_max}
        self.reach = float(chain.reach)
        self.prefix_reach = [float(sum(self.lengths[:k])) for k in range(self.n + 1)]
        self.sections = tuple(range(self.n - 2, 0, -1))

    @classmethod
    def shared(cls, chain: Chain) -> "ChainConstants":
        """The constants of ``chain``, computed once per process for all equal chains (:func:`chain_key`).

        A :class:`gsj_env.Problem` built without ``constants`` takes these: an evaluation builds one Problem
        per target, and the Eq. (11) bounds (a numerical minimum over the joint box for sections >= 3) cost
        more than the rest of the Problem. The numbers are those of ``ChainConstants(chain)``; the object is
        shared (read only), its ``chain`` the first of the equal chains it was asked for.

        Parameters
        ----------
        chain : gsj_core.Chain

        Returns
        -------
        ChainConstants

        Raises
        ------
        ValueError
            When ``chain`` is not a Chain.
        """
        if not isinstance(chain, Chain):
            raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
        key = chain_key(chain)
        consts = _SHARED.get(key)
        if consts is None:
            consts = cls(chain)
            while len(_SHARED) >= SHARED_CHAINS:
                _SHARED.pop(next(iter(_SHARED)))
            _SHARED[key] = consts
        return consts

    def interval(self, section: int, p1, p2) -> geo.Interval:
        """The admissible interval of ``section`` (gsj_env.geometry.section_interval, Eq. 7-11).

        Parameters
        ----------
        section : int
            1..n-2 (not validated).
        p1, p2 : sequence of float
            O_{section+1} and O_{section+2} as 3-sequences of Python floats.

        Returns
        -------
        gsj_env.geometry.Interval
            Read only: the last one is kept, and the same arguments again return the same object (an
            observation and then a placement of one state ask for the same interval; equal floats give
            equal intervals, so only the time changes).
        """
        i = section
        key = (i, p1[0], p1[1], p1[2], p2[0], p2[1], p2[2])
        last = self._last_interval
        if last is not None and last[0] == key:     # the observation, then the placement, of one state
            return last[1]
        iv = geo.section_interval(i, p1, p2, self.lengths[i], self.lengths[i + 1], self.max_bend[i + 1],
                                  self.lO_min.get(i, 0.0), self.lO_max.get(i, 0.0), self.lengths[0])
        self._last_interval = (key, iv)
        return iv

    def intervals_many(self, section: int, P1, P2) -> tuple:
        """:meth:`interval` of K states of one section at once (gsj_env.geometry_batch.intervals_batch,
        compiled; the same numbers).

        Parameters
        ----------
        section : int
            1..n-2 (not validated).
        P1, P2 : numpy.ndarray
            (K, 3) float: O_{section+1} and O_{section+2} of each state.

        Returns
        -------
        ok : numpy.ndarray
            (K,) bool, each state's ``Interval.ok``.
        table : numpy.ndarray
            (K, 19) the intervals' numbers (gsj_env.geometry_batch.BATCH_COLUMNS).
        """
        i = section
        return intervals_batch(i, P1, P2, self.lengths[i], self.lengths[i + 1], self.max_bend[i + 1],
                               self.lO_min.get(i, 0.0), self.lO_max.get(i, 0.0), self.lengths[0])

    def sections_ok(self, section: int, P1, P2) -> np.ndarray:
        """Whether ``section`` has an admissible placement in each of K states: :meth:`interval`'s ``ok``
        row by row (:meth:`intervals_many`'s first output; the same arguments).

        Returns
        -------
        numpy.ndarray
            (K,) bool.
        """
        return self.intervals_many(section, P1, P2)[0]

    def bend_excess(self, joint_index: int, theta: float) -> float:
        """Fraction of the way from the inscribed cone to the bend cone of UJ joint_index+1.

        Parameters
        ----------
        joint_index : int
            0..n-1 (UJ joint_index+1).
        theta : float
            The bend angle there (rad).

        Returns
        -------
        float
            0 inside the inscribed cone, 1 at the bend cone's edge, > 1 beyond it.
        """
        lo, hi = self.inscribed[joint_index], self.max_bend[joint_index]
        if theta <= lo:
            return 0.0
        return (theta - lo) / max(hi - lo, 1e-9)


def chain_key(chain: Chain) -> tuple:
    """The parameters of a chain as a hashable tuple (equal chains, equal keys).

    Parameters
    ----------
    chain : gsj_core.Chain

    Returns
    -------
    tuple
    """
    return (chain.n, chain.lengths.tobytes(), chain.twists.tobytes(), chain.beta_lo.tobytes(),
            chain.beta_hi.tobytes(), chain.gamma_lo.tobytes(), chain.gamma_hi.tobytes(), float(chain.link_radius))
