"""The deterministic policy's arm, section by section: the first step of ``policy`` and ``policy-search``.

:func:`policy_rollout` places the sections i = n-2 .. 1 by the policy's actions (the observation, the
action, the joint it places: :func:`agents.observer.policy_joint`'s numbers) and, with ``check``, stops at
the first link that collides (``Walk.candidate_collides``: 1 query per section, 2 for the last) or at a
complete arm outside the joint box (checked before the last section's queries: no query for it).

Where the world's walls are boxes only each section is one compiled call besides the network's forward pass
(``gsj_env.box_walk.BoxWalk``, through :meth:`agents.observer.Observer.walk`); elsewhere (meshes, a URDF)
the same steps through the Problem's calls. Both give the same joints, actions, queries and rays
(``tests/agents/test_rollout.py``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gsj_env.box_walk import COLLIDES, PLACED

from ..observer import policy_joint
from .base import Walk

__all__ = ["Rollout", "policy_rollout", "ENDS"]

#: how a rollout ends: every section placed; a section without an admissible placement; the complete arm
#: outside the joint box; a link that collides (the last two with ``check`` only)
ENDS = ("complete", "dead_end", "outside_box", "collides")


class Rollout(NamedTuple):
    """What :func:`policy_rollout` returns."""

    #: (n+1, 3) the joints as far as the rollout got (complete when ``end`` is "complete"); with
    #: "outside_box" or "collides" the last joint placed is in it
    joints: np.ndarray
    #: (joints before the section, the policy's action) for each section placed or tried, in order
    steps: list
    #: one of :data:`ENDS`
    end: str
    #: the section the rollout ended at (1 when complete)
    section: int


def policy_rollout(problem, observer, policy, check: bool = False, compiled: bool = True,
                   start: tuple | None = None) -> Rollout:
    """The deterministic policy's arm (module doc).

    Parameters
    ----------
    problem : gsj_env.Problem
    observer : agents.observer.Observer
        The policy's observation layout.
    policy : agents.model.NumpyPolicy
    check : bool, default False
        Check each link as it is placed and the complete arm's joint box (module doc).
    compiled : bool, default True
        Use the compiled walk where the world has one (False: the Problem's calls everywhere; the same
        answers, slower).
    start : tuple, optional
        (J, section): continue from the joints J, whose sections above ``section`` are placed (default
        the Problem's start, from its first section).

    Returns
    -------
    Rollout
    """
    sections = problem.sections
    if start is None:
        J = problem.start()
    else:
        J, first = start
        sections = sections[sections.index(first):]
    walk = observer.walk(problem) if compiled else None
    if walk is None:
        return _rollout_calls(problem, observer, policy, check, J, sections)
    obs, ok, row = walk.observe(sections[0], J)
    steps = []
    for section in sections:
        action = policy.act(obs.astype(np.float64))
        steps.append((J, action))
        if not ok:
            return Rollout(J, steps, "dead_end", section)
        status, J, obs, ok, row = walk.step(section, J, row, action, collide=check, box=check)
        if status != PLACED:
            return Rollout(J, steps, "collides" if status == COLLIDES else "outside_box", section)
    return Rollout(J, steps, "complete", 1)


def _rollout_calls(problem, observer, policy, check, J, sections):
    """:func:`policy_rollout` through the Problem's calls (any world)."""
    steps = []
    for section in sections:
        action, joint = policy_joint(problem, observer, policy, section, J)
        steps.append((J, action))
        if joint is None:
            return Rollout(J, steps, "dead_end", section)
        J = problem.with_joint(J, section, joint)
        if check:
            if section == 1 and not Walk.within_limits_many(problem, J[None])[0]:
                return Rollout(J, steps, "outside_box", section)
            if Walk.candidate_collides(problem, section, joint[None], J)[0]:
                return Rollout(J, steps, "collides", section)
    return Rollout(J, steps, "complete", 1)
