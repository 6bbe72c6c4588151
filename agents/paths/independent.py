"""``independent``: a reach planner per waypoint, each waypoint solved on its own (the baseline).

Every waypoint t is made the Problem's target (``Problem.use_tip``) and the reach planner's ``propose``
runs on it as ``gsj solve`` would (Eq. 4, 7-9 through the Problem); nothing is carried from one waypoint
to the next, so the +/- roots of Eq. (9) and the distances may jump between waypoints (MATH.md: the
branch label is not continuous along a path). One generator (from the path's seed) feeds every waypoint
in order, so the same seed gives the same answer.
"""

from __future__ import annotations

import numpy as np

from ..planners import REGISTRY, make_planner
from ..planners.options import Option
from .base import PathPlanner, PathProposal

__all__ = ["IndependentPlanner", "make", "OPTIONS"]


class IndependentPlanner(PathPlanner):
    """A reach planner (:mod:`agents.planners`) per waypoint.

    Parameters
    ----------
    reach : agents.planners.Planner
        The planner run at every waypoint.
    """

    name = "independent"

    def __init__(self, reach):
        from ..planners import Planner

        if not isinstance(reach, Planner):
            raise ValueError(f"reach: expected an agents.planners.Planner, got {type(reach).__name__}")
        self.reach = reach
        self.stochastic = reach.stochastic

    def options(self) -> dict:
        """``planner``: the reach planner and its settings (``oracle(budget=20000, ...)``)."""
        return {"planner": self.reach.describe()}

    def check_problem(self, problem) -> None:
        """The reach planner's check (a learned one refuses another chain)."""
        self.reach.check_problem(problem)

    def propose_path(self, problem, tips: list, rng: np.random.Generator) -> PathProposal:
        """Every waypoint by the reach planner (see :meth:`PathPlanner.propose_path`)."""
        joints, reasons = [], []
        for tip in tips:
            problem.use_tip(tip)
            prop = self.reach.propose(problem, rng)
            joints.append(None if prop.joints is None else np.asarray(prop.joints, float))
            reasons.append(prop.reason)
        return PathProposal(joints, reasons, {"planner": self.reach.describe()})


def make(planner: str = "oracle", budget: int | None = None) -> IndependentPlanner:
    """Registry factory of ``independent`` (``independent:planner=greedy``, ``independent:budget=3000``).

    Parameters
    ----------
    planner : str, default "oracle"
        A reach planner's registry name (:data:`agents.planners.REGISTRY`; learned ones use their shipped
        model).
    budget : int, optional
        Passed to the reach planner as its ``budget`` (refused by a planner that has none).

    Returns
    -------
    IndependentPlanner
    """
    extra = {} if budget is None else {"budget": budget}
    return IndependentPlanner(make_planner(planner, **extra))


#: the options of :func:`make`, checked by :func:`agents.paths.make_path_planner`
OPTIONS = {"planner": Option("choice", choices=tuple(REGISTRY)), "budget": Option("int", low=1, none_ok=True)}
