"""``policy``: the learned PPO policy, deterministic, one forward pass per section.

Section i = n-2 .. 1: the observation the environment would give in that state,
``problem.observe(section, J)``, goes through the policy network's mean head (no sampling), the action
is clipped to [-1, 1]^3 and placed with ``problem.place``. No collision query is made (the observation's
rays are counted in ``rays``); the answer is verified by ``problem.evaluate`` like every other method.

The model's pieces (the numpy network, loading, the checks, the observation) live in
:mod:`agents.model`, shared with training.
"""

from __future__ import annotations

import numpy as np

from gsj_env import Problem

from ..model import ModelSet, warm_up
from .base import Planner, Proposal
from .options import Option

__all__ = ["PolicyPlanner", "make", "OPTIONS"]


# ------------------------------------------------------------------------------------- planner
class PolicyPlanner(Planner):
    """Deterministic policy rollout: per section one observation, one forward pass, one placement.

    Parameters
    ----------
    model : str or os.PathLike, optional
        The SB3 zip of the policy (default the shipped models, :func:`agents.model.shipped_model_paths`:
        the paper's arm's model where it applies, else the multi-arm model when shipped).

    Raises
    ------
    FileNotFoundError
        When the model file does not exist.
    ModelMismatch
        When it is not a policy the numpy network can run.
    """

    name = "policy"
    stochastic = False

    def __init__(self, model: str | None = None):
        self.models = ModelSet(model)
        self.model_path, self.policy, self.observer = self.models.entries[0]

    def options(self) -> dict:
        """The planner's settings: ``{"model": path}``."""
        return {"model": self.model_path}

    def check_problem(self, problem: Problem) -> None:
        """Refuse a problem the model was not trained for, then warm the problem up outside the clock.

        :meth:`agents.model.ModelSet.pick` (:func:`agents.model.check_model` and the observation size: the
        model used from now on), then :func:`agents.model.warm_up`.

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        self.model_path, self.policy, self.observer = self.models.pick(problem)
        warm_up(problem, self.observer)

    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal:
        """The policy's arm (``rng`` is not used: the rollout is deterministic)."""
        J = problem.start()
        pol = self.policy
        for section in problem.sections:
            a = pol.act(self.observer(problem, section, J))
            pl = problem.place(section, J, a)
            if not pl.ok:
                return Proposal(None, reason=f"dead end at section {section}", dead_end=True)
            J = problem.with_joint(J, section, pl.joint)
        return Proposal(J)


def make(model: str | None = None) -> PolicyPlanner:
    """Registry factory of ``policy`` (``policy:model=path/to/model.zip``).

    Parameters
    ----------
    model : str, optional
        The model file (default the shipped model).

    Returns
    -------
    PolicyPlanner
    """
    return PolicyPlanner(model=model)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"model": Option("path", none_ok=True)}
