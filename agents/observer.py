"""What a learned policy sees: :class:`Observer`, the observation the environment returns in a state,
for any Problem (one state, or many at once), :func:`policy_joint`, the joint the deterministic policy
places from a state, and :func:`warm_up`, a world's one-time set-up outside a decision's clock.
:mod:`agents.model` (the models) and the planners use them."""

from __future__ import annotations

import numpy as np

import gsj_env
from gsj_env import Problem
from gsj_core.kernels import angles_batch, chain_params
from gsj_env.box_walk import BoxWalk
from gsj_env.geometry_batch import place_rows
from gsj_env.observation import LAYOUTS, layout
from gsj_env.sim import COLLIDES_MARGIN

__all__ = ["Observer", "policy_joint", "warm_up"]


class Observer:
    """The observation the environment returns in a state (section, J), for any Problem.

    ``Problem.observe(section, J, spec)`` with the observation spec of the layout ``version``
    (``gsj_env.observation.layout``) built once per chain constants and kept.
    ``tests/agents/test_policy.py`` checks the equality with the env's own observations along env episodes.

    Parameters
    ----------
    version : int or str
        The layout (a key of ``gsj_env.observation.LAYOUTS``; default ``gsj_env.OBS_VERSION``): a
        model's :func:`model_obs_version`.
    """

    def __init__(self, version=gsj_env.OBS_VERSION):
        self.version = int(version)
        if self.version not in LAYOUTS:
            raise ValueError(f"version: expected one of {sorted(LAYOUTS)}, got {version!r}")
        self._specs = {}
        self._walk = None

    def walk(self, problem: Problem) -> BoxWalk | None:
        """The compiled walk of ``problem`` for this layout (``gsj_env.box_walk.BoxWalk``: the observations
        of :meth:`__call__`, to the bit), None where its walls are not boxes only; kept for the last Problem.

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        gsj_env.box_walk.BoxWalk or None
        """
        if self._walk is None or self._walk[0] is not problem:
            self._walk = (problem, BoxWalk.of(problem, self.spec(problem)))
        return self._walk[1]

    def spec(self, problem: Problem):
        """The observation spec of ``problem``'s chain (built on first use, then kept).

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        gsj_env.observation.ReachObservation or gsj_env.observation.ArmObservation
        """
        key = id(problem.consts)
        spec = self._specs.get(key)
        if spec is None or spec[0] is not problem.consts:
            spec = (problem.consts, layout(self.version, problem.consts))
            self._specs = {key: spec}
        return spec[1]

    def __call__(self, problem: Problem, section: int, J) -> np.ndarray:
        """The observation before placing ``section``.

        Parameters
        ----------
        problem : gsj_env.Problem
        section : int
            The section about to be placed (n-2 .. 1).
        J : array_like
            (n+1, 3) joints, the unplaced ones NaN.

        Returns
        -------
        numpy.ndarray
            The observation (float64), casting rays (counted in ``problem.ray_count``), no collision query.
        """
        return np.asarray(problem.observe(section, J, spec=self.spec(problem)), float)

    def many(self, problem: Problem, section: int, Js, intervals: tuple | None = None) -> np.ndarray:
        """The observations of B states before placing ``section``: the rows :meth:`__call__` gives one by
        one, to the bit (one compiled call, the rays cast in one batch and counted alike).

        Parameters
        ----------
        problem : gsj_env.Problem
        section : int
            The section about to be placed (n-2 .. 1; not validated).
        Js : array_like
            (B, n+1, 3) joints, the unplaced ones NaN; O_{section+1} and O_{section+2} placed in each.
        intervals : tuple of numpy.ndarray, optional
            ``problem.consts.intervals_many(section, ...)`` of these states when already computed.

        Returns
        -------
        numpy.ndarray
            (B, obs_dim) float64.
        """
        Js = np.asarray(Js, float)
        if intervals is None:
            intervals = problem.consts.intervals_many(section, Js[:, section + 1], Js[:, section + 2])
        return np.asarray(self.spec(problem).build_many(problem, section, Js, *intervals), float)


def policy_joint(problem: Problem, observer: Observer, policy, section: int, J: np.ndarray) -> tuple:
    """The deterministic policy's action before placing ``section`` and the joint it places: the
    observation ``Problem.observe`` gives and the joint ``Problem.place`` places (the same numbers, through
    the compiled calls for one state: ``ChainConstants.intervals_many``, :meth:`Observer.many`,
    ``gsj_env.geometry_batch.place_rows``; the action clipped to [-1, 1] as ``Problem.place`` clips it).

    Parameters
    ----------
    problem : gsj_env.Problem
    observer : Observer
    policy : agents.model.NumpyPolicy
    section : int
        The section about to be placed (n-2 .. 1; not validated).
    J : numpy.ndarray
        (n+1, 3) joints, O_{section+1} and O_{section+2} placed.

    Returns
    -------
    action : numpy.ndarray
        (3,) the policy's action (``policy.act``).
    joint : numpy.ndarray or None
        (3,) O_section, None where the section has no admissible placement (a dead end).
    """
    consts = problem.consts
    ok, table = consts.intervals_many(section, J[None, section + 1], J[None, section + 2])
    action = policy.act(observer.many(problem, section, J[None], (ok, table))[0])
    if not ok[0]:
        return action, None
    joint = place_rows(section, table, np.clip(action, -1.0, 1.0)[None, None], consts.lengths[section],
                       consts.lengths[section + 1])
    return action, joint[0, 0]


def warm_up(problem: Problem, observer: Observer, many: bool = False) -> None:
    """One-time per-world set-up outside a decision's clock and counters.

    gsj_env builds its ray-casting mesh lazily at the first ray, and numba loads a compiled kernel at its
    first call in a process; :meth:`agents.planners.base.Planner.plan` calls ``check_problem`` (which calls
    this) before it starts the clock. One observation of the start state; with ``many`` the same through
    :meth:`Observer.many`, and one call of each the searches make (the links' queries, a placement, the
    joint box's angles); the compiled walk's kernels (:meth:`Observer.walk`). The Problem's ``query_count``
    and ``ray_count`` are restored, so the decision's counts are its own.

    Parameters
    ----------
    problem : gsj_env.Problem
    observer : Observer
    many : bool, default False
        Also the batched calls (:meth:`Observer.many`, ``ChainConstants.intervals_many``,
        ``gsj_env.geometry_batch.place_rows``) and the queries of the planners that search.
    """
    q, r = problem.query_count, problem.ray_count
    J = problem.start()
    s = problem.sections[0]
    observer(problem, s, J)
    if many:
        ok, table = problem.consts.intervals_many(s, J[None, s + 1], J[None, s + 2])
        observer.many(problem, s, J[None], (ok, table))
        place_rows(s, table[ok], np.zeros((int(ok.sum()), 1, 3)), 1.0, 1.0)
        # the searches' own calls: the links' queries (bounded, unbounded, one), a placement, the joint box
        a, b = np.zeros((1, 3)), J[None, s + 1]
        problem.links_clearance(a, b, bound=COLLIDES_MARGIN)
        problem.links_clearance(a, b)
        problem.link_clearance(a[0], b[0])
        problem.place_many(s, J, np.zeros((1, 3)))
        full = np.where(np.isnan(J), 0.0, J)[None]
        angles_batch(chain_params(problem.chain), full, np.empty((1, problem.chain.n)), np.empty((1, problem.chain.n)))
    walk = observer.walk(problem)
    if walk is not None:                       # its kernels (each branch of a step is compiled with it)
        _, ok, row = walk.observe(s, J)
        if ok:
            walk.step(s, J, row, np.zeros(3), collide=True, box=True)
    problem.query_count = q
    problem.ray_count = r
