"""The depth-first search over the sections shared by ``grid`` and ``oracle`` (:class:`DepthFirst`).

A subclass supplies the candidates of a node (:meth:`DepthFirst.candidates_at`: the grid points of the
paper's Figure 7, or uniform samples); the walk, the budget, the pruning by clearance (Eq. 12-16) and the
last section (the joint box first, then the queries) are here.
"""

from __future__ import annotations

import numpy as np

from .base import Walk, clearance_floor

__all__ = ["DepthFirst", "OUT_OF_BOX_SCORE"]


class DepthFirst:
    """Depth-first search over the sections i = n-2 .. 1, shared by ``grid`` and ``oracle``.

    At each node :meth:`candidates_at` proposes joint positions for the section (a subclass: grid points
    or random samples); each candidate's newly fixed link(s) get a clearance query (Eq. 12-16);
    candidates with clearance <= :func:`clearance_floor` (``min_clearance``, at least gsj_env's
    ``COLLISION_TOL``, below which the verification counts a collision) are pruned and the rest visited by decreasing
    clearance (at most ``branch`` per node; 0 = all). At the last section a candidate is a solution when
    the complete configuration is inside the joint box (no query, checked first: :meth:`last_section`) and its
    links clear. The best complete attempt seen is kept for the report. ``planner`` supplies ``budget``, ``branch``, ``min_clearance``;
    the budget holds inside a node too (:meth:`within_budget`): a search never spends more queries than it.
    One instance per target: no state between targets.
    """

    def __init__(self, planner, problem):
        self.p, self.problem = planner, problem
        self.sections = tuple(problem.sections)
        self.q0 = int(problem.query_count)
        self.nodes = 0
        self.candidates = 0
        self.dead_ends = 0
        self.root_dead = False
        self.best, self.best_score = None, -np.inf
        self.budget_cut = 0
        self.out_of_box = 0

    def spent(self) -> int:
        """Collision queries spent by this search so far."""
        return int(self.problem.query_count) - self.q0

    def within_budget(self, section: int, cand: np.ndarray) -> np.ndarray:
        """The candidates of a node whose queries fit in what is left of the budget.

        Each candidate costs one query per link it fixes (two at section 1). When they do not all fit,
        an evenly spaced subset of them (in their proposed order, first and last kept) is queried, and
        ``budget_cut`` counts the candidates left out, so that a report can say so.

        Parameters
        ----------
        section : int
        cand : numpy.ndarray
            (K, ...) the candidates: positions of O_section (K, 3), or at the last section their complete
            arms (K, n+1, 3).

        Returns
        -------
        numpy.ndarray
            (K', ...), K' <= K rows of ``cand``; empty when not even one candidate fits.
        """
        cost = 2 if section == 1 else 1
        left = max(int(self.p.budget) - self.spent(), 0) // cost
        K = cand.shape[0]
        if K <= left:
            return cand
        self.budget_cut += K - left
        if left == 0:
            return cand[:0]
        pick = np.unique(np.round(np.linspace(0, K - 1, left)).astype(np.int64))
        return cand[pick]

    def candidates_at(self, section: int, J: np.ndarray) -> np.ndarray:
        """Candidate positions of O_section at a node (a subclass: grid points or random samples).

        Parameters
        ----------
        section : int
        J : numpy.ndarray
            (n+1, 3) joints placed so far.

        Returns
        -------
        numpy.ndarray
            (K, 3); K = 0 is a dead end.
        """
        raise NotImplementedError

    def expand(self, depth: int, J: np.ndarray):
        """Search the tree below a node.

        Parameters
        ----------
        depth : int
            Index into the sections (0 = section n-2).
        J : numpy.ndarray
            (n+1, 3) joints placed so far.

        Returns
        -------
        numpy.ndarray or None
            A solution (n+1, 3), or None when the tree below is exhausted or the budget spent.
        """
        if self.spent() >= self.p.budget:
            return None
        self.nodes += 1
        section = self.sections[depth]
        cand = self.candidates_at(section, J)
        if cand.shape[0] == 0:
            self.dead_ends += 1
            if depth == 0:
                self.root_dead = True
            return None
        if depth == len(self.sections) - 1:
            return self.last_section(section, J, cand)
        cand = self.within_budget(section, cand)
        if cand.shape[0] == 0:
            return None
        self.candidates += cand.shape[0]
        clear = Walk.candidate_clearance(self.problem, section, cand, J)          # Eq. (12)-(16)
        order = np.argsort(-clear, kind="stable")
        order = order[clear[order] > clearance_floor(self.p.min_clearance)]
        if self.p.branch:
            order = order[: self.p.branch]
        for j in order:
            found = self.expand(depth + 1, self.problem.with_joint(J, section, cand[j]))
            if found is not None:
                return found
            if self.spent() >= self.p.budget:
                return None
        return None

    def last_section(self, section: int, J: np.ndarray, cand: np.ndarray):
        """The last section's node: the joint box first (no query), then the queries of the arms inside it.

        A candidate whose complete arm is outside the joint box cannot be a solution whatever its
        clearance, so it is not queried (``out_of_box`` counts them): the answer is the same as querying
        every candidate, for fewer queries. The best attempt kept for the report is the clearest arm inside
        the box; an arm outside it (its clearance unknown) is kept, with the score
        :data:`OUT_OF_BOX_SCORE`, only while no arm inside the box has been seen.

        Parameters
        ----------
        section : int
            The last section (1).
        J : numpy.ndarray
            (n+1, 3) joints placed so far.
        cand : numpy.ndarray
            (K, 3) candidate positions of O_1, K >= 1.

        Returns
        -------
        numpy.ndarray or None
            A solution (n+1, 3), or None.
        """
        full = Walk.complete_many(self.problem, J, cand)
        within = Walk.within_limits_many(self.problem, full)
        outside = np.flatnonzero(~within)
        self.out_of_box += outside.size
        if outside.size and OUT_OF_BOX_SCORE > self.best_score:
            self.best, self.best_score = full[outside[0]], OUT_OF_BOX_SCORE
        full = self.within_budget(section, full[within])
        if full.shape[0] == 0:
            return None
        self.candidates += full.shape[0]
        clear = Walk.candidate_clearance(self.problem, section, full[:, 1], J)    # Eq. (12)-(16)
        good = clear > clearance_floor(self.p.min_clearance)
        if good.any():
            return full[int(np.argmax(np.where(good, clear, -np.inf)))]
        j = int(np.argmax(clear))
        if clear[j] > self.best_score:
            self.best, self.best_score = full[j], float(clear[j])
        return None


#: the report score of a complete attempt outside the joint box (not queried: its clearance is unknown),
#: below that of every attempt inside it (a clearance, >= minus the link radius)
OUT_OF_BOX_SCORE = -1e3
