"""``dls``: damped least squares from random seeds inside the joint box, the clear configuration first.

Where the closed form's search over distances struggles (a target whose solutions bend every joint close
to its limit, inside a narrow tunnel: most admissible placements leave the joint box or touch a wall),
the numerical IK starts from the joint box instead. One round:

1. ``seeds`` angle vectors drawn uniformly in the joint box shrunk by :data:`DLS_INSET` on every side;
2. :func:`gsj_core.dls_ik` (damped least squares on the 2n angles, clamped to that box after every step,
   compiled: ``compiled=True``; ``iters`` steps at most, tolerance :data:`DLS_TOL` on position and
   approach) moves every seed onto the target, :data:`DLS_CHUNK` steps at a time; after each chunk the
   seeds that converged are joint centres O_0..O_n (Eq. 1-3), inside the box by construction (so the
   closed form's recovery of their angles, Eq. 17-19, stays inside the true box), and the others
   iterate on from where they are only if none of those is clear (an easy target costs one chunk);
3. duplicates removed (seeds that converged to the same configuration: angles equal once rounded to
   multiples of :data:`DLS_SAME` rad), the new ones are checked against the walls one by one in the
   order the seeds were drawn, link by link (links n-1 .. 1; link n is fixed by the target and measured
   once, ``Problem.tip_clearance``), stopping at the first link that touches (clearance at or below
   :func:`agents.planners.base.clearance_floor`); the first configuration whose links all clear is the
   answer.

Up to ``rounds`` rounds of fresh seeds, and ``budget`` collision queries at most. When no round finds a
clear configuration, the first converged one is returned for the verification to judge (with the
reason), or none when no seed converged. Every seed comes from the planner's ``rng``: same seed, same answer. Not the paper's method (it does not choose
the distances of Eq. 10-11: they follow from the angles), but the same target and the same verification.
"""

from __future__ import annotations

import numpy as np

from gsj_core import Chain, dls_ik, joint_centres

from .base import Planner, Proposal, arm_clearance, clearance_floor, float_option, int_option
from .options import Option

__all__ = ["DLSPlanner", "make", "OPTIONS", "DLS_INSET", "DLS_TOL", "DLS_CHUNK", "DLS_SAME", "inset_chain"]

#: how far inside the joint box (rad) the seeds and the iteration keep the angles
DLS_INSET = 1e-4

#: DLS steps between two looks at the converged seeds (checked against the walls before the rest iterate on)
DLS_CHUNK = 20

#: converged configurations whose angles are equal once rounded to multiples of this (rad) are one
DLS_SAME = 1e-6

#: convergence tolerance of :func:`gsj_core.dls_ik` on the position and the approach
DLS_TOL = 1e-7


def inset_chain(chain: Chain, inset: float = DLS_INSET) -> Chain:
    """The same arm with its joint box shrunk by ``inset`` (rad) on every side.

    Parameters
    ----------
    chain : gsj_core.Chain
    inset : float, default DLS_INSET
        Radians, smaller than half of every joint range.

    Returns
    -------
    gsj_core.Chain
    """
    e = float(inset)
    return Chain(chain.n, chain.lengths, chain.twists, chain.beta_lo + e, chain.beta_hi - e, chain.gamma_lo + e,
                 chain.gamma_hi - e, chain.link_radius)


class DLSPlanner(Planner):
    """Damped least squares from random seeds in the joint box, checked against the walls (module doc).

    Parameters
    ----------
    seeds : int, default 256
        Seeds per round.
    rounds : int, default 4
        Rounds of fresh seeds at most.
    iters : int, default 100
        DLS steps at most per seed.
    max_step : float, default 0.1
        Largest change of an angle per DLS step (rad).
    budget : int, default 2000
        Collision queries at most.
    min_clearance : float, default 0.0
        Links must clear by more than :func:`agents.planners.base.clearance_floor` of it.

    Raises
    ------
    ValueError
        For a bad option value.
    """

    name = "dls"

    def __init__(self, seeds: int = 256, rounds: int = 4, iters: int = 100, max_step: float = 0.1,
                 budget: int = 2000, min_clearance: float = 0.0):
        self.seeds = int_option("seeds", seeds)
        self.rounds = int_option("rounds", rounds)
        self.iters = int_option("iters", iters)
        self.max_step = float_option("max_step", max_step)
        self.budget = int_option("budget", budget)
        self.min_clearance = float_option("min_clearance", min_clearance, low=0.0, strict=False)

    def options(self) -> dict:
        """The planner's settings: ``seeds``, ``rounds``, ``iters``, ``max_step``, ``budget``, ``min_clearance``."""
        return {"seeds": self.seeds, "rounds": self.rounds, "iters": self.iters, "max_step": self.max_step,
                "budget": self.budget, "min_clearance": self.min_clearance}

    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """Rounds of seeds (module doc; see :meth:`Planner.propose` for the parameters).

        Returns
        -------
        Proposal
            ``info``: ``rounds`` (rounds run), ``converged`` (distinct converged configurations),
            ``checked`` (configurations whose walls were queried).
        """
        chain = problem.chain
        n = chain.n
        floor = clearance_floor(self.min_clearance)
        info = {"rounds": 0, "converged": 0, "checked": 0}
        if problem.tip_clearance <= floor:
            return Proposal(None, reason=f"link {n} (fixed by the target) touches a wall "
                            f"(clearance {problem.tip_clearance:.3g})", dead_end=True, attempts=0, info=info)
        inner = inset_chain(chain)
        lo = np.concatenate([inner.beta_lo, inner.gamma_lo])
        hi = np.concatenate([inner.beta_hi, inner.gamma_hi])
        pose = problem.tip.pose
        q_start = problem.query_count
        first_seen, seen = None, set()
        for r in range(self.rounds):
            info["rounds"] = r + 1
            q = rng.uniform(lo, hi, (self.seeds, 2 * n))
            for done in range(0, self.iters, DLS_CHUNK):
                res = dls_ik(inner, pose, q0=q, iters=min(DLS_CHUNK, self.iters - done), tol=DLS_TOL,
                             max_step=self.max_step, compiled=True)
                qs = np.concatenate([res.beta, res.gamma], axis=1)
                conv = qs[res.success]
                q = qs[~res.success]
                fresh = self._distinct(conv, seen)
                info["converged"] += int(len(fresh))
                if len(fresh):
                    J = joint_centres(chain, fresh[:, :n], fresh[:, n:])
                    first_seen = J[0] if first_seen is None else first_seen
                    for rows in J:
                        if problem.query_count - q_start + n - 1 > self.budget:
                            return self._failed(first_seen, info, f"no clear configuration in {self.budget} queries")
                        info["checked"] += 1
                        if arm_clearance(problem, rows, floor) > floor:
                            return Proposal(rows, attempts=info["checked"], info=info)
                if not len(q):
                    break
        return self._failed(first_seen, info, f"no clear configuration from {self.rounds * self.seeds} seeds "
                                        f"({info['converged']} converged)")

    @staticmethod
    def _distinct(q, seen: set) -> np.ndarray:
        """The rows of ``q`` (K, 2n) not seen before, in their order: a row's key is its angles rounded to
        multiples of :data:`DLS_SAME` rad; ``seen`` (a set of keys) is updated."""
        keys = np.round(q / DLS_SAME).astype(np.int64)
        fresh = []
        for k, key in enumerate(keys):
            b = key.tobytes()
            if b not in seen:
                seen.add(b)
                fresh.append(k)
        return q[fresh]

    @staticmethod
    def _failed(J, info, reason) -> Proposal:
        if J is None:
            return Proposal(None, reason=reason, dead_end=True, attempts=info["checked"], info=info)
        return Proposal(J, reason=reason, attempts=info["checked"], info=info)


def make(seeds: int = 256, rounds: int = 4, iters: int = 100, max_step: float = 0.1, budget: int = 2000,
         min_clearance: float = 0.0) -> DLSPlanner:
    """Registry factory of ``dls`` (``dls:seeds=128:rounds=2``).

    Parameters
    ----------
    seeds, rounds, iters : int
    max_step : float
    budget : int
    min_clearance : float
        As :class:`DLSPlanner`.

    Returns
    -------
    DLSPlanner
    """
    return DLSPlanner(seeds=seeds, rounds=rounds, iters=iters, max_step=max_step, budget=budget,
                      min_clearance=min_clearance)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"seeds": Option("int", low=1), "rounds": Option("int", low=1), "iters": Option("int", low=1),
           "max_step": Option("float", low=0.0, strict=True), "budget": Option("int", low=1),
           "min_clearance": Option("float", low=0.0)}
