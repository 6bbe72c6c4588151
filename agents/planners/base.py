"""The planner interface: a planner takes a :class:`gsj_env.Problem` (one world, one chain, one target) and
returns a :class:`PlanResult`: the solution, or the best attempt and why it is not one.

A planner only *chooses* the closed form's free inputs, section by section (i = n-2 .. 1): the distances
l_{v,i+1}, l_{O,i} and the branch, through the Problem (``place``, ``place_many``, ``place_distances``).
The Problem owns the kinematics and the walls; the planner owns the search. :meth:`Planner.plan` is
the same for every method:

1. ``self.check_problem(problem)`` (a learned planner raises :class:`ModelMismatch` here when its model
   was trained for another chain or observation);
2. the collision-query counter of the Problem is read, the clock started;
3. ``self.propose(problem, rng)`` runs the method and returns a :class:`Proposal` (a complete joint array
   J (n+1, 3), or None and the reason);
4. clock stopped, counter read again: ``solve_ms`` and ``queries`` are the decision's cost;
5. the proposal is verified independently by ``problem.evaluate(J)`` (pybullet check of every link and
   the joint box; not counted in ``solve_ms`` / ``queries``, it is the same for every method).

To add a method: subclass :class:`Planner`, set ``name``, implement ``propose``; register it in
:mod:`agents.planners` (see there for the lazy ``policy`` / ``policy-search`` entries).
"""

from __future__ import annotations

import abc
import math
import time
from dataclasses import dataclass, field

import numpy as np

from gsj_core.kernels import angles_batch, chain_params
from gsj_env import Problem
from gsj_env.sim import COLLISION_TOL

from ..errors import ModelMismatch

__all__ = ["Method", "Planner", "PlanResult", "Proposal", "ModelMismatch", "make_rng", "Walk", "int_option", "float_option",
           "clearance_floor"]


def make_rng(seed) -> np.random.Generator:
    """A Generator from an explicit seed.

    Parameters
    ----------
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        A Generator is returned as is. ``None`` is refused: every stochastic planner must be
        reproducible, so the caller passes the seed explicitly.

    Returns
    -------
    numpy.random.Generator

    Raises
    ------
    ValueError
        For None, a negative int, a bool or another type.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None:
        raise ValueError("seed: expected an int, a numpy SeedSequence or Generator (explicit seeds only)")
    if isinstance(seed, (bool, np.bool_)):
        raise ValueError(f"seed: expected an int, got {seed!r}")
    if isinstance(seed, (int, np.integer)):
        if seed < 0:
            raise ValueError(f"seed: expected a non-negative int, got {seed}")
        return np.random.default_rng(int(seed))
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    raise ValueError(f"seed: expected an int, a numpy SeedSequence or Generator, got {type(seed).__name__}")


@dataclass
class Proposal:
    """What :meth:`Planner.propose` returns.

    joints : (n+1, 3) complete configuration (the planner's answer, or its best failed attempt), or None
        when it never completed one (dead end / budget spent before any complete configuration).
    reason : why this is not a solution when the planner knows ('' otherwise); the final verdict comes
        from ``problem.evaluate`` anyway.
    dead_end : informational; a proposal without joints always counts as a dead end (no complete
        configuration: some section had no admissible placement, or every branch of a pruning search hit
        a wall).
    attempts : complete configurations tried (random/oracle), nodes expanded (grid), 1 (greedy, policy).
    info : method-specific numbers (JSON-serialisable) copied into :attr:`PlanResult.info`.
    """

    joints: np.ndarray | None
    reason: str = ""
    dead_end: bool = False
    attempts: int = 1
    info: dict = field(default_factory=dict)


@dataclass
class PlanResult:
    """One planner on one target.

    success : target position and approach met, collision-free, within the joint box (= evaluate().success).
    complete : a complete configuration was produced (success or not); False for a dead end.
    joints : (n+1, 3) joint centres O_0..O_n of the returned configuration (None when not complete).
    beta, gamma : (n,) joint angles, rad; distances : (2n-5,) paper order; branches : (n-2,) bool
        (all empty arrays when not complete).
    collision_free, within_limits, target_met : verdicts on the returned configuration (False if none).
    min_clearance : smallest link clearance (NaN if none); clearance : (n,) per link.
    roll_error : rad, about the tool axis, not controlled by the closed form (NaN if none).
    position_error, approach_error, limit_excess : from evaluate (NaN if none).
    solve_ms : wall-clock time of the decision (``propose``), ms. queries : collision queries of the decision.
    rays : ray casts of the decision (learned planners' observations), 0 when the Problem has no counter.
    dead_end : no complete configuration was produced (= not complete); ``reason`` says where it stopped.
    reason : '' on success, else why not (one line).
    attempts, info, method, seed : bookkeeping.
    """

    method: str
    success: bool
    complete: bool
    joints: np.ndarray | None
    beta: np.ndarray
    gamma: np.ndarray
    distances: np.ndarray
    branches: np.ndarray
    collision_free: bool
    within_limits: bool
    target_met: bool
    min_clearance: float
    clearance: np.ndarray
    roll_error: float
    position_error: float
    approach_error: float
    limit_excess: float
    solve_ms: float
    queries: int
    rays: int
    dead_end: bool
    reason: str
    attempts: int = 1
    info: dict = field(default_factory=dict)
    seed: int | None = None

    #: keys of :meth:`to_dict` (the ``gsj solve --json`` object)
    KEYS = ("method", "success", "reason", "beta", "gamma", "distances", "branches", "joints", "collision_free",
            "within_limits", "target_met", "min_clearance", "clearance", "roll_error", "position_error",
            "approach_error", "limit_excess", "solve_ms", "queries", "rays", "dead_end", "attempts", "seed",
            "info")

    def to_dict(self, solution_only: bool = True) -> dict:
        """A JSON-ready dict (lists, floats, None for NaN): the ``gsj solve --json`` object.

        Parameters
        ----------
        solution_only : bool, default True
            The ``gsj solve --json`` contract: the configuration fields ``beta``, ``gamma``, ``distances``,
            ``branches``, ``joints``, ``clearance`` are empty lists unless ``success``; the verdicts
            (``collision_free``, ``within_limits``, ``min_clearance``, ``roll_error``) still describe the best
            attempt when there was one, so a reader sees why it failed.

        Returns
        -------
        dict
            The keys of :attr:`KEYS`.
        """
        show = self.success or not solution_only

        def arr(a):
            if not show or a is None:
                return []
            return [_jsonable(v) for v in np.asarray(a).tolist()]

        return {
            "method": self.method, "success": bool(self.success), "reason": self.reason,
            "beta": arr(self.beta), "gamma": arr(self.gamma), "distances": arr(self.distances),
            "branches": [bool(b) for b in (self.branches if show else [])],
            "joints": arr(self.joints), "collision_free": bool(self.collision_free),
            "within_limits": bool(self.within_limits), "target_met": bool(self.target_met),
            "min_clearance": _jsonable(self.min_clearance), "clearance": arr(self.clearance),
            "roll_error": _jsonable(self.roll_error), "position_error": _jsonable(self.position_error),
            "approach_error": _jsonable(self.approach_error), "limit_excess": _jsonable(self.limit_excess),
            "solve_ms": float(self.solve_ms), "queries": int(self.queries), "rays": int(self.rays),
            "dead_end": bool(self.dead_end), "attempts": int(self.attempts), "seed": self.seed,
            "info": {k: _jsonable(v) for k, v in self.info.items()},
        }


def _jsonable(v):
    """float/int/bool/None/nested lists for json.dumps; NaN and inf become None."""
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return f if math.isfinite(f) else None
    return v


class Method(abc.ABC):
    """What every method (a reach :class:`Planner`, a path planner of :mod:`agents.paths`) shares: its
    registry name, whether it draws random numbers, its settings and the problem check.

    A method object holds only its options (and, for learned methods, the loaded model): it keeps no
    state between targets or paths, so the answer depends only on the problem (and path) and the seed.
    """

    #: registry name ('random', 'greedy', 'continuation', ...)
    name: str = "method"
    #: whether the method draws random numbers (then it needs a seed)
    stochastic: bool = True

    def options(self) -> dict:
        """The method's settings (JSON-serialisable), reported in the evaluation JSON."""
        return {}

    def describe(self) -> str:
        """``name`` and options, e.g. ``greedy(k=16)``."""
        opts = ", ".join(f"{k}={v}" for k, v in self.options().items())
        return f"{self.name}({opts})" if opts else self.name

    def check_problem(self, problem: Problem) -> None:
        """Refuse a problem this method cannot handle (default: any).

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
            (learned methods) when the model was trained for another chain or observation.
        """


class Planner(Method):
    """Base class of every reach method. Subclasses set :attr:`name` and implement :meth:`propose`
    (:class:`Method` has the shared parts)."""

    name: str = "planner"

    @abc.abstractmethod
    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal:
        """The method itself: choose the placements for ``problem``.

        Parameters
        ----------
        problem : gsj_env.Problem
            A fresh ``problem.start()`` is the starting point.
        rng : numpy.random.Generator
            The source of every random number the method draws.

        Returns
        -------
        Proposal
        """

    def plan(self, problem: Problem, seed=0) -> PlanResult:
        """Run the method on ``problem`` and verify its answer (module doc: what is timed and counted).

        Parameters
        ----------
        problem : gsj_env.Problem
        seed : int, numpy.random.SeedSequence or numpy.random.Generator
            The explicit seed of the method's randomness (:func:`make_rng`).

        Returns
        -------
        PlanResult

        Raises
        ------
        ModelMismatch
            From :meth:`check_problem`.
        ValueError
            For a bad ``seed``.
        """
        self.check_problem(problem)
        rng = make_rng(seed)
        seed_value = int(seed) if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) else None
        q0, r0 = problem.query_count, problem.ray_count
        t0 = time.perf_counter()
        prop = self.propose(problem, rng)
        solve_ms = (time.perf_counter() - t0) * 1e3
        queries = problem.query_count - q0
        rays = problem.ray_count - r0
        result = self._verify(problem, prop, solve_ms, queries, rays)
        result.seed = seed_value
        return result

    # ------------------------------------------------------------------ verification
    def _verify(self, problem, prop: Proposal, solve_ms: float, queries: int, rays: int) -> PlanResult:
        n = problem.chain.n
        empty = np.zeros(0)
        if prop.joints is None:
            return PlanResult(
                method=self.name, success=False, complete=False, joints=None, beta=empty, gamma=empty,
                distances=empty, branches=np.zeros(0, bool), collision_free=False, within_limits=False,
                target_met=False, min_clearance=float("nan"), clearance=empty, roll_error=float("nan"),
                position_error=float("nan"), approach_error=float("nan"), limit_excess=float("nan"),
                solve_ms=solve_ms, queries=queries, rays=rays, dead_end=True,
                reason=prop.reason or "no complete configuration", attempts=prop.attempts, info=dict(prop.info))
        J = np.asarray(prop.joints, dtype=float)
        if J.shape != (n + 1, 3) or not np.all(np.isfinite(J)):
            raise RuntimeError(f"{self.name}: propose() returned joints of shape {J.shape} with NaN rows; "
                               f"expected a complete (n+1, 3) = ({n + 1}, 3) configuration or None")
        ev = problem.evaluate(J)
        target_met = bool(ev.target_met)
        success = bool(ev.success)
        if success:
            reason = ""
        else:
            why = []
            if not ev.collision_free:
                links = [str(k + 1) for k in np.flatnonzero(np.asarray(ev.clearance) <= COLLISION_TOL)]
                why.append(f"collides (link {', '.join(links)}; min clearance {float(ev.min_clearance):.3g})")
            if not ev.within_limits:
                why.append(f"outside the joint box by {np.rad2deg(float(ev.limit_excess)):.2f} deg")
            if not target_met:
                why.append(f"target missed (position {float(ev.position_error):.2g}, "
                           f"approach {float(ev.approach_error):.2g})")
            reason = "; ".join(why) or "rejected by evaluate"
            if prop.reason:
                reason = f"{prop.reason}: best attempt {reason}"
        return PlanResult(
            method=self.name, success=success, complete=True, joints=J, beta=np.asarray(ev.beta, float),
            gamma=np.asarray(ev.gamma, float), distances=np.asarray(ev.distances, float),
            branches=np.asarray(ev.branches, bool), collision_free=bool(ev.collision_free),
            within_limits=bool(ev.within_limits), target_met=target_met,
            min_clearance=float(ev.min_clearance), clearance=np.asarray(ev.clearance, float),
            roll_error=float(ev.roll_error), position_error=float(ev.position_error),
            approach_error=float(ev.approach_error), limit_excess=float(ev.limit_excess), solve_ms=solve_ms,
            queries=queries, rays=rays, dead_end=False, reason=reason, attempts=prop.attempts,
            info=dict(prop.info))


class Walk:
    """Helpers shared by the sampling planners: one walk over the sections of a Problem.

    Sections run i = n-2 .. 1 (``problem.sections``). Placing section i fixes O_i, i.e. link i+1
    (O_i - O_{i+1}); the last section (i = 1) also fixes link 1 (O_0 - O_1), and only then are all joints
    known, so the joint box can be checked (without collision queries) only there.
    """

    @staticmethod
    def fixed_links(problem, section: int, joints_batch: np.ndarray, J: np.ndarray):
        """The link(s) fixed by placing ``section`` at candidate joints: link i+1 always, for section 1 also link 1.

        Parameters
        ----------
        problem : gsj_env.Problem
        section : int
        joints_batch : numpy.ndarray
            (K, 3) candidate positions of O_section.
        J : numpy.ndarray
            (n+1, 3) joints placed so far, or (K, n+1, 3): each candidate's own (candidates of several
            partial arms in one batch).

        Returns
        -------
        list of (numpy.ndarray, numpy.ndarray)
            Segments (A (K, 3), B (K, 3)).
        """
        K = joints_batch.shape[0]
        nxt = np.repeat(J[section + 1][None], K, axis=0) if J.ndim == 2 else J[:, section + 1]
        segs = [(joints_batch, nxt)]
        if section == 1:
            segs.append((np.zeros((K, 3)), joints_batch))
        return segs

    @staticmethod
    def candidate_clearance(problem, section: int, joints_batch: np.ndarray, J: np.ndarray,
                            bound: float | None = None) -> np.ndarray:
        """Clearance of the link(s) each candidate fixes (Eq. 12-16 by pybullet; the min of both links for section 1).

        Costs K collision queries (2K for section 1).

        Parameters
        ----------
        problem : gsj_env.Problem
        section : int
        joints_batch : numpy.ndarray
            (K, 3) candidate positions of O_section.
        J : numpy.ndarray
            (n+1, 3) joints placed so far, or (K, n+1, 3) per candidate (:meth:`fixed_links`).
        bound : float, optional
            Clearances above it reported as it (cheaper queries: gsj_env.Problem.links_clearance).

        Returns
        -------
        numpy.ndarray
            (K,) clearances.
        """
        out = None
        for a, b in Walk.fixed_links(problem, section, joints_batch, J):
            c = np.asarray(problem.links_clearance(np.ascontiguousarray(a), np.ascontiguousarray(b), bound=bound), float)
            out = c if out is None else np.minimum(out, c)
        return out

    @staticmethod
    def candidate_collides(problem, section: int, joints_batch: np.ndarray, J: np.ndarray) -> np.ndarray:
        """Whether the link(s) each candidate fixes collide: ``candidate_clearance(...) <= COLLISION_TOL``
        (the verification's test), by the cheaper collision test (gsj_env.Problem.links_collide); K
        queries (2K for section 1) with the arguments of :meth:`candidate_clearance`.

        Returns
        -------
        numpy.ndarray
            (K,) bool.
        """
        out = None
        for a, b in Walk.fixed_links(problem, section, joints_batch, J):
            c = problem.links_collide(np.ascontiguousarray(a), np.ascontiguousarray(b))
            out = c if out is None else out | c
        return out

    @staticmethod
    def measure_tip_clearance(problem) -> float:
        """Clearance of link n, fixed by the target before any placement.

        One query, made (and counted) on every call, so that a method's count does not depend on which
        method asked first (the Problem's cached ``tip_clearance`` is counted only once per Problem).

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        float
        """
        J = problem.start()
        n = problem.chain.n
        return float(problem.link_clearance(J[n - 1], J[n]))

    @staticmethod
    def complete_many(problem, J: np.ndarray, joints_batch: np.ndarray) -> np.ndarray:
        """Complete configurations: J with O_1 set to each candidate of the last section.

        Parameters
        ----------
        problem : gsj_env.Problem
        J : numpy.ndarray
            (n+1, 3) joints, O_1 not yet placed, or (K, n+1, 3): each candidate's own (:meth:`fixed_links`).
        joints_batch : numpy.ndarray
            (K, 3) candidates of O_1.

        Returns
        -------
        numpy.ndarray
            (K, n+1, 3).
        """
        K = joints_batch.shape[0]
        full = np.repeat(J[None], K, axis=0) if J.ndim == 2 else np.array(J, dtype=float)
        full[:, 1] = joints_batch
        return full

    @staticmethod
    def within_limits_many(problem, full: np.ndarray) -> np.ndarray:
        """The joint box check of complete configurations (gsj_core's compiled angles, Eq. 17-19 and 6, as
        ``gsj_core.angles_from_joints`` computes them, without its input checks: the configurations are the
        Problem's own placements, and every answer is verified by ``Problem.evaluate``; no collision query).

        Parameters
        ----------
        problem : gsj_env.Problem
        full : numpy.ndarray
            (K, n+1, 3) complete configurations.

        Returns
        -------
        numpy.ndarray
            (K,) bool.
        """
        chain = problem.chain
        flat = np.ascontiguousarray(full, dtype=np.float64).reshape(-1, chain.n + 1, 3)
        beta = np.empty((flat.shape[0], chain.n))
        gamma = np.empty((flat.shape[0], chain.n))
        angles_batch(chain_params(chain), flat, beta, gamma)
        return chain.within_limits(beta, gamma)


def clearance_floor(min_clearance: float) -> float:
    """The clearance a link must exceed to be kept by a search.

    ``min_clearance``, but never below gsj_env's ``COLLISION_TOL``, the verification's own test
    (``Problem.evaluate``), so that a search never settles on a graze that the verification then rejects.

    Parameters
    ----------
    min_clearance : float

    Returns
    -------
    float
    """
    return max(float(min_clearance), COLLISION_TOL)


def arm_clearance(problem, rows, floor: float) -> float:
    """The smallest clearance of links n-1 .. 1 of a complete configuration ``rows`` (n+1, 3), one counted
    query a link in the order the joints are placed, stopping at the first link at or below ``floor``
    (then that link's clearance); link n is the target's (``Problem.tip_clearance``).

    Returns
    -------
    float
        ``> floor`` exactly when every link clears.
    """
    c_min = math.inf
    for link in range(problem.n - 1, 0, -1):
        c_min = min(c_min, problem.segment_clearance(rows[link - 1], rows[link], link))
        if c_min <= floor:
            break
    return c_min


def int_option(name: str, value, minimum: int = 1) -> int:
    """An integer planner option.

    Parameters
    ----------
    name : str
        The option's name, for the error.
    value : int
    minimum : int, default 1

    Returns
    -------
    int

    Raises
    ------
    ValueError
        Naming the option, unless ``value`` is an integer >= ``minimum``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def float_option(name: str, value, low: float = 0.0, strict: bool = True) -> float:
    """A finite float planner option > ``low`` (>= ``low`` unless ``strict``).

    Parameters
    ----------
    name : str
        The option's name, for the error.
    value : float
    low : float, default 0.0
    strict : bool, default True

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming the option, for a non-number, a non-finite value or one out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (v <= low if strict else v < low):
        raise ValueError(f"{name}: expected a finite number {'>' if strict else '>='} {low:g}, got {value!r}")
    return v
