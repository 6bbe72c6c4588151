"""The path-planner interface: a path planner takes a :class:`gsj_env.Problem` (one world, one chain) and a
path of W target poses and returns a :class:`PathResult`: one configuration per waypoint, verified.

:meth:`PathPlanner.follow` is the same for every method (as :meth:`agents.planners.base.Planner.plan` is
for one target):

1. ``self.check_problem(problem)`` (a learned planner raises :class:`agents.errors.ModelMismatch`);
2. the path is checked (:func:`check_path`) and turned into the Problem's hot-path targets
   (``Problem.tip_for``, Eq. 4), before any work;
3. the Problem's query and ray counters are read, the clock started;
4. ``self.propose_path(problem, tips, rng)`` runs the method and returns a :class:`PathProposal` (a
   complete joint array J (n+1, 3) per waypoint, or None where it has none);
5. clock stopped, counters read again: ``solve_ms``, ``queries``, ``rays`` are the decisions' cost;
6. every proposed configuration is verified independently by ``problem.evaluate(J)`` at its own
   waypoint (pybullet clearance of every link, joint box, position and approach; not counted in
   ``solve_ms`` / ``queries``), and the joint steps between consecutive waypoints are measured
   (:func:`joint_steps`).

To add a method: subclass :class:`PathPlanner`, set ``name``, implement ``propose_path``; register it in
:data:`agents.paths.PATH_PLANNERS` (its module defines ``make(**options)`` and ``OPTIONS``).
"""

from __future__ import annotations

import abc
import math
import time
from dataclasses import dataclass, field

import numpy as np

from gsj_env import Problem

from ..planners.base import Method, make_rng

__all__ = ["PathPlanner", "PathProposal", "PathResult", "joint_steps", "check_path", "MAX_STEP_DEG"]

#: the largest joint change between consecutive waypoints (deg) of a path counted as followed smoothly
MAX_STEP_DEG = 5.0


def joint_steps(beta, gamma) -> np.ndarray:
    """The largest joint change between consecutive waypoints, degrees; batched over leading axes.

    For waypoints t and t+1 it is max_k max(|beta_k(t+1) - beta_k(t)|, |gamma_k(t+1) - gamma_k(t)|),
    each difference taken as the smallest angle (wrapped into [-180, 180) deg). NaN where either
    waypoint has no configuration (NaN angles).

    Parameters
    ----------
    beta, gamma : array_like
        (..., W, n) joint angles of W consecutive waypoints, rad (Eq. 6, 17-19), NaN rows where unsolved.

    Returns
    -------
    numpy.ndarray
        (..., W-1) degrees.

    Raises
    ------
    ValueError
        For shapes that differ or have fewer than 2 dimensions.
    """
    b = np.asarray(beta, float)
    g = np.asarray(gamma, float)
    if b.shape != g.shape or b.ndim < 2:
        raise ValueError(f"beta, gamma: expected two arrays of the same shape (..., W, n), got {b.shape} and {g.shape}")
    q = np.concatenate([b, g], axis=-1)
    d = np.diff(q, axis=-2)
    d = (d + math.pi) % (2.0 * math.pi) - math.pi
    with np.errstate(invalid="ignore"):
        out = np.degrees(np.abs(d).max(axis=-1)) if d.shape[-1] else np.zeros(d.shape[:-1])
    bad = np.isnan(d).any(axis=-1)
    return np.where(bad, np.nan, out)


def check_path(path) -> np.ndarray:
    """A path of target poses as a float array, checked.

    Parameters
    ----------
    path : array_like
        (W, 4, 4) homogeneous tip poses (base frame), W >= 2, finite.

    Returns
    -------
    numpy.ndarray
        (W, 4, 4) float.

    Raises
    ------
    ValueError
        ``path: ...`` for a wrong shape, fewer than 2 waypoints or non-finite numbers (the rigid-transform
        check of each pose is :meth:`gsj_env.Problem.tip_for`'s, reported by :meth:`PathPlanner.follow`
        with the waypoint's index).
    """
    try:
        arr = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("path: expected an array of target poses of shape (W, 4, 4)") from None
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(f"path: expected an array of target poses of shape (W, 4, 4), got {arr.shape}")
    if arr.shape[0] < 2:
        raise ValueError(f"path: expected at least 2 waypoints, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        k = int(np.flatnonzero(~np.isfinite(arr).all(axis=(1, 2)))[0])
        raise ValueError(f"path: waypoint {k}: expected finite numbers, found NaN or inf")
    return arr


@dataclass
class PathProposal:
    """What :meth:`PathPlanner.propose_path` returns.

    joints : list of W entries, each a complete (n+1, 3) configuration for that waypoint or None (no
        configuration: not attempted after a stop, or a dead end there).
    reasons : list of W str, why waypoint t has no good configuration when the planner knows ('' otherwise);
        the verdict comes from ``problem.evaluate`` anyway.
    info : method-specific numbers (JSON-serialisable), copied into :attr:`PathResult.info`.
    """

    joints: list
    reasons: list
    info: dict = field(default_factory=dict)


@dataclass
class PathResult:
    """One path planner on one path of W waypoints (every array indexed by waypoint first).

    method : the planner's registry name.
    success : every waypoint solved (collision-free, inside the joint box, position and approach met).
    completed : the number of waypoints solved in order from the first (W when ``success``).
    waypoint_success : (W,) bool, waypoint t solved (``Problem.evaluate(J).success``).
    complete : (W,) bool, a complete configuration was proposed for waypoint t (solved or not).
    joints : (W, n+1, 3) joint centres O_0..O_n, NaN where not complete.
    beta, gamma : (W, n) joint angles (rad), NaN where not complete.
    distances : (W, 2n-5) the paper's distances (Eq. 10 order), NaN where not complete.
    branches : (W, n-2) bool, gsj_core's branch of every section (Eq. 9), False where not complete.
    min_clearance : (W,) smallest link clearance; roll_error : (W,) rad (not controlled by the closed form);
        NaN where not complete.
    joint_steps_deg : (W-1,) :func:`joint_steps` between waypoints t and t+1 (NaN where either is not complete).
    max_joint_step_deg : the largest joint step inside the completed prefix (waypoints 0 .. completed-1);
        0.0 when fewer than 2 waypoints are completed.
    solve_ms : wall-clock time of ``propose_path`` (all waypoints), ms.
    queries, rays : collision queries and ray casts of ``propose_path``.
    reason : '' on success, else why the first unsolved waypoint is not solved (one line).
    waypoint_reason : (W,) list of str, the per-waypoint reason ('' where solved).
    info, seed : bookkeeping.
    """

    method: str
    success: bool
    completed: int
    waypoint_success: np.ndarray
    complete: np.ndarray
    joints: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    distances: np.ndarray
    branches: np.ndarray
    min_clearance: np.ndarray
    roll_error: np.ndarray
    joint_steps_deg: np.ndarray
    max_joint_step_deg: float
    solve_ms: float
    queries: int
    rays: int
    reason: str
    waypoint_reason: list
    info: dict = field(default_factory=dict)
    seed: int | None = None

    #: keys of :meth:`to_json` (the ``gsj follow --json`` answer, issue 12)
    JSON_KEYS = ("success", "completed", "max_joint_step_deg", "solve_ms", "queries", "waypoints")
    #: keys of each object of ``to_json()["waypoints"]``
    WAYPOINT_KEYS = ("beta", "gamma", "success", "min_clearance", "roll_error")

    @property
    def n_waypoints(self) -> int:
        """W, the number of waypoints of the path."""
        return int(len(self.waypoint_success))

    @property
    def ms_per_waypoint(self) -> float:
        """``solve_ms`` / W."""
        return float(self.solve_ms) / self.n_waypoints

    @property
    def queries_per_waypoint(self) -> float:
        """``queries`` / W."""
        return float(self.queries) / self.n_waypoints

    def followed(self, max_step_deg: float = MAX_STEP_DEG) -> bool:
        """The path followed smoothly: every waypoint solved and every joint step <= ``max_step_deg``.

        Parameters
        ----------
        max_step_deg : float, default MAX_STEP_DEG

        Returns
        -------
        bool
        """
        return bool(self.success) and float(self.max_joint_step_deg) <= float(max_step_deg)

    def to_json(self) -> dict:
        """The ``gsj follow --json`` answer (keys :attr:`JSON_KEYS`; per waypoint :attr:`WAYPOINT_KEYS`):
        angles in radians, empty lists where the waypoint is not solved; ``min_clearance`` and
        ``roll_error`` describe the proposed configuration when there is one (None otherwise), so a
        reader sees why it failed.

        Returns
        -------
        dict
            JSON-ready (no NaN: None).
        """
        wps = []
        for t in range(self.n_waypoints):
            ok = bool(self.waypoint_success[t])
            wps.append({"beta": self.beta[t].tolist() if ok else [], "gamma": self.gamma[t].tolist() if ok else [],
                        "success": ok, "min_clearance": _num(self.min_clearance[t]),
                        "roll_error": _num(self.roll_error[t])})
        return {"success": bool(self.success), "completed": int(self.completed),
                "max_joint_step_deg": float(self.max_joint_step_deg), "solve_ms": float(self.solve_ms),
                "queries": int(self.queries), "waypoints": wps}

    def to_dict(self) -> dict:
        """:meth:`to_json` plus the method, reasons, distances, branches, joints, joint steps, time and
        queries per waypoint, seed and info (an evaluation record).

        Returns
        -------
        dict
        """
        out = self.to_json()
        out.update({"method": self.method, "reason": self.reason, "waypoint_reason": list(self.waypoint_reason),
                    "followed": self.followed(), "rays": int(self.rays), "ms_per_waypoint": self.ms_per_waypoint,
                    "queries_per_waypoint": self.queries_per_waypoint,
                    "joint_steps_deg": [_num(x) for x in self.joint_steps_deg],
                    "distances": [[_num(x) for x in row] for row in self.distances.tolist()],
                    "branches": self.branches.tolist(), "seed": self.seed,
                    "info": {k: v for k, v in self.info.items()}})
        return out


def _num(v):
    f = float(v)
    return f if math.isfinite(f) else None


class PathPlanner(Method):
    """Base class of every path method. Subclasses set :attr:`name` and implement :meth:`propose_path`
    (:class:`agents.planners.base.Method` has the shared parts: options, describe, check_problem)."""

    #: registry name ('independent', 'continuation', ...)
    name: str = "path-planner"

    @abc.abstractmethod
    def propose_path(self, problem: Problem, tips: list, rng: np.random.Generator) -> PathProposal:
        """The method itself: a configuration for every waypoint.

        Parameters
        ----------
        problem : gsj_env.Problem
            The world's Problem; make waypoint t current with ``problem.use_tip(tips[t])`` before asking
            it anything about that target (``start``, ``place``, ``evaluate_rows`` ...).
        tips : list of gsj_env.problem.Tip
            W >= 2 waypoints (``Problem.tip_for`` of each pose, Eq. 4).
        rng : numpy.random.Generator
            The source of every random number the method draws.

        Returns
        -------
        PathProposal
            Exactly W entries.
        """

    def follow(self, problem: Problem, path, seed=0) -> PathResult:
        """Run the method along ``path`` and verify every waypoint (module doc: what is timed and counted).

        Parameters
        ----------
        problem : gsj_env.Problem
            The world's Problem (its current target is restored afterwards).
        path : array_like
            (W, 4, 4) target poses, W >= 2 (:func:`check_path`).
        seed : int, numpy.random.SeedSequence or numpy.random.Generator
            The explicit seed of the method's randomness (:func:`agents.planners.base.make_rng`).

        Returns
        -------
        PathResult

        Raises
        ------
        ValueError
            ``path: ...`` for a bad path (naming the waypoint), or a bad seed.
        agents.errors.ModelMismatch
            From :meth:`check_problem`.
        """
        self.check_problem(problem)
        poses = check_path(path)
        tips = []
        for t, T in enumerate(poses):
            try:
                tips.append(problem.tip_for(T))
            except ValueError as exc:
                raise ValueError(f"path: waypoint {t}: {str(exc).split(': ', 1)[-1]}") from None
        rng = make_rng(seed)
        seed_value = int(seed) if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) else None
        old = problem.tip
        q0, r0 = problem.query_count, problem.ray_count
        t0 = time.perf_counter()
        try:
            prop = self.propose_path(problem, tips, rng)
            solve_ms = (time.perf_counter() - t0) * 1e3
            queries = problem.query_count - q0
            rays = problem.ray_count - r0
            result = self._verify(problem, tips, prop, solve_ms, queries, rays)
        finally:
            problem.use_tip(old)
        result.seed = seed_value
        return result

    # ------------------------------------------------------------------ verification
    def _verify(self, problem, tips, prop: PathProposal, solve_ms, queries, rays) -> PathResult:
        W = len(tips)
        n = problem.n
        if len(prop.joints) != W or len(prop.reasons) != W:
            raise RuntimeError(f"{self.name}: propose_path() returned {len(prop.joints)} configurations and "
                               f"{len(prop.reasons)} reasons for {W} waypoints")
        joints = np.full((W, n + 1, 3), np.nan)
        beta = np.full((W, n), np.nan)
        gamma = np.full((W, n), np.nan)
        dist = np.full((W, 2 * n - 5), np.nan)
        br = np.zeros((W, n - 2), bool)
        mc = np.full(W, np.nan)
        roll = np.full(W, np.nan)
        ok = np.zeros(W, bool)
        complete = np.zeros(W, bool)
        why = []
        for t, J in enumerate(prop.joints):
            if J is None:
                why.append(prop.reasons[t] or "no configuration")
                continue
            J = np.asarray(J, float)
            if J.shape != (n + 1, 3) or not np.all(np.isfinite(J)):
                raise RuntimeError(f"{self.name}: propose_path() returned joints of shape {J.shape} with NaN "
                                   f"rows at waypoint {t}; expected a complete ({n + 1}, 3) configuration or None")
            problem.use_tip(tips[t])
            ev = problem.evaluate(J)
            complete[t] = True
            ok[t] = bool(ev.success)
            joints[t], beta[t], gamma[t] = J, ev.beta, ev.gamma
            dist[t], br[t] = ev.distances, ev.branches
            mc[t], roll[t] = float(ev.min_clearance), float(ev.roll_error)
            why.append("" if ok[t] else (prop.reasons[t] or _verdict(ev)))
        steps = joint_steps(beta, gamma)
        completed = int(np.argmin(ok)) if not ok.all() else W
        inside = steps[: max(completed - 1, 0)]
        max_step = float(np.max(inside)) if inside.size else 0.0
        first_bad = next((t for t in range(W) if not ok[t]), None)
        reason = "" if first_bad is None else f"waypoint {first_bad}: {why[first_bad]}"
        return PathResult(method=self.name, success=bool(ok.all()), completed=completed, waypoint_success=ok,
                          complete=complete, joints=joints, beta=beta, gamma=gamma, distances=dist, branches=br,
                          min_clearance=mc, roll_error=roll, joint_steps_deg=steps, max_joint_step_deg=max_step,
                          solve_ms=float(solve_ms), queries=int(queries), rays=int(rays), reason=reason,
                          waypoint_reason=why, info=dict(prop.info))


def _verdict(ev) -> str:
    """Why an evaluated configuration is not a solution (one line)."""
    parts = []
    if not ev.collision_free:
        parts.append(f"collides (min clearance {float(ev.min_clearance):.3g})")
    if not ev.within_limits:
        parts.append(f"outside the joint box by {math.degrees(float(ev.limit_excess)):.2f} deg")
    if not ev.target_met:
        parts.append(f"target missed (position {float(ev.position_error):.2g}, approach {float(ev.approach_error):.2g})")
    return "; ".join(parts) or "rejected by evaluate"
