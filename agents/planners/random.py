"""``random``: uniform sampling of admissible distances and branches, with a budget of attempts.

One attempt walks the sections i = n-2 .. 1 with actions drawn uniformly in [-1, 1]^3 and mapped by
``Problem.place`` into the admissible intervals (so every draw is an admissible l_v, l_O, branch: the
spheres never miss). A complete configuration is first checked against the joint box (gsj_core, no
collision query), then, if within the box, against the walls (``Problem.check``: n queries). The first
attempt that passes is the answer; after ``budget`` attempts the best failed one is returned (the
within-limits attempt of largest minimum clearance, else the first complete attempt).
"""

from __future__ import annotations

import numpy as np

from .base import Planner, Proposal, Walk, int_option
from .options import Option

__all__ = ["RandomPlanner", "make", "OPTIONS"]


class RandomPlanner(Planner):
    """Uniform random actions per section, up to ``budget`` complete attempts.

    Parameters
    ----------
    budget : int, default 100
        Complete attempts at most (each checked with one ``problem.check`` when inside the joint box).
    """

    name = "random"

    def __init__(self, budget: int = 100):
        self.budget = int_option("budget", budget)

    def options(self) -> dict:
        """The planner's settings: ``budget``."""
        return {"budget": self.budget}

    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """Random attempts (see :meth:`Planner.propose` for the parameters)."""
        best, best_score = None, -np.inf
        first_complete = None
        dead_ends = 0
        for attempt in range(1, self.budget + 1):
            J = problem.start()
            actions = rng.uniform(-1.0, 1.0, size=(len(problem.sections), 3))
            complete = True
            for section, action in zip(problem.sections, actions):
                pl = problem.place(section, J, action)
                if not pl.ok:
                    complete = False
                    break
                J = problem.with_joint(J, section, pl.joint)
            if not complete:
                dead_ends += 1
                continue
            if first_complete is None:
                first_complete = J
            if not Walk.within_limits_many(problem, J[None])[0]:
                continue
            chk = problem.check(J)
            if not chk.collides:
                return Proposal(J, attempts=attempt, info={"dead_ends": dead_ends})
            if chk.min_clearance > best_score:
                best, best_score = J, float(chk.min_clearance)
        info = {"dead_ends": dead_ends}
        if best is None and first_complete is None:
            return Proposal(None, reason=f"dead end in all {self.budget} attempts", dead_end=True,
                            attempts=self.budget, info=info)
        return Proposal(best if best is not None else first_complete,
                        reason=f"no success in {self.budget} attempts", attempts=self.budget, info=info)


def make(budget: int = 100) -> RandomPlanner:
    """Registry factory of ``random`` (``random:budget=100``).

    Parameters
    ----------
    budget : int, default 100

    Returns
    -------
    RandomPlanner
    """
    return RandomPlanner(budget=budget)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"budget": Option("int", low=1)}
