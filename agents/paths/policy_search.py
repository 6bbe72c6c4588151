"""``policy-search`` (paths): the path policy proposes, a search by joint change repairs the waypoints
where its proposal fails.

Waypoint t = 0 .. W-1 (the previous waypoint is the last one accepted):

1. **Policy first.** The deterministic policy's action (as the ``policy`` path method) is placed
   (:func:`gsj_env.pathobs.place_waypoint`); if the configuration is inside the joint box (no query),
   moves no joint by more than ``max_step_deg`` from the previous waypoint (no query) and every link
   is clear (``Problem.segment_clearance``, counted; link n once per waypoint, the others in the order
   they were placed, stopping at the first that touches), it is accepted.
2. **Search.** Otherwise up to ``rounds`` rounds of candidates, two kinds: actions (the previous
   waypoint's own action: for a smooth path the admissible intervals move little, so the same action
   moves the joints little; then ``samples * 2^(r-1)`` draws in round r from Gaussians around the
   policy's action and the previous action, standard deviation ``max(exp(log_std) * spread * r,
   min_std)``, clipped to [-1, 1]) and, from the second waypoint on, distances (the previous
   waypoint's distances, then as many draws around them, standard deviation ``radius * r`` of each
   distance's Eq. (11) range), solved by the closed form with every root nearest the previous joint
   (:func:`gsj_core.solve_continuous`, Eq. 4, 7-9). Every candidate is placed and measured without a
   query (dead ends and configurations outside the joint box dropped); the rest are checked for
   collisions in order of their largest joint change from the previous waypoint (at the first
   waypoint: of their distance from the policy's action), those within ``max_step_deg`` first. The
   first clear one is accepted; a clear one beyond ``max_step_deg`` only when none within it is clear
   (the waypoint is then solved, the path not followed smoothly). ``budget`` collision queries per
   waypoint at most for the search.
3. **Restart.** When the search finds nothing, the reach planner ``start`` (default ``dls``, damped
   least squares from random seeds in the joint box, :mod:`agents.planners.dls`: the first waypoint of
   a hard insertion path bends every joint close to its limit, where the sampling planners rarely land
   inside the box) solves the waypoint on its own (its queries counted; continuity is then lost at
   that waypoint); ``start=none`` leaves the waypoint with the policy's own proposal for the
   verification to judge, with the reason.
4. **Backwards** (``reverse=True``; off by default). When the forward pass leaves a waypoint beyond
   ``max_step_deg``, unsolved or restarted after the first, the path is followed again from its last
   waypoint to its first and the better pass is kept.
5. **Repair.** With a ``repair`` planner, a pass stops at the first waypoint after its first that the
   search cannot reach within ``max_step_deg`` (no restart there: a restarted waypoint is never a smooth
   step), and at any waypoint that neither the search nor the restart solves (``info["stopped"]``
   counts such passes): the repair is then the only way the path can still be followed, so no later
   waypoint is restarted. When the kept pass still leaves a waypoint beyond ``max_step_deg`` or
   unsolved, the ``repair`` path planner (default :mod:`agents.paths.continuation`, its own attempts
   from fresh, centred start configurations) follows the path, and its configurations replace the
   pass's when it finds one for every waypoint; ``info["repaired"]`` says so (``repair=none``: no
   repair). The configurations the passes accepted at their first waypoints (waypoint 0, and the last
   one for a backward pass) are handed to the repair as known starts (its first attempt there centres
   them instead of solving the waypoint again; ``info["known_starts"]``).

The defaults ``samples=32``, ``radius=0.03``, ``accept_deg=2.5`` were chosen on the 50 ``validation``
paths, ``start=dls`` and ``reverse=False`` on the 50 ``validation-hard`` paths (where the backward pass
cost more than the repair it sometimes saved; on ``validation`` both follow every path), never on a
held-out suite (docs/training.md, "The path policy"; docs/planners.md). Every random
number comes from the planner's ``rng``: same seed, same answer.
"""

from __future__ import annotations

import math

import numpy as np

from gsj_core import angles_from_joints, solve_continuous
from gsj_env import LIMIT_TOL, Problem
from gsj_env.pathobs import place_waypoint, previous_of
from gsj_env.sim import COLLISION_TOL

from ..planners import REGISTRY, make_planner
from ..planners.base import Planner, arm_clearance, float_option, int_option
from ..planners.options import Option, bool_option
from . import continuation
from .base import MAX_STEP_DEG, PathProposal
from .policy import LearnedPath, _within, joint_angles

__all__ = ["PathPolicySearchPlanner", "make", "OPTIONS"]


class PathPolicySearchPlanner(LearnedPath):
    """The path policy with a search by joint change where it fails (module doc).

    Parameters
    ----------
    model : str or os.PathLike, optional
        As :class:`agents.paths.policy.LearnedPath`.
    samples : int, default 32
        Draws of the first search round (doubled each further round).
    rounds : int, default 3
        Search rounds at most per waypoint.
    spread : float, default 1.0
        Factor on the policy's standard deviation.
    min_std : float, default 0.05
        Smallest standard deviation of the draws.
    budget : int, default 400
        Collision queries per waypoint at most.
    max_step_deg : float, default agents.paths.base.MAX_STEP_DEG
        The joint step (deg) a candidate may have to be accepted first.
    radius : float, default 0.03
        Standard deviation of the distance draws of round 1, as a fraction of each distance's range.
    start : agents.planners.Planner or None, optional
        The reach planner of the restart (None: no restart).
    accept_deg : float, default 2.5
        The policy's own proposal is accepted without a search only when no joint moves more than this
        (deg); otherwise the search looks for a smaller step (the proposal among its candidates' peers).
    reverse : bool, default False
        When the forward pass leaves a waypoint beyond ``max_step_deg``, unsolved, or restarted after
        the first, follow the path again from its last waypoint backwards and keep the better pass
        (before the repair).
    repair : agents.paths.continuation.ContinuationPlanner or None, optional
        The path planner that follows the path when the kept pass leaves a waypoint beyond
        ``max_step_deg`` or unsolved (None: no repair); the configurations the passes accepted at their
        first waypoints are its known starts there (``known``).

    Raises
    ------
    ValueError
        For a bad option value.
    FileNotFoundError
        When the model file does not exist.
    """

    name = "policy-search"
    stochastic = True

    def __init__(self, model=None, samples: int = 32, rounds: int = 3, spread: float = 1.0, min_std: float = 0.05,
                 budget: int = 400, max_step_deg: float = MAX_STEP_DEG, radius: float = 0.03, start: Planner | None = None,
                 accept_deg: float = 2.5, reverse: bool = False, repair: continuation.ContinuationPlanner | None = None):
        super().__init__(model)
        if repair is not None and not isinstance(repair, continuation.ContinuationPlanner):
            raise ValueError(f"repair: expected an agents.paths.continuation.ContinuationPlanner or None, got "
                             f"{type(repair).__name__}")
        self.repair = repair
        self.accept_deg = float_option("accept_deg", accept_deg, 0.0, strict=False)
        self.reverse = bool_option("reverse", reverse)
        self.samples = int_option("samples", samples)
        self.rounds = int_option("rounds", rounds, minimum=0)
        self.spread = float_option("spread", spread, 0.0, strict=False)
        self.min_std = float_option("min_std", min_std, 0.0, strict=False)
        self.budget = int_option("budget", budget)
        self.max_step_deg = float_option("max_step_deg", max_step_deg)
        self.radius = float_option("radius", radius, 0.0, strict=False)
        if start is not None and not isinstance(start, Planner):
            raise ValueError(f"start: expected an agents.planners.Planner or None, got {type(start).__name__}")
        self.start = start

    def options(self) -> dict:
        """The planner's settings (every constructor option, the model's path)."""
        return {"model": self.model_path, "samples": self.samples, "rounds": self.rounds, "spread": self.spread,
                "min_std": self.min_std, "budget": self.budget, "max_step_deg": self.max_step_deg,
                "radius": self.radius, "start": None if self.start is None else self.start.describe(),
                "accept_deg": self.accept_deg, "reverse": self.reverse,
                "repair": None if self.repair is None else self.repair.describe()}

    def check_problem(self, problem: Problem) -> None:
        """The model's checks (:meth:`agents.paths.policy.LearnedPath.check_problem`) and the restart
        planner's.

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        super().check_problem(problem)
        if self.start is not None:
            self.start.check_problem(problem)
        if self.repair is not None:
            self.repair.check_problem(problem)

    def propose_path(self, problem: Problem, tips: list, rng: np.random.Generator) -> PathProposal:
        """One configuration per waypoint (module doc).

        Parameters
        ----------
        problem : gsj_env.Problem
        tips : list of gsj_env.problem.Tip
        rng : numpy.random.Generator

        Returns
        -------
        PathProposal
            ``info``: ``searched`` (waypoints where the policy's proposal was not accepted),
            ``candidates`` (placed by the search), ``beyond_step`` (accepted beyond ``max_step_deg``),
            ``exhausted`` (waypoints where the search found nothing), ``restarts`` (waypoints solved by
            ``start``), summed over both passes when the path was also followed backwards, then
            ``reversed`` (the backward pass was kept), ``stopped`` (passes ended early for the repair)
            and, when the repair ran, ``repaired`` (its configurations were kept) and ``known_starts``
            (its attempts that started from a pass's configuration).
        """
        fwd, first = self._pass(problem, tips, rng)
        known = {} if first is None else {0: first}
        if not self.reverse or self._good(fwd):
            best, info = fwd, dict(fwd.info)
        else:
            back, last = self._pass(problem, tips[::-1], rng)
            if last is not None:
                known[len(tips) - 1] = last
            back = PathProposal(back.joints[::-1], back.reasons[::-1], back.info)
            best = back if self._score(back) > self._score(fwd) else fwd
            info = {k: fwd.info[k] + back.info[k] for k in fwd.info}
            info["reversed"] = best is back
        if self.repair is None or self._score(best)[0]:
            return PathProposal(best.joints, best.reasons, info)
        fix = self.repair.propose_path(problem, tips, rng, known=known)
        info["repaired"] = all(j is not None for j in fix.joints)
        info["known_starts"] = fix.info["known_starts"]
        return PathProposal(fix.joints, fix.reasons, info) if info["repaired"] else PathProposal(best.joints,
                                                                                                 best.reasons, info)

    def _good(self, prop) -> bool:
        return prop.info["beyond_step"] == 0 and prop.info["exhausted"] == 0 and prop.info["restarts"] <= 1

    def _score(self, prop):
        """(no waypoint beyond the step or unsolved, fewer such waypoints, fewer restarts) of a pass."""
        bad = prop.info["beyond_step"] + prop.info["exhausted"]
        return (bad == 0, -bad, -prop.info["restarts"])

    def _pass(self, problem: Problem, tips: list, rng: np.random.Generator) -> tuple:
        """One pass along ``tips`` in their order (module doc, steps 1-3): its PathProposal and the
        configuration it accepted at its first waypoint (clear, inside the joint box; None when none)."""
        pol = self.policy
        consts = problem.consts
        std = np.exp(pol.log_std)
        prev = prev2 = prev_q = prev_a = None
        joints, reasons = [], []
        first = None
        stats = {"searched": 0, "candidates": 0, "beyond_step": 0, "restarts": 0, "exhausted": 0, "stopped": 0}
        for t, tip in enumerate(tips):
            problem.use_tip(tip)
            a0 = pol.act(self.observe(problem, tips, t, prev))
            prev_rows = None if prev is None else prev.rows
            spent0 = problem.query_count
            if problem.tip_clearance <= COLLISION_TOL:
                rows, dead = place_waypoint(consts, tip, a0.tolist(), prev_rows)
                joints.append(None if dead else np.array(rows))
                reasons.append("link n (fixed by the target) touches a wall")
                continue
            got = self._measure(problem, place_waypoint(consts, tip, a0.tolist(), prev_rows), prev_q, 0.0, a0)
            if (got is None or got[0] > self.accept_deg
                    or not arm_clearance(problem, got[3], COLLISION_TOL) > COLLISION_TOL):
                stats["searched"] += 1
                pred = None if prev2 is None else 2.0 * np.asarray(prev.distances) - np.asarray(prev2.distances)
                got, placed = self._search(problem, tip, a0, prev, prev_a, prev_q, std, rng, spent0, pred)
                stats["candidates"] += placed
            if self.repair is not None and prev_q is not None and (got is None or got[0] > self.max_step_deg):
                stats["exhausted"] += 1
                stats["stopped"] += 1
                joints.extend([None] * (len(tips) - t))
                reasons.append(f"no clear candidate within {self.max_step_deg:g} deg of the previous waypoint in "
                               f"{self.budget} queries (the pass stops here; the repair follows the path)")
                reasons.extend(["not attempted (the pass stopped before it)"] * (len(tips) - t - 1))
                break
            if got is None and self.start is not None:
                res = self.start.plan(problem, seed=rng)
                if res.success:
                    stats["restarts"] += 1
                    got = self._measure(problem, (res.joints.tolist(), 0), prev_q, 0.0, None)
            if got is None and self.repair is not None:
                stats["exhausted"] += 1
                stats["stopped"] += 1
                joints.extend([None] * (len(tips) - t))
                reasons.append(f"no clear candidate within {self.budget} queries"
                               + ("" if self.start is None else f", nor from {self.start.name}")
                               + " (the pass stops here; the repair follows the path)")
                reasons.extend(["not attempted (the pass stopped before it)"] * (len(tips) - t - 1))
                break
            if got is None:
                stats["exhausted"] += 1
                rows, dead = place_waypoint(consts, tip, a0.tolist(), prev_rows)
                joints.append(None if dead else np.array(rows))
                reasons.append(f"no clear candidate within {self.budget} queries"
                               + ("" if self.start is None else f", nor from {self.start.name}"))
                continue
            step, _, a, rows, q = got
            if q is None:                   # a distance candidate (its angles were measured in a batch)
                q = joint_angles(problem, rows)[0]
            if prev_q is not None and step > self.max_step_deg:
                stats["beyond_step"] += 1
            joints.append(np.array(rows))
            reasons.append("")
            if t == 0:
                first = joints[0]
            restarted = prev_q is not None and step > self.max_step_deg
            prev, prev2, prev_q = previous_of(rows), (None if restarted else prev), q
            prev_a = a if a is not None else prev_a
        return PathProposal(joints, reasons, stats), first

    # ------------------------------------------------------------------ the parts
    def _measure(self, problem, placed, prev_q, tie, action):
        """(step deg, tie-break, action, rows, angles) of a placed configuration, or None for a dead end
        or one outside the joint box (no query)."""
        rows, dead = placed
        if dead:
            return None
        q, excess = joint_angles(problem, rows)
        if not _within(excess):
            return None
        if prev_q is None:
            return (0.0, tie, action, rows, q)
        d = (q - prev_q + math.pi) % (2.0 * math.pi) - math.pi
        return (math.degrees(float(np.abs(d).max())), tie, action, rows, q)

    def _candidates(self, problem, tip, r, a0, prev, prev_a, prev_q, std, rng, pred=None):
        """Round ``r``'s candidates, measured (module doc): actions, and distances from the second waypoint on."""
        consts = problem.consts
        prev_rows = None if prev is None else prev.rows
        k = self.samples * 2 ** (r - 1)
        sd = np.maximum(std * self.spread * r, self.min_std)
        centres = [a0] if prev_a is None else [a0, prev_a]
        acts = [prev_a] if (r == 1 and prev_a is not None) else []
        for c in centres:
            acts.extend(np.clip(c[None] + rng.standard_normal((max(1, k // len(centres)), len(c))) * sd[None], -1.0, 1.0))
        out = []
        for a in acts:
            got = self._measure(problem, place_waypoint(consts, tip, a.tolist(), prev_rows), prev_q,
                                float(np.abs(a - a0).max()), a)
            if got is not None:
                out.append(got)
        m = 0
        if prev is not None:
            lo, hi = consts.bounds.lower, consts.bounds.upper
            d0 = np.asarray(prev.distances, float)
            D = d0[None] + rng.standard_normal((k, d0.size)) * (self.radius * r * (hi - lo))[None]
            if r == 1:
                D = np.vstack([d0[None]] + ([] if pred is None else [pred[None]]) + [D])
            D, steps, J = self._solve_distances(problem, tip, D, prev, prev_q)
            m += len(D)
            if np.isfinite(steps).any():        # refinement: draws around the smallest step, a third as wide
                best = D[int(np.nanargmin(steps))]
                D2 = best[None] + rng.standard_normal((k, d0.size)) * (self.radius * r / 3.0 * (hi - lo))[None]
                D2, steps2, J2 = self._solve_distances(problem, tip, D2, prev, prev_q)
                m += len(D2)
                steps, J = np.concatenate([steps, steps2]), np.concatenate([J, J2])
            for j in np.argsort(steps)[: 4 * self.samples]:
                if not np.isfinite(steps[j]):
                    break
                out.append((float(steps[j]), 0.0, None, [tuple(x) for x in J[j].tolist()], None))
        out.sort(key=lambda c: (c[0] > self.max_step_deg, c[0], c[1]))
        return out, len(acts) + m

    def _solve_distances(self, problem, tip, D, prev, prev_q):
        """Distances (K, 2n-5) clipped to their Eq. (11) ranges, solved with every root nearest the
        previous joints (gsj_core.solve_continuous), batched: (D, steps deg (K,), joints (K, n+1, 3));
        the step is inf for an infeasible candidate or one outside the joint box."""
        c = problem.consts
        D = np.clip(D, np.maximum(c.bounds.lower, 1e-6), c.bounds.upper)
        sol = solve_continuous(problem.chain, tip.pose, D, np.asarray(prev.rows, float))
        steps = np.full(len(D), np.inf)
        ok = np.flatnonzero(sol.feasible)
        if ok.size:
            beta, gamma = angles_from_joints(problem.chain, sol.joints[ok])
            q = np.concatenate([beta, gamma], axis=-1)
            lo = np.concatenate([c.beta_lo, c.gamma_lo])
            hi = np.concatenate([c.beta_hi, c.gamma_hi])
            inside = np.all((q <= hi + LIMIT_TOL) & (q >= lo - LIMIT_TOL), axis=-1)
            d = (q - prev_q[None] + math.pi) % (2.0 * math.pi) - math.pi
            steps[ok] = np.where(inside, np.degrees(np.abs(d).max(axis=-1)), np.inf)
        return D, steps, sol.joints

    def _search(self, problem, tip, a0, prev, prev_a, prev_q, std, rng, spent0, pred=None):
        """The search rounds (module doc): the first clear candidate within the step (or, after every
        round, the clear one with the smallest step beyond it; or None) and how many were placed."""
        placed = 0
        beyond = []
        for r in range(1, self.rounds + 1):
            ranked, m = self._candidates(problem, tip, r, a0, prev, prev_a, prev_q, std, rng, pred)
            placed += m
            for cand in ranked:
                if cand[0] > self.max_step_deg:
                    beyond.append(cand)
                    continue
                if problem.query_count - spent0 + problem.n - 1 > self.budget:
                    return None, placed
                if arm_clearance(problem, cand[3], COLLISION_TOL) > COLLISION_TOL:
                    return cand, placed
        beyond.sort(key=lambda c: (c[0], c[1]))
        for cand in beyond:
            if problem.query_count - spent0 + problem.n - 1 > self.budget:
                break
            if arm_clearance(problem, cand[3], COLLISION_TOL) > COLLISION_TOL:
                return cand, placed
        return None, placed


def make(model=None, samples: int = 32, rounds: int = 3, spread: float = 1.0, min_std: float = 0.05,
         budget: int = 400, max_step_deg: float = MAX_STEP_DEG, radius: float = 0.03,
         start: str = "dls", accept_deg: float = 2.5, reverse: bool = False,
         repair: str = "continuation") -> PathPolicySearchPlanner:
    """Registry factory of the ``policy-search`` path method (``policy-search:budget=200:start=none``).

    Parameters
    ----------
    model : str, optional
    samples, rounds : int
    spread, min_std : float
    budget : int
    max_step_deg, radius : float
        As :class:`PathPolicySearchPlanner`.
    start : str, default "policy-search"
        The reach planner of the restart (:data:`agents.planners.REGISTRY`), or "none".
    accept_deg : float, default 2.5
    reverse : bool, default False
        As :class:`PathPolicySearchPlanner`.
    repair : str, default "continuation"
        The repair path planner (:mod:`agents.paths.continuation` with its defaults), or "none".

    Returns
    -------
    PathPolicySearchPlanner
    """
    return PathPolicySearchPlanner(model, samples, rounds, spread, min_std, budget, max_step_deg, radius,
                                   None if start == "none" else make_planner(start), accept_deg, reverse,
                                   None if repair == "none" else continuation.make())


#: the options of :func:`make` (:mod:`agents.planners.options`)
OPTIONS = {"model": Option("path", none_ok=True), "samples": Option("int", low=1), "rounds": Option("int", low=0),
           "spread": Option("float", low=0.0), "min_std": Option("float", low=0.0), "budget": Option("int", low=1),
           "max_step_deg": Option("float", low=0.0, strict=True), "radius": Option("float", low=0.0),
           "start": Option("choice", choices=tuple(REGISTRY) + ("none",)), "accept_deg": Option("float", low=0.0),
           "reverse": Option("bool"), "repair": Option("choice", choices=("continuation", "none"))}
