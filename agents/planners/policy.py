"""``policy``: the learned PPO policy, deterministic, one forward pass per section.

Section i = n-2 .. 1: the observation the environment would give in that state (``problem.observe``'s
numbers), goes through the policy network's mean head (no sampling), the action is clipped to [-1, 1]^3
and placed as ``problem.place`` places it (:func:`agents.planners.rollout.policy_rollout`: one compiled
call per section besides the network where the walls are boxes only). The joint box can be checked only once the arm
is complete (the last section fixes the first joints' angles): where that arm is outside it, it is moved
into the box by kinematics alone (:mod:`agents.planners.box_repair`): the last bend replaced by the nearest
of ``repair`` bends per branch whose arm is inside (the policy's branch first; the same candidates as
``policy-search``'s repair), else, when none is, the bend of one earlier section moved to the nearest of
``backtrack`` values along its interval (the sections nearest the base first, the later actions replayed)
with the last bend chosen again; reported as ``info["box_repaired"]`` and ``info["backtracked"]`` (the
section moved, or None). ``repair=0`` keeps the network's arm, ``backtrack=0`` moves the last bend only. No
collision query is made (the observation's rays are counted in ``rays``); the answer is verified by
``problem.evaluate`` like every other method.

The model's pieces (the numpy network, loading, the checks, the observation) live in
:mod:`agents.model`, shared with training.
"""

from __future__ import annotations

import numpy as np

from gsj_env import Problem

from ..model import ModelSet
from ..observer import warm_up
from .base import Planner, Proposal, Walk, int_option
from .box_repair import backtrack_into_box, last_bends_in_box
from .rollout import policy_rollout
from .options import Option

__all__ = ["PolicyPlanner", "make", "OPTIONS", "REPAIR", "BACKTRACK"]

#: bends of the last section tried per branch by the joint-box repair (module doc; 0 turns it off)
REPAIR = 32

#: values of an earlier section's bend tried when no last bend brings the arm into the joint box (module
#: doc; 0 turns it off; chosen on the validation worlds of the 8- and 12-joint arms, docs/training.md)
BACKTRACK = 17


# ------------------------------------------------------------------------------------- planner
class PolicyPlanner(Planner):
    """Deterministic policy rollout: per section one observation, one forward pass, one placement.

    Parameters
    ----------
    model : str or os.PathLike, optional
        The SB3 zip of the policy (default the shipped models, :func:`agents.model.shipped_model_paths`:
        the paper's arm's model where it applies, else the multi-arm model when shipped).
    repair : int, default :data:`REPAIR`
        When the policy's complete arm is outside the joint box, its last bend is replaced by the nearest
        of ``repair`` bends per branch whose arm is inside (its branch first; pure kinematics, no
        collision query; ``info["box_repaired"]``). 0: the network's arm as it is.
    backtrack : int, default :data:`BACKTRACK`
        When no last bend will do, the values of one earlier section's bend tried (the sections nearest
        the base first; :func:`agents.planners.box_repair.backtrack_into_box`; ``info["backtracked"]``
        the section moved). 0: the last bend only.

    Raises
    ------
    FileNotFoundError
        When the model file does not exist.
    ModelMismatch
        When it is not a policy the numpy network can run.
    """

    name = "policy"
    stochastic = False

    def __init__(self, model: str | None = None, repair: int = REPAIR, backtrack: int = BACKTRACK):
        self.models = ModelSet(model)
        self.model_path, self.policy, self.observer = self.models.entries[0]
        self.repair = int_option("repair", repair, minimum=0)
        self.backtrack = int_option("backtrack", backtrack, minimum=0)

    def options(self) -> dict:
        """The planner's settings: ``{"model": path, "repair": bends, "backtrack": values}``."""
        return {"model": self.model_path, "repair": self.repair, "backtrack": self.backtrack}

    def check_problem(self, problem: Problem) -> None:
        """Refuse a problem the model was not trained for, then warm the problem up outside the clock.

        :meth:`agents.model.ModelSet.pick` (:func:`agents.model.check_model` and the observation size: the
        model used from now on), then :func:`agents.observer.warm_up`.

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        self.model_path, self.policy, self.observer = self.models.pick(problem)
        warm_up(problem, self.observer, many=True)

    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal:
        """The policy's arm, moved into the joint box when ``repair`` (module doc; ``rng`` is not used: the
        rollout is deterministic)."""
        info = {"box_repaired": False, "backtracked": None}
        run = policy_rollout(problem, self.observer, self.policy)
        if run.end == "dead_end":
            return Proposal(None, reason=f"dead end at section {run.section}", dead_end=True, info=info)
        J, steps = run.joints, run.steps               # (J before the section, action) per section
        a = steps[-1][1]
        if self.repair and not Walk.within_limits_many(problem, J[None])[0]:
            before = steps[-1][0]
            cand = last_bends_in_box(problem, before, a, self.repair)
            if len(cand):
                J = problem.with_joint(before, 1, cand[0])
                info["box_repaired"] = True
            elif self.backtrack:
                moved, section = backtrack_into_box(problem, steps, self.repair, self.backtrack)
                if moved is not None:
                    J = moved
                    info["box_repaired"], info["backtracked"] = True, section
        return Proposal(J, info=info)


def make(model: str | None = None, repair: int = REPAIR, backtrack: int = BACKTRACK) -> PolicyPlanner:
    """Registry factory of ``policy`` (``policy:model=path/to/model.zip:repair=0``).

    Parameters
    ----------
    model : str, optional
        The model file (default the shipped model).
    repair : int, default :data:`REPAIR`
        Bends of the last section tried per branch when the policy's arm is outside the joint box (0: off).
    backtrack : int, default :data:`BACKTRACK`
        Values of one earlier section's bend tried when no last bend will do (0: off).

    Returns
    -------
    PolicyPlanner
    """
    return PolicyPlanner(model=model, repair=repair, backtrack=backtrack)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"model": Option("path", none_ok=True), "repair": Option("int", low=0), "backtrack": Option("int", low=0)}
