"""``policy`` (paths): the learned path policy (gsj/TunnelPath-v0), deterministic, one forward pass per
waypoint.

Waypoint t = 0 .. W-1: the observation gsj/TunnelPath-v0 gives there (:class:`gsj_env.pathobs.
PathObservation`: the target, the next step, the previous waypoint's joints, distances and branches,
lateral rays) goes through the network's mean head (no sampling); the action (3 per section, clipped
to [-1, 1]) places O_{n-2} .. O_1 in their admissible intervals (Eq. 7-11), the branch by continuity
with the previous waypoint (:func:`gsj_env.pathobs.place_waypoint`). No collision query is made while
deciding (the rays are counted in ``rays``); :meth:`agents.paths.base.PathPlanner.follow` verifies every
waypoint. The previous waypoint is the last one the policy placed completely (it does not know
whether that configuration touches a wall: it never asks).

The model's pieces (shipping, the probe, the checks) live in :mod:`agents.pathmodel`.
"""

from __future__ import annotations

import numpy as np

from gsj_env import LIMIT_TOL, Problem
from gsj_env import geometry as geo
from gsj_env.pathobs import PathObservation, place_waypoint, previous_of

from ..pathmodel import check_path_model, default_path_model_path, load_path_policy
from ..planners.options import Option
from .base import PathPlanner, PathProposal

__all__ = ["PathPolicyPlanner", "make", "OPTIONS", "LearnedPath", "joint_angles"]


def joint_angles(problem: Problem, rows) -> tuple:
    """Joint angles of a complete configuration and how far it leaves the joint box (no query).

    Parameters
    ----------
    problem : gsj_env.Problem
    rows : sequence of sequence of float
        n+1 joint centres O_0..O_n.

    Returns
    -------
    tuple
        (angles, excess): angles a (2n,) array beta_1..beta_n, gamma_1..gamma_n (rad, Eq. 17-19, 6);
        excess the largest amount (rad) by which an angle leaves its limits (<= gsj_env.LIMIT_TOL:
        inside the box).
    """
    c = problem.consts
    beta, gamma, _, _ = geo.angles_and_tool(c.lengths, c.twists_cs, rows)
    q = np.array(list(beta) + list(gamma))
    lo = np.concatenate([c.beta_lo, c.gamma_lo])
    hi = np.concatenate([c.beta_hi, c.gamma_hi])
    return q, float(max(0.0, np.max(q - hi), np.max(lo - q)))


def _within(excess: float) -> bool:
    return excess <= LIMIT_TOL


class LearnedPath(PathPlanner):
    """What the learned path planners share: the model, its checks, the observation and the rollout step.

    Parameters
    ----------
    model : str or os.PathLike, optional
        The SB3 zip of a gsj/TunnelPath-v0 policy (default the shipped
        ``agents/models/tunnelpath_ppo.zip``, :func:`agents.pathmodel.default_path_model_path`).

    Raises
    ------
    FileNotFoundError
        When the model file does not exist.
    ModelMismatch
        When it is not a path policy the numpy network can run.
    """

    stochastic = False

    def __init__(self, model=None):
        self.model_path = str(model) if model is not None else default_path_model_path()
        self.policy = load_path_policy(self.model_path)
        self._obs = None

    def observation(self, problem: Problem) -> PathObservation:
        """The observation builder of ``problem``'s chain (built once, then kept).

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        gsj_env.pathobs.PathObservation
        """
        if self._obs is None or self._obs.consts is not problem.consts:
            self._obs = PathObservation(problem.consts)
        return self._obs

    def check_problem(self, problem: Problem) -> None:
        """Refuse a problem the model was not trained for (:func:`agents.pathmodel.check_path_model`),
        then cast one ray outside the clock (gsj_env builds its ray mesh at the first ray; the Problem's
        counters are restored).

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        check_path_model(self.policy, problem)
        self.observation(problem)
        q, r = problem.query_count, problem.ray_count
        problem.rays([(0.0, 0.0, 0.0)], [(0.0, 0.0, 1e-3)])
        problem.query_count, problem.ray_count = q, r

    def observe(self, problem: Problem, tips: list, t: int, prev) -> np.ndarray:
        """The env's observation before waypoint ``t`` (rays counted, no query).

        Parameters
        ----------
        problem : gsj_env.Problem
        tips : list of gsj_env.problem.Tip
        t : int
        prev : gsj_env.pathobs.PathPrevious or None

        Returns
        -------
        numpy.ndarray
        """
        return self.observation(problem).build(problem, tips, t, prev)


class PathPolicyPlanner(LearnedPath):
    """Deterministic rollout of the path policy (module doc).

    Parameters
    ----------
    model : str or os.PathLike, optional
        As :class:`LearnedPath`.
    """

    name = "policy"

    def options(self) -> dict:
        """The planner's settings: ``{"model": path}``."""
        return {"model": self.model_path}

    def propose_path(self, problem: Problem, tips: list, rng: np.random.Generator) -> PathProposal:
        """One configuration per waypoint from the policy alone (``rng`` is not used).

        Parameters
        ----------
        problem : gsj_env.Problem
        tips : list of gsj_env.problem.Tip
        rng : numpy.random.Generator

        Returns
        -------
        PathProposal
            ``info``: ``dead_ends`` (waypoints with an empty admissible interval), ``outside_box``
            (placed configurations outside the joint box, known without a query).
        """
        pol = self.policy
        consts = problem.consts
        prev = None
        joints, reasons = [], []
        dead_ends = outside = 0
        for t, tip in enumerate(tips):
            problem.use_tip(tip)
            a = pol.act(self.observe(problem, tips, t, prev))
            rows, dead = place_waypoint(consts, tip, a.tolist(), None if prev is None else prev.rows)
            if dead:
                joints.append(None)
                reasons.append(f"dead end at section {dead}")
                dead_ends += 1
                continue
            _, excess = joint_angles(problem, rows)
            if not _within(excess):
                outside += 1
            joints.append(np.array(rows))
            reasons.append("")
            prev = previous_of(rows)
        return PathProposal(joints, reasons, {"dead_ends": dead_ends, "outside_box": outside})


def make(model=None) -> PathPolicyPlanner:
    """Registry factory of the ``policy`` path method (``policy:model=path/to/model.zip``).

    Parameters
    ----------
    model : str, optional
        The model file (default the shipped path model).

    Returns
    -------
    PathPolicyPlanner
    """
    return PathPolicyPlanner(model=model)


#: the options of :func:`make` (:mod:`agents.planners.options`)
OPTIONS = {"model": Option("path", none_ok=True)}
