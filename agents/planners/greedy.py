"""``greedy``: per section, of K candidates the one with the largest clearance of the link it fixes.

Section i = n-2 .. 1: K actions drawn uniformly in [-1, 1]^3 are mapped into admissible placements in
one batched ``Problem.place_many`` call; placing O_i fixes link i+1 (O_i - O_{i+1}), whose clearance is
measured for every candidate (K collision queries). For the last section (i = 1) the candidate also
fixes link 1 (O_0 - O_1), so the score is the smaller of both clearances (2 queries a candidate), and
since the configuration is then complete, candidates inside the joint box are preferred (a check without
collision queries, made first: when some are inside, only they are queried). No backtracking: one pass,
at most (n-1) K queries, 64 for n = 5 and K = 16.
"""

from __future__ import annotations

import numpy as np

from .base import Planner, Proposal, Walk, int_option
from .options import Option, bool_option

__all__ = ["GreedyPlanner", "make", "OPTIONS"]


class GreedyPlanner(Planner):
    """Best clearance of ``k`` uniform candidates per section.

    Parameters
    ----------
    k : int, default 16
        Candidates per section (``k`` collision queries, at most 2k at the last section).
    prefer_limits : bool, default True
        At the last section, keep (and query) only candidates whose complete arm is within the joint box
        when any is.
    """

    name = "greedy"

    def __init__(self, k: int = 16, prefer_limits: bool = True):
        self.k = int_option("k", k)
        self.prefer_limits = bool_option("prefer_limits", prefer_limits)

    def options(self) -> dict:
        """The planner's settings: ``k``, ``prefer_limits``."""
        return {"k": self.k, "prefer_limits": self.prefer_limits}

    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """The greedy walk (see :meth:`Planner.propose` for the parameters)."""
        J = problem.start()
        for section in problem.sections:
            actions = rng.uniform(-1.0, 1.0, size=(self.k, 3))
            pls = problem.place_many(section, J, actions)
            ok = np.asarray(pls.ok, bool)
            if not ok.any():
                return Proposal(None, reason=f"dead end at section {section}", dead_end=True)
            cand = pls.joints[ok]
            if section == 1 and self.prefer_limits:     # the joint box first: no query outside it if one is inside
                within = Walk.within_limits_many(problem, Walk.complete_many(problem, J, cand))
                if within.any():
                    cand = cand[within]
            score = Walk.candidate_clearance(problem, section, cand, J)
            J = problem.with_joint(J, section, cand[int(np.argmax(score))])
        return Proposal(J)


def make(k: int = 16, prefer_limits: bool = True) -> GreedyPlanner:
    """Registry factory of ``greedy`` (``greedy:k=32``).

    Parameters
    ----------
    k : int, default 16
    prefer_limits : bool, default True

    Returns
    -------
    GreedyPlanner
    """
    return GreedyPlanner(k=k, prefer_limits=prefer_limits)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"k": Option("int", low=1), "prefer_limits": Option("bool")}
