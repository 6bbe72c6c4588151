"""Moving a complete arm into the joint box by kinematics alone: the repairs of ``policy`` and ``policy-search``.

The joint box can be checked only once the arm is complete: the sections are placed from the tip
(i = n-2 .. 1) and the last one, O_1, fixes the frames of every joint from the base (Eq. 3-4), so a
rollout learns only at its end that an angle is out of range. Two repairs, in this order, neither making
a collision query:

1. :func:`last_bends_in_box`: the last bend (section 1) moved along its admissible interval (Eq. 11), on
   the action's branch and on the other; the nearest bend whose arm is inside.
2. :func:`backtrack_into_box` (when no last bend will do): the bend of one earlier section s = 2, 3, ...
   (nearest the base first) moved along its admissible interval, nearest first, the later sections'
   actions replayed as they were (an action is in its section's own frame, gsj_env.geometry.place: the
   same action places the joint relative to the moved arm), then step 1 on the last section. The first
   arm inside the box is the answer.

``policy`` returns the repaired arm unchecked (its answer is verified like every other method's);
``policy-search`` checks the repaired links' clearance before it accepts one.
"""

from __future__ import annotations

import numpy as np

from .base import Walk

__all__ = ["last_bends_in_box", "last_bends_in_box_many", "backtrack_into_box", "bend_offsets"]


def last_bends_in_box(problem, J: np.ndarray, action, count: int) -> np.ndarray:
    """Positions of O_1 near ``action`` whose complete arm is inside the joint box (no collision query).

    ``count`` bends spread over section 1's admissible interval (action component 0 from -1 to 1) at the
    action's angle on the placing circle (component 1), on its branch and on the other; those that exist
    and are inside (:meth:`Walk.within_limits_many`), ordered by closeness to the action's bend, its branch
    first (ties in the order of the bends).

    Parameters
    ----------
    problem : gsj_env.Problem
    J : numpy.ndarray
        (n+1, 3) joints, every section but the last placed.
    action : array_like
        (3,) the action of the last section that put the arm outside the box.
    count : int
        Bends per branch (>= 1).

    Returns
    -------
    numpy.ndarray
        (K, 3), K >= 0: the candidates of O_1, best first.
    """
    return last_bends_in_box_many(problem, [J], action, count)[0]


def last_bends_in_box_many(problem, arms, action, count: int) -> list:
    """:func:`last_bends_in_box` for several arms with the same last action (one joint-box check for all).

    Parameters
    ----------
    problem : gsj_env.Problem
    arms : sequence of numpy.ndarray
        (n+1, 3) joints each, every section but the last placed.
    action : array_like
        (3,) the last section's action.
    count : int
        Bends per branch (>= 1).

    Returns
    -------
    list of numpy.ndarray
        Per arm, (K, 3) candidates of O_1 inside the box, best first (K >= 0).
    """
    a0 = np.linspace(-1.0, 1.0, count)
    own = 1.0 if action[2] >= 0 else -1.0
    acts = np.concatenate([np.stack([a0, np.full_like(a0, action[1]), np.full_like(a0, b)], axis=1)
                           for b in (own, -own)])
    cost = np.abs(acts[:, 0] - float(np.clip(action[0], -1.0, 1.0))) + 4.0 * (acts[:, 2] != own)
    order = np.argsort(cost, kind="stable")
    placed = [problem.place_many(1, J, acts[order]) for J in arms]
    full = [Walk.complete_many(problem, J, pls.joints[np.asarray(pls.ok, bool)]) for J, pls in zip(arms, placed)]
    sizes = [len(f) for f in full]
    if not sum(sizes):
        return [np.zeros((0, 3)) for _ in arms]
    inside = np.split(Walk.within_limits_many(problem, np.concatenate(full)), np.cumsum(sizes)[:-1])
    return [f[w, 1] for f, w in zip(full, inside)]


def bend_offsets(action0: float, count: int) -> np.ndarray:
    """The moved values of action component 0 that :func:`backtrack_into_box` tries for one section.

    ``action0 + linspace(-1, 1, count)`` clipped to [-1, 1], the action's own value and repeats dropped,
    nearest to ``action0`` first (ties: the lower first).

    Parameters
    ----------
    action0 : float
        The section's action component 0 (its bend along the admissible interval).
    count : int
        Offsets spread over [-1, 1] (>= 1).

    Returns
    -------
    numpy.ndarray
        (K,) values in [-1, 1], K <= count.
    """
    a = float(np.clip(action0, -1.0, 1.0))
    values = np.unique(np.clip(a + np.linspace(-1.0, 1.0, count), -1.0, 1.0))
    values = values[values != a]
    return values[np.argsort(np.abs(values - a), kind="stable")]


def backtrack_into_box(problem, steps, repair: int, count: int):
    """An arm inside the joint box from a rollout that ended outside it, by moving one earlier bend (module doc).

    Parameters
    ----------
    problem : gsj_env.Problem
    steps : sequence of (numpy.ndarray, numpy.ndarray)
        The rollout, one ``(J before the section, action)`` pair per section in placement order
        (sections n-2 .. 1; the last pair is section 1's).
    repair : int
        Bends per branch of the last section (:func:`last_bends_in_box`).
    count : int
        Offsets of component 0 per earlier section (:func:`bend_offsets`).

    Returns
    -------
    (numpy.ndarray or None, int or None)
        The complete arm (n+1, 3) and the section whose bend was moved, or (None, None) when no moved
        bend of any section 2 .. n-2 gives an arm inside the box.
    """
    last_action = steps[-1][1]
    for back in range(2, len(steps) + 1):          # section s = back: steps[-s] placed section s
        J_s, action_s = steps[-back]
        values = bend_offsets(action_s[0], count)
        if not len(values):
            continue
        acts = np.repeat(np.asarray(action_s, float)[None], len(values), axis=0)
        acts[:, 0] = values
        pls = problem.place_many(back, J_s, acts)
        arms = []
        for k in np.flatnonzero(np.asarray(pls.ok, bool)):
            J = problem.with_joint(J_s, back, pls.joints[k])
            for section in range(back - 1, 1, -1):             # the later sections' actions replayed
                pl = problem.place(section, J, steps[-section][1])
                if not pl.ok:
                    break
                J = problem.with_joint(J, section, pl.joint)
            else:
                arms.append(J)
        for J, cand in zip(arms, last_bends_in_box_many(problem, arms, last_action, repair) if arms else ()):
            if len(cand):
                return problem.with_joint(J, 1, cand[0]), back
    return None, None
