"""``policy``: the learned PPO policy, deterministic, one forward pass per section.

Section i = n-2 .. 1: the observation the environment would give in that state,
``problem.observe(section, J)``, goes through the policy network's mean head (no sampling), the action
is clipped to [-1, 1]^3 and placed with ``problem.place``. No collision query is made (the observation's
rays are counted in ``rays``); the answer is verified by ``problem.evaluate`` like every other method.

The model's pieces (the numpy network, loading, the checks, the observation) live in
:mod:`agents.model`, shared with training.
"""

from __future__ import annotations

import os

import numpy as np

from gsj_env import Problem

from ..errors import ModelMismatch
from ..model import Observer, check_model, default_model_path, load_policy, model_obs_version, warm_up
from .base import Planner, Proposal

__all__ = ["PolicyPlanner", "make"]


# ------------------------------------------------------------------------------------- planner
class PolicyPlanner(Planner):
    """Deterministic policy rollout: per section one observation, one forward pass, one placement.

    Parameters
    ----------
    model : str or os.PathLike, optional
        The SB3 zip of the policy (default the shipped model, :func:`agents.model.default_model_path`).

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
        self.model_path = os.fspath(model) if model is not None else default_model_path()
        self.policy = load_policy(self.model_path)
        self.observer = Observer(model_obs_version(self.policy))

    def options(self) -> dict:
        """The planner's settings: ``{"model": path}``."""
        return {"model": self.model_path}

    def check_problem(self, problem: Problem) -> None:
        """Refuse a problem the model was not trained for, then warm the problem up outside the clock.

        :func:`agents.model.check_model`, the observation size, then :func:`agents.model.warm_up`.

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        check_model(self.policy, problem)
        dim = self.policy.obs_dim
        got = self.observer.spec(problem).size
        if got != dim:
            raise ModelMismatch(f"{self.model_path}: trained on observations of size {dim}, the environment "
                                f"builds {got}: retrain it (docs/training.md)")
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
