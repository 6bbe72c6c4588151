"""``oracle``: sampling with backtracking and a large budget, the yardstick of what is solvable.

Depth-first over the sections i = n-2 .. 1. At each node, ``k`` actions drawn uniformly in [-1, 1]^3
are mapped into admissible placements (one ``Problem.place_many``) and the link each fixes is checked
(k queries; 2k at the last section, where link 1 is fixed too). Candidates whose link touches a wall
(clearance <= ``min_clearance``) are pruned; the others are visited in order of decreasing clearance,
at most ``branch`` of them per node. At the last section a candidate is a solution when both links clear
and the complete configuration is inside the joint box (gsj_core check, no query). When a whole tree is
exhausted, the search restarts from the root with fresh samples, until ``budget`` collision queries have
been spent. Every node draws new samples, so the search covers the admissible set ever more densely as the
budget grows; it only fails for a target that is unsolvable or very tight for its budget.
"""

from __future__ import annotations

import numpy as np

from .base import Planner, Proposal, Walk, float_option, int_option

__all__ = ["OraclePlanner", "make"]


class _Search:
    """State of one oracle run (kept out of the planner object: no state between targets)."""

    def __init__(self, planner, problem, rng):
        self.p, self.problem, self.rng = planner, problem, rng
        self.q0 = int(problem.query_count)
        self.sections = tuple(problem.sections)
        self.nodes = 0
        self.dead_ends = 0
        self.root_dead = False
        self.best, self.best_score = None, -np.inf      # best complete attempt (for the report)

    def spent(self) -> int:
        return int(self.problem.query_count) - self.q0

    def expand(self, depth: int, J: np.ndarray):
        """A solution below this node, or None (the tree under it is exhausted or the budget spent)."""
        if self.spent() >= self.p.budget:
            return None
        self.nodes += 1
        section = self.sections[depth]
        pls = self.problem.place_many(section, J, self.rng.uniform(-1.0, 1.0, size=(self.p.k, 3)))
        ok = np.asarray(pls.ok, bool)
        if not ok.any():
            self.dead_ends += 1
            if depth == 0:
                self.root_dead = True
            return None
        cand = Walk.joints_of(pls)[ok]
        clear = Walk.candidate_clearance(self.problem, section, cand, J)
        if depth == len(self.sections) - 1:
            full = Walk.complete_many(self.problem, J, cand)
            within = Walk.within_limits_many(self.problem, full)
            good = within & (clear > self.p.min_clearance)
            if good.any():
                return full[int(np.argmax(np.where(good, clear, -np.inf)))]
            score = np.where(within, clear, clear - 1e3)      # within-limits attempts rank first
            j = int(np.argmax(score))
            if score[j] > self.best_score:
                self.best, self.best_score = full[j], float(score[j])
            return None
        order = np.argsort(-clear, kind="stable")
        order = order[clear[order] > self.p.min_clearance][: self.p.branch]
        for j in order:
            found = self.expand(depth + 1, self.problem.with_joint(J, section, cand[j]))
            if found is not None:
                return found
            if self.spent() >= self.p.budget:
                return None
        return None


class OraclePlanner(Planner):
    """Depth-first sampling with backtracking and restarts, up to ``budget`` collision queries."""

    name = "oracle"

    def __init__(self, budget: int = 20000, k: int = 16, branch: int = 4, min_clearance: float = 0.0,
                 max_restarts: int = 100000):
        self.budget = int_option("budget", budget)
        self.k = int_option("k", k)
        self.branch = int_option("branch", branch)
        self.min_clearance = float_option("min_clearance", min_clearance, low=0.0, strict=False)
        self.max_restarts = int_option("max_restarts", max_restarts)

    def options(self) -> dict:
        return {"budget": self.budget, "k": self.k, "branch": self.branch, "min_clearance": self.min_clearance}

    @staticmethod
    def sections_first(problem) -> int:
        return tuple(problem.sections)[0]

    def plan(self, problem, rng: np.random.Generator) -> Proposal:
        search = _Search(self, problem, rng)
        tip = Walk.tip_clearance(problem)
        if tip <= self.min_clearance:
            return Proposal(None, reason=f"link {problem.n} (fixed by the target) touches a wall (clearance {tip:.3g})",
                            dead_end=True, attempts=0)
        restarts = 0
        while search.spent() < self.budget and restarts < self.max_restarts:
            found = search.expand(0, problem.start())
            if found is not None:
                return Proposal(found, attempts=search.nodes, info={"nodes": search.nodes, "restarts": restarts})
            if search.root_dead:
                break                                   # no admissible placement of the first section at all
            restarts += 1
        info = {"nodes": search.nodes, "restarts": restarts}
        if search.best is None:
            why = (f"dead end at section {self.sections_first(problem)}" if search.root_dead else
                   f"no complete configuration clear of the walls within {self.budget} queries")
            return Proposal(None, reason=why, dead_end=True, attempts=search.nodes, info=info)
        return Proposal(search.best, reason=f"no solution within {self.budget} queries", attempts=search.nodes,
                        info=info)


def make(budget: int = 20000, k: int = 16, branch: int = 4, min_clearance: float = 0.0) -> OraclePlanner:
    """Registry factory of ``oracle``."""
    return OraclePlanner(budget=budget, k=k, branch=branch, min_clearance=min_clearance)
