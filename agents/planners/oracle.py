"""``oracle``: sampling with backtracking and a large budget, the yardstick of what is solvable.

Depth-first over the sections i = n-2 .. 1. At each node, ``k`` actions drawn uniformly in [-1, 1]^3
are mapped into admissible placements (one ``Problem.place_many``) and the link each fixes is checked
(k queries). Candidates whose link touches a wall (clearance <= max(``min_clearance``, gsj_env's
``COLLISION_TOL``): ``base.clearance_floor``) are pruned; the others are visited in order of decreasing
clearance, at most ``branch`` of them per node. At the last section a candidate is a solution when the
complete configuration is inside the joint box (gsj_core check, no query; made first, so a candidate
outside it is not queried: ``info["out_of_box"]`` counts them) and both links it fixes clear (2 queries).
When a whole tree is
exhausted, the search restarts from the root with fresh samples, until ``budget`` collision queries have
been spent. Every node draws new samples, so the search covers the admissible set ever more densely as the
budget grows; it only fails for a target that is unsolvable or very tight for its budget.
"""

from __future__ import annotations

import numpy as np

from .base import Planner, Proposal, Walk, clearance_floor, float_option, int_option
from .depth_first import DepthFirst
from .options import Option

__all__ = ["OraclePlanner", "make", "OPTIONS"]


class _Search(DepthFirst):
    """One oracle run (DepthFirst over uniform samples; kept out of the planner: no state between targets)."""

    def __init__(self, planner, problem, rng):
        super().__init__(planner, problem)
        self.rng = rng

    def candidates_at(self, section: int, J: np.ndarray) -> np.ndarray:
        """``k`` uniform actions in [-1, 1]^3 mapped into admissible placements (one ``place_many``)."""
        pls = self.problem.place_many(section, J, self.rng.uniform(-1.0, 1.0, size=(self.p.k, 3)))
        ok = np.asarray(pls.ok, bool)
        return pls.joints[ok]


class OraclePlanner(Planner):
    """Depth-first sampling with backtracking and restarts, up to ``budget`` collision queries.

    Parameters
    ----------
    budget : int, default 20000
        Collision queries at most.
    k : int, default 16
        Uniform samples per node.
    branch : int, default 4
        Children visited per node (by decreasing clearance).
    min_clearance : float, default 0.0
        Links must clear by more than :func:`~agents.planners.base.clearance_floor` of it.
    max_restarts : int, default 100000
        Restarts from the root at most.
    """

    name = "oracle"

    def __init__(self, budget: int = 20000, k: int = 16, branch: int = 4, min_clearance: float = 0.0,
                 max_restarts: int = 100000):
        self.budget = int_option("budget", budget)
        self.k = int_option("k", k)
        self.branch = int_option("branch", branch)
        self.min_clearance = float_option("min_clearance", min_clearance, low=0.0, strict=False)
        self.max_restarts = int_option("max_restarts", max_restarts)

    def options(self) -> dict:
        """The planner's settings: ``budget``, ``k``, ``branch``, ``min_clearance``."""
        return {"budget": self.budget, "k": self.k, "branch": self.branch, "min_clearance": self.min_clearance}

    @staticmethod
    def first_section(problem) -> int:
        """The first section placed (n-2).

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        int
        """
        return tuple(problem.sections)[0]

    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """The sampling search (see :meth:`Planner.propose` for the parameters)."""
        search = _Search(self, problem, rng)
        tip = Walk.measure_tip_clearance(problem)
        if tip <= clearance_floor(self.min_clearance):
            return Proposal(None, reason=f"link {problem.n} (fixed by the target) touches a wall (clearance {tip:.3g})",
                            dead_end=True, attempts=0)
        restarts = 0
        while search.spent() < self.budget and restarts < self.max_restarts:
            found = search.expand(0, problem.start())
            if found is not None:
                return Proposal(found, attempts=search.nodes, info={"nodes": search.nodes, "restarts": restarts,
                                                                    "out_of_box": search.out_of_box})
            if search.root_dead:
                break                                   # no admissible placement of the first section at all
            restarts += 1
        info = {"nodes": search.nodes, "restarts": restarts, "out_of_box": search.out_of_box}
        if search.best is None:
            why = (f"dead end at section {self.first_section(problem)}" if search.root_dead else
                   f"no complete configuration clear of the walls within {self.budget} queries")
            return Proposal(None, reason=why, dead_end=True, attempts=search.nodes, info=info)
        return Proposal(search.best, reason=f"no solution within {self.budget} queries", attempts=search.nodes,
                        info=info)


def make(budget: int = 20000, k: int = 16, branch: int = 4, min_clearance: float = 0.0) -> OraclePlanner:
    """Registry factory of ``oracle`` (``oracle:budget=3000``).

    Parameters
    ----------
    budget : int, default 20000
    k : int, default 16
    branch : int, default 4
    min_clearance : float, default 0.0

    Returns
    -------
    OraclePlanner
    """
    return OraclePlanner(budget=budget, k=k, branch=branch, min_clearance=min_clearance)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"budget": Option("int", low=1), "k": Option("int", low=1), "branch": Option("int", low=1),
           "min_clearance": Option("float", low=0.0)}
