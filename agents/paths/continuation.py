"""``continuation``: the paper's rule along a path (Section 4.2-4.3), made to survive the walls.

The first waypoint is solved by a reach planner (``start``, default ``dls``: damped least squares from
random seeds in the joint box, :mod:`agents.planners.dls`; the first waypoint of a hard insertion path
bends every joint close to its limit, where the depth-first ``oracle`` of the distances rarely lands inside
the box within its budget). From then on, at every waypoint:

1. **Keep the distances** of the previous waypoint and let the closed form give the next configuration
   (Eq. 4, 7-9), each section's root of Eq. (9) chosen by continuity, the one nearest the previous
   joint (MATH.md: the +/- label is not continuous along a path): :func:`gsj_core.continuity.solve_continuous`.
2. Where that configuration does not exist, leaves the joint box, moves a joint by more than
   ``max_step_deg`` or touches a wall, **search nearby distances**: ``samples`` random directions (from
   the path's seed) and the 2(2n-5) coordinate directions on each of ``rings`` spheres around the previous
   distances, of radii ``radius`` / 2^(rings-1) .. ``radius`` in units of each distance's Eq. (11) range
   (and likewise around their linear prediction, around the previous configuration carried into the
   admissible placements of Eq. 10-11 for the new target, which always exist, and around the nearest
   configuration inside the joint box that damped least squares finds from the previous angles); all solved at once (roots
   by continuity), refined ``rounds`` times around the best; the ones inside the joint box and within
   ``max_step_deg`` of the previous angles are checked against the walls in order of joint change (the largest
   |delta beta|, |delta gamma|), link by link (n-1 collision queries at most per candidate, stopping at
   the first link that touches): the distances kept (the paper's rule, checked first) are taken when
   every link clears by more than ``keep_margin``; any other candidate that clears every link by more
   than ``margin`` is taken at once; when the clear ones are closer to the walls than that, the clearest
   is taken once ``patience`` further candidates brought no clearer one (in a narrow space the arm stays
   in its middle, from where the rest of the path stays reachable); at most ``budget`` queries at this
   waypoint.

A waypoint with no such configuration ends that direction of the attempt. An attempt starts from one
waypoint (:func:`start_index`: the first, then the last, then the middle), solved by the start planner
(``Planner.plan``: its answer verified, the verification's queries counted here; where it finds none, by
the ``fallback`` reach planner when there is one, default none, e.g. ``fallback=random``, which checks the
joint box before any query; counted in ``info["fallback_starts"]``) or handed in (``propose_path(known=
...)``: a configuration another planner found there, ``info["known_starts"]``), **centred** (``centre`` rounds of a hill climb at the start waypoint: the
nearby distances of one ring around the best so far, solved by continuity, inside the joint box, the one
whose links clear the walls by the most kept, the ring halved when none is clearer: an arm in the middle
of the narrow space is the one from which the rest of the path stays reachable), and follows the path
from there forwards to the end and backwards to the first waypoint. When an attempt leaves a waypoint
unsolved, the next starts afresh (the same generator drawing on; a start waypoint no start planner solved
is passed over from then on), ``starts`` attempts at most; the
attempt that solved the longest prefix from waypoint 0 (then the most waypoints) is returned. Its
``info``: ``start_waypoint``, ``kept`` (waypoints where the distances were kept), ``searched``,
``candidates``, ``attempts``, and ``start_ms`` / ``start_queries``, what the start configurations took over
all attempts (start planner, fallback, centring; the rest of ``solve_ms`` / ``queries`` is the continuation
itself), ``fallback_starts``, ``known_starts`` and ``centre_gain`` (how much the centring raised the start's smallest link clearance, summed over attempts).
Link n is fixed by each target: its clearance is measured once per waypoint (``Problem.tip_clearance``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from gsj_core import angles_from_joints, distance_bounds, distances_from_joints, dls_ik, joint_centres
from gsj_core import solve_continuous

from ..planners import REGISTRY, make_planner
from ..planners.base import arm_clearance, clearance_floor, float_option, int_option
from ..planners.dls import inset_chain
from ..planners.options import Option
from .base import MAX_STEP_DEG, PathPlanner, PathProposal

__all__ = ["ContinuationPlanner", "make", "OPTIONS", "nearby_distances", "start_index", "NUMERICAL_INSET"]

#: how far inside the joint box (rad) the numerical predictor keeps its angles
NUMERICAL_INSET = 1e-4


def start_index(attempt: int, W: int, failed=()) -> int | None:
    """The waypoint an attempt starts from: 0, then the last, then the middle, and round again, passing
    over the waypoints in ``failed`` (where no start planner found a configuration before).

    Parameters
    ----------
    attempt : int
        0, 1, 2, ...
    W : int
        Waypoints of the path.
    failed : collection of int, optional
        Start waypoints to pass over.

    Returns
    -------
    int or None
        None when every one of the three is in ``failed``.
    """
    cycle = (0, W - 1, W // 2)
    for k in range(3):
        s = cycle[(attempt + k) % 3]
        if s not in failed:
            return s
    return None


def nearby_distances(previous, span, radius: float, rings: int, samples: int, rng: np.random.Generator) -> np.ndarray:
    """The candidate distances around ``previous``: itself first, then ring by ring outwards.

    Parameters
    ----------
    previous : numpy.ndarray
        (m,) the previous waypoint's distances (paper order).
    span : numpy.ndarray
        (m,) each distance's Eq. (11) range (upper - lower), the unit of the search.
    radius : float
        The outermost ring's radius, in units of ``span``.
    rings : int
        Rings of radii radius / 2^(rings-1), ..., radius / 2, radius.
    samples : int
        Random directions per ring (besides the 2m coordinate directions).
    rng : numpy.random.Generator

    Returns
    -------
    numpy.ndarray
        (1 + rings (samples + 2m), m); rows with a distance <= 0 are left out.
    """
    m = len(previous)
    axes = np.concatenate([np.eye(m), -np.eye(m)])
    out = [np.asarray(previous, float)[None]]
    for j in range(rings):
        r = radius / 2.0 ** (rings - 1 - j)
        u = rng.standard_normal((samples, m))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        out.append(previous + r * np.concatenate([axes, u]) * span)
    D = np.concatenate(out)
    return D[np.all(D > 0.0, axis=1)]


class _Known:
    """A start configuration handed in (``propose_path(known=...)``) where a PlanResult would be."""

    success, reason, solve_ms, queries = True, "", 0.0, 0

    def __init__(self, joints):
        self.joints = joints


class ContinuationPlanner(PathPlanner):
    """The paper's constant-distance rule with branches by continuity and a nearby search (module doc).

    Parameters
    ----------
    start : agents.planners.Planner
        The reach planner of the first waypoint.
    budget : int, default 600
        Collision queries at most per waypoint for the nearby search.
    radius : float, default 0.2
        The outermost search ring, in units of each distance's Eq. (11) range.
    rings : int, default 4
    samples : int, default 48
        Random directions per ring.
    max_step_deg : float, default MAX_STEP_DEG
        The largest joint change accepted between consecutive waypoints.
    min_clearance : float, default 0.0
        Links must clear by more than :func:`agents.planners.base.clearance_floor` of it.
    starts : int, default 9
        Attempts of the whole path from fresh start configurations (:func:`start_index`; a start waypoint
        where neither the start planner nor the fallback found a configuration is not tried again).
    rounds : int, default 4
        Refinements of the search around its best candidates (half the radius each time).
    enough : int, default 16
        Candidates inside the joint box and within the step that end the refinement.
    margin : float, default 0.1
        A candidate whose links all clear by more than this is taken at once; below it, the clear
        candidates are compared and the clearest taken once ``patience`` further candidates brought
        no clearer one (keeps the arm off the walls without giving up the order of joint change).
    keep_margin : float, default 0.02
        The clearance above which the distances kept (the paper's rule) are taken at once.
    patience : int, default 12
    fallback : agents.planners.Planner or None, optional
        The reach planner of a start waypoint the start planner does not solve (None: no fallback).
    centre : int, default 6
        Rounds of the start's centring (0: the start planner's configuration as it is).
    """

    name = "continuation"

    def __init__(self, start, budget: int = 600, radius: float = 0.2, rings: int = 4, samples: int = 48,
                 max_step_deg: float = MAX_STEP_DEG, min_clearance: float = 0.0, starts: int = 9,
                 rounds: int = 4, enough: int = 16, margin: float = 0.1, patience: int = 12, fallback=None,
                 centre: int = 6, keep_margin: float = 0.02):
        from ..planners import Planner

        if not isinstance(start, Planner):
            raise ValueError(f"start: expected an agents.planners.Planner, got {type(start).__name__}")
        if fallback is not None and not isinstance(fallback, Planner):
            raise ValueError(f"fallback: expected an agents.planners.Planner or None, got {type(fallback).__name__}")
        self.start = start
        self.fallback = fallback
        self.centre = int_option("centre", centre, minimum=0)
        self.budget = int_option("budget", budget)
        self.radius = float_option("radius", radius)
        self.rings = int_option("rings", rings)
        self.samples = int_option("samples", samples, minimum=0)
        self.max_step_deg = float_option("max_step_deg", max_step_deg)
        self.min_clearance = float_option("min_clearance", min_clearance, low=0.0, strict=False)
        self.starts = int_option("starts", starts)
        self.rounds = int_option("rounds", rounds, minimum=0)
        self.enough = int_option("enough", enough)
        self.margin = float_option("margin", margin, low=0.0, strict=False)
        self.keep_margin = float_option("keep_margin", keep_margin, low=0.0, strict=False)
        self.patience = int_option("patience", patience)

    def options(self) -> dict:
        """The settings: ``start``, ``budget``, ``radius``, ``rings``, ``samples``, ``max_step_deg``,
        ``min_clearance``, ``starts``, ``rounds``, ``enough``, ``margin``, ``keep_margin``, ``patience``,
        ``fallback``, ``centre``."""
        return {"start": self.start.describe(), "budget": self.budget, "radius": self.radius, "rings": self.rings,
                "samples": self.samples, "max_step_deg": self.max_step_deg, "min_clearance": self.min_clearance,
                "starts": self.starts, "rounds": self.rounds, "enough": self.enough, "margin": self.margin,
                "patience": self.patience, "fallback": None if self.fallback is None else self.fallback.describe(),
                "centre": self.centre, "keep_margin": self.keep_margin}

    def check_problem(self, problem) -> None:
        """The start planner's check (and the fallback's)."""
        self.start.check_problem(problem)
        if self.fallback is not None:
            self.fallback.check_problem(problem)

    def propose_path(self, problem, tips: list, rng: np.random.Generator, known: dict | None = None) -> PathProposal:
        """Attempts from up to ``starts`` start configurations (module doc).

        Parameters
        ----------
        problem, tips, rng
            As :meth:`agents.paths.base.PathPlanner.propose_path`.
        known : dict of int to numpy.ndarray, optional
            Configurations (n+1, 3) another planner already found at some waypoints, clear of the walls
            and inside the joint box (the passes of ``policy-search``): an attempt starting from such a
            waypoint centres it instead of calling the start planner there (the first attempt at that
            waypoint only; ``info["known_starts"]`` counts them).

        Returns
        -------
        PathProposal
        """
        known = dict(known or {})
        W = len(tips)
        best, best_key = None, None
        tried, start_ms, start_q, fell, gain, used = 0, 0.0, 0, 0, 0.0, 0
        failed = set()
        for a in range(self.starts):
            s = start_index(a, W, failed)
            if s is None:
                break
            tried += 1
            joints, reasons, stats = self._attempt(problem, tips, rng, s, known.pop(s, None))
            used += stats["known_start"]
            if joints[s] is None:
                failed.add(s)
            start_ms += stats["start_ms"]
            start_q += stats["start_queries"]
            fell += stats["fallback_start"]
            gain += stats["centre_gain"]
            done = [j is not None for j in joints]
            key = (int(np.argmin(done)) if not all(done) else W, sum(done))
            if best is None or key > best_key:
                best, best_key = (joints, reasons, stats), key
            if all(done):
                break
        joints, reasons, stats = best
        info = {k: v for k, v in stats.items() if k not in ("fallback_start", "centre_gain", "known_start")}
        return PathProposal(joints, reasons, dict(info, attempts=tried, start_ms=start_ms, start_queries=start_q,
                                                  fallback_starts=fell, centre_gain=gain, known_starts=used))

    # ------------------------------------------------------------------ one attempt
    def _attempt(self, problem, tips, rng, s, J_known=None):
        """From a start configuration at waypoint ``s`` (``J_known``, or the start planner's) forwards to
        the end, then backwards to 0."""
        W = len(tips)
        chain = problem.chain
        joints = [None] * W
        reasons = ["not attempted (a waypoint between it and the start failed)"] * W
        stats = {"start_waypoint": s, "kept": 0, "searched": 0, "candidates": 0, "fallback_start": 0,
                 "centre_gain": 0.0, "known_start": int(J_known is not None)}
        problem.use_tip(tips[s])
        if J_known is not None:
            res = _Known(np.asarray(J_known, float))
        else:
            res = self.start.plan(problem, seed=rng)
        stats["start_ms"], stats["start_queries"] = res.solve_ms, res.queries
        if not res.success and self.fallback is not None:
            why = f"start ({self.start.name}): {res.reason or 'no solution'}"
            res = self.fallback.plan(problem, seed=rng)
            stats["start_ms"] += res.solve_ms
            stats["start_queries"] += res.queries
            stats["fallback_start"] = int(res.success)
            if not res.success:
                reasons[s] = f"{why}; fallback ({self.fallback.name}): {res.reason or 'no solution'}"
                return joints, reasons, stats
        if not res.success:
            reasons[s] = f"start ({self.start.name}): {res.reason or 'no solution'}"
            return joints, reasons, stats
        b = distance_bounds(chain)
        span = np.maximum(b.upper - b.lower, 1e-9)
        floor = clearance_floor(self.min_clearance)
        c_q, c_t = problem.query_count, time.perf_counter()
        J0, stats["centre_gain"] = self.centred(problem, tips[s], np.asarray(res.joints, float), span, floor, rng)
        stats["start_queries"] += problem.query_count - c_q
        stats["start_ms"] += (time.perf_counter() - c_t) * 1e3
        joints[s], reasons[s] = J0, ""
        d0 = distances_from_joints(chain, J0)[0]
        q0 = np.concatenate(angles_from_joints(chain, J0))
        for steps in (range(s + 1, W), range(s - 1, -1, -1)):
            J, d, q, d_before = J0, d0, q0, None
            for t in steps:
                problem.use_tip(tips[t])
                found = self._waypoint(problem, tips[t], J, d, q, d_before, span, floor, rng, stats)
                if isinstance(found, str):
                    reasons[t] = found
                    break
                d_before = d
                J, d, q = found
                joints[t], reasons[t] = J, ""
        return joints, reasons, stats

    def centred(self, problem, tip, J0, span, floor, rng):
        """A start configuration moved towards the middle of the narrow space (module doc): ``centre``
        rounds of one ring of nearby distances (Eq. 10-11 ranges) around the best so far, solved at the
        same target with every root of Eq. (9) nearest it (Eq. 4, 7-9), inside the joint box (Eq. 17-19),
        the one whose links 1 .. n-1 clear the walls by the most kept; the ring is halved when none is
        clearer.

        Parameters
        ----------
        problem : gsj_env.Problem
            With ``tip`` current.
        tip : gsj_env.problem.Tip
        J0 : numpy.ndarray
            (n+1, 3) a solution of ``tip`` (the start planner's).
        span : numpy.ndarray
            (2n-5,) each distance's Eq. (11) range, the unit of the ring's radius (``radius``).
        floor : float
            Clearances at or below it count as touching (:func:`agents.planners.base.clearance_floor`).
        rng : numpy.random.Generator

        Returns
        -------
        tuple of (numpy.ndarray, float)
            The configuration and how much its smallest link clearance exceeds J0's (>= 0; 0.0 when
            ``centre`` is 0). Every clearance measured is a counted query.
        """
        if not self.centre:
            return J0, 0.0
        chain = problem.chain
        best = J0
        c0 = c_best = arm_clearance(problem, J0.tolist(), floor)
        r = self.radius
        for _ in range(self.centre):
            d = distances_from_joints(chain, best)[0]
            q = np.concatenate(angles_from_joints(chain, best))
            D = nearby_distances(d, span, r, 1, self.samples // 3, rng)[1:]
            full, _, ok, _, excess = self._candidates(chain, tip, best, q, D)
            improved = False
            for k in np.flatnonzero(ok & (excess <= 0.0)).tolist():
                c = arm_clearance(problem, full[k].tolist(), floor)
                if c > c_best:
                    best, c_best, improved = full[k], c, True
            if not improved:
                r /= 2.0
        return best, float(c_best - c0)

    def _candidates(self, chain, tip, J_prev, q_prev, D):
        """Distances D (K, 2n-5) solved at ``tip`` by continuity: joints, angles, exists, joint step (deg) and
        how far outside the joint box (deg)."""
        sol = solve_continuous(chain, tip.pose, D, J_prev)                  # Eq. (4), (7)-(9)
        ok = sol.feasible
        full = np.where(ok[:, None, None], sol.joints, J_prev[None])
        beta, gamma = angles_from_joints(chain, full)                         # Eq. (17)-(19), (6)
        q = np.concatenate([beta, gamma], axis=1)
        step = np.degrees(np.abs((q - q_prev + math.pi) % (2 * math.pi) - math.pi).max(axis=1))
        lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
        hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
        excess = np.degrees(np.maximum(np.maximum(q - hi, lo - q), 0.0).max(axis=1))
        return full, q, ok, step, excess

    @staticmethod
    def _projection(problem, J_prev):
        """The previous configuration carried to the current target through the admissible placements:
        section by section (i = n-2 .. 1) the action whose direction points at the previous O_i
        (``Problem.action_for``), placed (``Problem.place``, clipped into [-1, 1]: inside the Eq. 10-11
        intervals, so the spheres always meet). Its distances, or None at a dead end."""
        J = problem.start()
        for i in problem.sections:
            a, _ = problem.action_for(i, J, J_prev[i])
            pl = problem.place(i, J, a)
            if not pl.ok:
                return None
            J = problem.with_joint(J, i, pl.joint)
        return distances_from_joints(problem.chain, J)[0]

    @staticmethod
    def _numerical(chain, tip, q_prev):
        """The configuration nearest the previous one that meets the current target inside the joint box,
        by damped least squares from the previous angles (gsj_core.dls_ik, compiled, on the box shrunk by
        NUMERICAL_INSET, so that the closed form's re-solve of its distances stays inside the true box;
        the seed clipped into that box): its distances, or None when it does not converge."""
        inner = inset_chain(chain, NUMERICAL_INSET)
        lo = np.concatenate([inner.beta_lo, inner.gamma_lo])
        hi = np.concatenate([inner.beta_hi, inner.gamma_hi])
        res = dls_ik(inner, tip.pose, q0=np.clip(q_prev, lo, hi), iters=100, tol=1e-7, max_step=0.05, compiled=True)
        if not bool(res.success):
            return None
        return distances_from_joints(chain, joint_centres(chain, res.beta, res.gamma))[0]

    def _search(self, problem, tip, J_prev, d_prev, q_prev, d_before, span, rng):
        """The candidates of one waypoint: rings around the kept distances, around their linear
        prediction d + (d - d_before) when there is a previous step, and around the previous configuration
        carried into the admissible placements (:meth:`_projection`); then ``rounds`` refinements around
        the best few (smallest joint step, the joint box first) at half the radius each time, stopping
        once ``enough`` candidates lie inside the box within ``max_step_deg``."""
        chain = problem.chain
        centres = [d_prev] if d_before is None else [d_prev, 2.0 * d_prev - d_before]
        for extra in (self._projection(problem, J_prev), self._numerical(chain, tip, q_prev)):
            if extra is not None:
                centres.append(extra)
        D = np.concatenate([nearby_distances(c, span, self.radius, self.rings, self.samples, rng) for c in centres])
        full, q, ok, step, excess = self._candidates(chain, tip, J_prev, q_prev, D)
        parts = [(D, full, q, ok, step, excess)]
        r = self.radius
        for _ in range(self.rounds):
            good = ok & (excess <= 0.0) & (step <= self.max_step_deg)
            if int(good.sum()) >= self.enough:
                break
            D_all = np.concatenate([p[0] for p in parts])
            score = np.concatenate([np.where(p[3], p[4] + 10.0 * p[5], np.inf) for p in parts])
            elite = np.argsort(score, kind="stable")[:4]
            elite = elite[np.isfinite(score[elite])]
            if not len(elite):
                break
            r /= 2.0
            Dn = np.concatenate([nearby_distances(D_all[e], span, r, 2, self.samples // 2, rng)[1:] for e in elite])
            if not len(Dn):
                break
            res = self._candidates(chain, tip, J_prev, q_prev, Dn)
            parts.append((Dn,) + res)
            full, q, ok, step, excess = (np.concatenate([p[k] for p in parts]) for k in range(1, 6))
        D = np.concatenate([p[0] for p in parts])
        return D, full, q, ok, step, excess

    def _waypoint(self, problem, tip, J_prev, d_prev, q_prev, d_before, span, floor, rng, stats):
        """The next configuration (J, distances, angles) or why there is none (str)."""
        chain = problem.chain
        n = chain.n
        q0 = problem.query_count
        if problem.tip_clearance <= floor:
            return f"link {n} (fixed by the target) touches a wall (clearance {problem.tip_clearance:.3g})"
        D, full, q, ok, step, excess = self._search(problem, tip, J_prev, d_prev, q_prev, d_before, span, rng)
        within = ok & (excess <= 0.0)
        good = within & (step <= self.max_step_deg)
        idx = np.flatnonzero(good)
        order = idx[np.argsort(step[idx], kind="stable")]
        if good[0]:                                     # the paper's rule first: the distances kept
            order = np.r_[0, order[order != 0]]
        stats["candidates"] += len(D)
        tried = 0
        best, best_c, since = None, -math.inf, 0
        for k in order.tolist():
            if problem.query_count - q0 + n - 1 > self.budget or (best is not None and since >= self.patience):
                break
            tried += 1
            since += 1
            c_min = arm_clearance(problem, full[k].tolist(), floor)
            if c_min <= floor:
                continue
            if c_min > best_c:
                best, best_c, since = k, c_min, 0
            if c_min > (self.keep_margin if k == 0 else self.margin):
                break
        if best is not None:
            stats["kept" if best == 0 else "searched"] += 1
            return full[best], D[best], q[best]
        return (f"no nearby distances keep the arm clear of the walls, inside the joint box and within "
                f"{self.max_step_deg:g} deg of the previous waypoint ({len(D)} candidates, {int(ok.sum())} exist, "
                f"{int(within.sum())} inside the box, {len(order)} within the step, {tried} checked, "
                f"{problem.query_count - q0} queries)")


def make(start: str = "dls", start_budget: int | None = None, budget: int = 600, radius: float = 0.2,
         rings: int = 4, samples: int = 48, max_step_deg: float = MAX_STEP_DEG, min_clearance: float = 0.0,
         starts: int = 9, rounds: int = 4, enough: int = 16, margin: float = 0.1, patience: int = 12,
         fallback: str = "none", fallback_budget: int | None = 3000, centre: int = 6,
         keep_margin: float = 0.02) -> ContinuationPlanner:
    """Registry factory of ``continuation`` (``continuation:budget=300:starts=1``).

    Parameters
    ----------
    start : str, default "dls"
        The reach planner of the first waypoint (:data:`agents.planners.REGISTRY`).
    start_budget : int, optional
        Its ``budget``.
    budget, radius, rings, samples, max_step_deg, min_clearance, starts, rounds, enough, margin, patience, centre,
    keep_margin
        As :class:`ContinuationPlanner`.
    fallback : str, default "none"
        The reach planner of a start waypoint the start planner does not solve, or "none".
    fallback_budget : int, optional, default 3000
        Its ``budget`` (None: the planner's own default).

    Returns
    -------
    ContinuationPlanner
    """
    extra = {} if start_budget is None else {"budget": start_budget}
    fb = None
    if fallback != "none":
        fb = make_planner(fallback, **({} if fallback_budget is None else {"budget": fallback_budget}))
    return ContinuationPlanner(make_planner(start, **extra), budget=budget, radius=radius, rings=rings,
                               samples=samples, max_step_deg=max_step_deg, min_clearance=min_clearance,
                               starts=starts, rounds=rounds, enough=enough, margin=margin, patience=patience,
                               fallback=fb, centre=centre, keep_margin=keep_margin)


#: the options of :func:`make`, checked by :func:`agents.paths.make_path_planner`
OPTIONS = {"start": Option("choice", choices=tuple(REGISTRY)), "start_budget": Option("int", low=1, none_ok=True),
           "budget": Option("int", low=1), "radius": Option("float", low=0.0, strict=True),
           "rings": Option("int", low=1), "samples": Option("int", low=0), "max_step_deg": Option("float", low=0.0, strict=True),
           "min_clearance": Option("float", low=0.0), "starts": Option("int", low=1), "rounds": Option("int", low=0),
           "enough": Option("int", low=1), "margin": Option("float", low=0.0), "patience": Option("int", low=1),
           "fallback": Option("choice", choices=tuple(REGISTRY) + ("none",)),
           "fallback_budget": Option("int", low=1, none_ok=True), "centre": Option("int", low=0),
           "keep_margin": Option("float", low=0.0)}
