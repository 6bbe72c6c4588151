"""``policy-search``: the learned policy proposes, a small beam keeps the best partial arms.

1. **Policy first.** The deterministic policy's arm (as ``policy``), each link checked as it is placed
   (n-1 queries for n = 5: the tip link's clearance is known) and the joint box (checked before the last
   section's queries: an arm outside it gets none). If it is a solution it is returned: most targets
   cost that much. These checks and the repair's need only whether a link
   collides, and use the Sim's cheaper collision test (``Problem.links_collide``: the same answer).
   **Repair.** If that arm failed only at the last section (links 1-2 touch a wall, or the complete arm
   is outside the joint box), its earlier placements are kept and the last action is replaced:
   ``repair`` bends spread over the admissible interval of section 1, on both branches, are placed
   (its circle is one-dimensional: the bend fixes the point), those outside the joint box are dropped
   (no query) and the rest are checked in order of closeness to the policy's bend (its branch first),
   :data:`REPAIR_BATCH` at a time (2 queries each), the first collision-free one (clearance above gsj_env's
   ``COLLISION_TOL``, as the verification demands) being the answer. ``repair=0``
   turns this off.
   **Detours.** If that arm collided at an earlier section (i > 1), the joint of that section is chosen
   again near the policy's action: its flipped branch and ``detour_draws`` draws from the policy's
   Gaussian about it (as the beam draws, below) are placed and their links checked in one batch, the
   clearest collision-free one whose next section can be placed is kept, and the policy's arm goes on
   from there (checked as before; a detour ending at the last section gets the repair), up to ``detours``
   times. The detours draw from a generator spawned from the planner's ``rng`` (``Generator.spawn``), so
   the beam after a failed detour draws the same numbers as without detours: a detour can only add
   solved targets (it moves a target's answer only where it found one). ``detours=0`` turns it off.
2. **Beam.** Otherwise, sections i = n-2 .. 1 are placed breadth-first. Every partial arm of the beam
   (``beam`` of them, starting from the empty one) is observed (rays only, no collision query), and the
   policy proposes ``samples + 1`` actions: its mean and draws from its own Gaussian (standard deviation
   ``exp(log_std) * spread``, at least ``min_std``), plus the mean with the branch flipped. Every partial
   arm's intervals, observations and candidates are computed in one compiled call each
   (``ChainConstants.intervals_many``, ``Observer.many``, ``gsj_env.geometry_batch.place_rows``: the
   numbers of the one-by-one calls) and the link(s) each candidate fixes are checked in one batch
   (1 query, 2 for section 1). Colliding candidates are dropped; the rest are ranked by
       score = min(clearance so far, cap)  -  limit_weight * bend excess  +  value_weight * V(s)
   where the *bend excess* is the look-ahead on the joint limits: the part of every bend placed so far
   beyond the cone inscribed in the joint box (a bend within it is inside the box whatever the roll;
   beyond it the box can only be checked once the arm is complete), and V(s) is the critic's value of
   the arm's state (the learned estimate of what remains; a cheap tie-breaker in wide tunnels where
   every clearance reaches the cap). The ``beam`` best survive.
   Children whose next section has no admissible placement (a dead end ahead: pure geometry, no query)
   are dropped.
3. **Last section.** Complete arms are checked against the joint box first (no query), and only those
   inside it are queried (on the 8-joint arm's held-out worlds three in four were outside); the best
   collision-free arm within the box is the answer. If none, step 1's repair is tried on each partial arm of the last
   layer in the beam's order (its last bend re-chosen inside the box near the policy's mean action there,
   the two links it fixes checked; ``info["beam_repaired"]``). If none, the search restarts wider, up to ``rounds`` times: round
   r (0, 1, ...) keeps ``beam * 2^r`` arms, draws ``samples * 2^r`` actions with ``spread * (1 + r)``
   and, from the second round on, half as many uniform actions (the policy may be wrong about a tunnel
   unlike those it was trained on: the uniform draws keep the search complete in the limit).
4. **The oracle between rounds** (``oracle_budget`` > 0). After a failed round r (but the last) the
   ``oracle``'s sampling search (:class:`agents.planners.oracle.OraclePlanner`: uniform samples, depth
   first by clearance, no observation) runs with ``oracle_budget * 2^r`` queries, from the planner's
   ``rng``; its solution, if it finds one, is the answer (``info["oracle_solved"]``). The two searches
   often fail on different targets (where the policy leads the beam astray the oracle's clearance-greedy
   dive may clear at once), and the doubling budgets bound what the oracle adds (a portfolio). Off for
   the paper's arm and its policy; 150 queries while a multi-arm model serves (below): with the Sim's
   queries in numba the oracle's dive is cheap, and on the validation worlds of the 8- and 12-joint arms
   (6 seeds) it made policy-search 21% / 5% faster and solved 2 / 2 more targets of 1,200
   (docs/training.md).

A link counts as collision-free when its clearance exceeds gsj_env's ``COLLISION_TOL`` (0.001), the
verification's own test, everywhere in the search. The defaults (``beam=16``, ``samples=3``,
``rounds=4``, ``repair=32``; for ``strategy=dfs`` ``beam=4``, ``samples=16``, ``budget=5000``: see
:data:`STRATEGY_DEFAULTS`) were chosen on the first 300 worlds of the hard family's validation split,
never on a test suite (docs/training.md, "Tuning policy-search"), for the paper's arm and its policy.
``value_weight=0.01`` and ``oracle_budget=0`` (no oracle) likewise. ``detours=3`` and
``detour_draws=24`` (every model) on the validation worlds of the 8- and 12-joint arms and the hard
validation worlds of the paper's arm (docs/training.md, "Detours of the policy's arm").
While a multi-arm model serves the problem (another arm than the paper's, without ``model=``), ``beam``,
``samples``, ``value_weight`` and ``oracle_budget`` not given default to :data:`MULTI_ARM_DEFAULTS`
(``beam=4``, ``samples=1``, ``value_weight=0``, ``oracle_budget=150``), chosen on the validation worlds
of the 8- and 12-joint arms (docs/training.md, "One policy for arms of 4 to 16 joints"): each beam node
costs an observation and a forward pass per section, a narrow first round solves most of those targets,
and the critic's tie-breaker costs an observation of every child and bought nothing there;
``options()`` reports the values of the model in use. Every random number
comes from the planner's ``rng``: same seed, same answer.
"""

from __future__ import annotations

import math

import numpy as np

from gsj_env.geometry_batch import place_rows
from gsj_env.sim import COLLIDES_MARGIN, COLLISION_TOL

from ..model import ModelSet, multi_arm
from ..observer import warm_up
from .base import Planner, Proposal, Walk, float_option, int_option
from .box_repair import last_bends_in_box
from .oracle import OraclePlanner
from .rollout import policy_rollout
from .options import Option, bool_option

__all__ = ["PolicySearchPlanner", "make", "OPTIONS", "STRATEGY_DEFAULTS", "MULTI_ARM_DEFAULTS", "unique_rows",
           "DETOURS", "DETOUR_DRAWS"]

#: ``beam``, ``samples``, ``value_weight`` and ``oracle_budget`` when not given, per strategy (chosen on
#: hard validation worlds, docs/training.md): the beam search wants many partial arms and few draws each;
#: the depth-first variant checks candidates ``beam`` at a time and wants more draws per node (the oracle
#: between rounds is the beam strategy's only)
STRATEGY_DEFAULTS = {"beam": {"beam": 16, "samples": 3, "value_weight": 0.01, "oracle_budget": 0},
                     "dfs": {"beam": 4, "samples": 16, "value_weight": 0.01, "oracle_budget": 0}}

#: the same when not given and a multi-arm model (:func:`agents.model.multi_arm`) serves the problem
#: (chosen on the validation worlds of the 8- and 12-joint arms, docs/training.md): the cost of the beam
#: grows with the sections, the rounds widen it where a narrow one fails, the critic's tie-breaker (an
#: observation per child) bought nothing, and a short oracle dive between rounds pays since the queries
#: are cheap (step 4 of the module doc)
MULTI_ARM_DEFAULTS = {"beam": {"beam": 4, "samples": 1, "value_weight": 0.0, "oracle_budget": 150},
                      "dfs": STRATEGY_DEFAULTS["dfs"]}

#: ``detours`` and ``detour_draws`` (module doc, step 1), chosen on validation worlds (docs/training.md,
#: "Detours of the policy's arm"): on the 8- and 12-joint arms' about 30% / 12% less time, on the paper's
#: arm's hard ones 6%, the same success
DETOURS = 3
DETOUR_DRAWS = 24

#: candidates of the repair checked per batch (2 queries each): the nearest to the policy's bend come
#: first and usually clear, so small batches waste few queries
REPAIR_BATCH = 4


def unique_rows(a: np.ndarray, groups: np.ndarray | None = None):
    """The distinct rows of ``a`` in lexicographic order: ``np.unique(a, axis=0)`` for finite (K, 3) floats,
    without its structured-array view (most of its cost on the few rows of a beam node); with ``groups``,
    the distinct rows within each group, the groups in increasing order (each group's rows as without).

    Parameters
    ----------
    a : numpy.ndarray
        (K, 3) finite.
    groups : numpy.ndarray, optional
        (K,) int, the group of each row.

    Returns
    -------
    numpy.ndarray or tuple of numpy.ndarray
        (k, 3), k <= K; with ``groups`` also the (k,) groups of the rows kept.
    """
    if groups is None:
        s = a[np.lexsort((a[:, 2], a[:, 1], a[:, 0]))]
        keep = np.ones(len(s), bool)
        keep[1:] = (s[1:] != s[:-1]).any(axis=1)
        return s[keep]
    order = np.lexsort((a[:, 2], a[:, 1], a[:, 0], groups))
    s, g = a[order], groups[order]
    keep = np.ones(len(s), bool)
    keep[1:] = (g[1:] != g[:-1]) | (s[1:] != s[:-1]).any(axis=1)
    return s[keep], g[keep]


class PolicySearchPlanner(Planner):
    """Beam search over the policy's proposals (module doc).

    Parameters
    ----------
    model : str, optional
        The SB3 zip of the policy (default the shipped model).
    beam : int, optional
        Partial arms kept per section (candidates per batch for ``strategy="dfs"``); default
        :data:`STRATEGY_DEFAULTS`, or :data:`MULTI_ARM_DEFAULTS` while a multi-arm model serves the problem.
    samples : int, optional
        Draws from the policy's Gaussian per partial arm; default as ``beam``.
    spread : float, default 1.0
        Factor on the Gaussian's standard deviation.
    min_std : float, default 0.15
        Smallest standard deviation of the draws.
    rounds : int, default 4
        Widening restarts of the beam at most.
    cap : float, default 0.1
        Clearance above which the score no longer rewards clearance.
    limit_weight : float, default 0.5
        Weight of the bend excess (look-ahead on the joint box) in the score.
    value_weight : float, optional
        Weight of the critic's V(s) in the score (0: no critic); default 0.01, or as ``beam``.
    policy_first : bool, default True
        Try the deterministic policy's arm (and its repair) first.
    strategy : {"beam", "dfs"}, default "beam"
    budget : int, default 5000
        Collision queries at most (``strategy="dfs"``).
    repair : int, default 32
        Bends of the last section tried by the repair (0: no repair).
    oracle_budget : int, optional
        Queries of the oracle's search after the first failed round, doubled after each (0: none; module
        doc, step 4); default 0, or as ``beam``.
    detours : int, default :data:`DETOURS`
        Detours of the policy's arm at most (module doc, step 1; 0: none).
    detour_draws : int, default :data:`DETOUR_DRAWS`
        Draws from the policy's Gaussian per detour (besides the flipped branch).

    Raises
    ------
    ValueError
        For an unknown ``strategy`` or a bad option value.
    FileNotFoundError
        When the model file does not exist.
    """

    name = "policy-search"
    stochastic = True

    def __init__(self, model: str | None = None, beam: int | None = None, samples: int | None = None,
                 spread: float = 1.0, min_std: float = 0.15, rounds: int = 4, cap: float = 0.1,
                 limit_weight: float = 0.5, value_weight: float | None = None, policy_first: bool = True,
                 strategy: str = "beam", budget: int = 5000, repair: int = 32, oracle_budget: int | None = None,
                 detours: int = DETOURS, detour_draws: int = DETOUR_DRAWS):
        if strategy not in STRATEGY_DEFAULTS:
            raise ValueError(f"strategy: expected 'beam' or 'dfs', got {strategy!r}")
        self.strategy = strategy
        self.models = ModelSet(model)
        self.model_path, self.policy, self.observer = self.models.entries[0]
        self._given = {"beam": None if beam is None else int_option("beam", beam),
                       "samples": None if samples is None else int_option("samples", samples),
                       "value_weight": None if value_weight is None else float_option("value_weight", value_weight, 0.0, strict=False),
                       "oracle_budget": None if oracle_budget is None else int_option("oracle_budget", oracle_budget, minimum=0)}
        self._defaults_for(multi_arm(self.policy))
        self.spread = float_option("spread", spread, 0.0, strict=False)
        self.min_std = float_option("min_std", min_std, 0.0, strict=False)
        self.rounds = int_option("rounds", rounds)
        self.cap = float_option("cap", cap)
        self.limit_weight = float_option("limit_weight", limit_weight, 0.0, strict=False)
        self.policy_first = bool_option("policy_first", policy_first)
        self.budget = int_option("budget", budget)
        self.repair = int_option("repair", repair, minimum=0)
        self.detours = int_option("detours", detours, minimum=0)
        self.detour_draws = int_option("detour_draws", detour_draws)

    def options(self) -> dict:
        """The planner's settings (every constructor option, the model's path)."""
        return {"model": self.model_path, "beam": self.beam, "samples": self.samples, "spread": self.spread,
                "min_std": self.min_std, "rounds": self.rounds, "cap": self.cap,
                "limit_weight": self.limit_weight, "value_weight": self.value_weight,
                "policy_first": self.policy_first, "strategy": self.strategy, "budget": self.budget,
                "repair": self.repair, "oracle_budget": self.oracle_budget, "detours": self.detours,
                "detour_draws": self.detour_draws}

    def check_problem(self, problem) -> None:
        """Refuse a problem the model was not trained for, then warm the problem up outside the clock.

        Parameters
        ----------
        problem : gsj_env.Problem

        Raises
        ------
        ModelMismatch
        """
        self.model_path, self.policy, self.observer = self.models.pick(problem)
        self._defaults_for(multi_arm(self.policy))
        warm_up(problem, self.observer, many=True)

    def _defaults_for(self, multi: bool) -> None:
        """``beam``, ``samples``, ``value_weight`` and ``oracle_budget`` as given, else the defaults of the
        model in use (module doc)."""
        defaults = (MULTI_ARM_DEFAULTS if multi else STRATEGY_DEFAULTS)[self.strategy]
        self.beam, self.samples, self.value_weight, self.oracle_budget = (
            defaults[k] if self._given[k] is None else self._given[k] for k in ("beam", "samples", "value_weight", "oracle_budget"))

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _inscribed(chain) -> np.ndarray:
        """Per joint, the half-angle of the largest cone about z inside the joint box (rad)."""
        lims = np.stack([np.abs(chain.beta_lo), np.abs(chain.beta_hi), np.abs(chain.gamma_lo), np.abs(chain.gamma_hi)])
        return lims.min(axis=0)

    @staticmethod
    def _bend(a, b, c):
        """The angle between b - a and c - b, row by row ((K, 3) or (1, 3) each; np.cross and np.linalg.norm's
        arithmetic written out: the same numbers, without their per-call cost on a few rows)."""
        u, v = b - a, c - b
        u0, u1, u2 = u[:, 0], u[:, 1], u[:, 2]
        v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
        x, y, z = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        return np.arctan2(np.sqrt(x * x + y * y + z * z), (u * v).sum(axis=-1))

    def _detour(self, problem, rng, section, J, action, info):
        """A collision-free joint for ``section`` near the policy's ``action`` (which collided): ``detour_draws``
        draws from the policy's Gaussian about it and its flipped branch, the clearest that leaves the
        next section placeable; None if none is."""
        consts = problem.consts
        ok, table = consts.intervals_many(section, J[None, section + 1], J[None, section + 2])
        if not ok[0]:
            return None
        acts = np.clip(self._around(action[None], rng, self.detour_draws, self.spread)[0, 1:], -1.0, 1.0)
        cand = place_rows(section, table, acts[None], consts.lengths[section], consts.lengths[section + 1])[0]
        info["candidates"] += len(cand)
        c = Walk.candidate_clearance(problem, section, cand, J, bound=max(self.cap, COLLIDES_MARGIN))
        free = c > COLLISION_TOL
        if section > 1:
            free &= consts.sections_ok(section - 1, cand, np.repeat(J[None, section + 1], len(cand), axis=0))
        if not free.any():
            return None
        return cand[int(np.argmax(np.where(free, c, -np.inf)))]

    def _policy_arm(self, problem, rng, info):
        """The deterministic policy's arm, each new link checked as it is placed (one query per link; the
        complete arm's joint box before the last section's queries, which an arm outside it does not get).
        Where it collides above the last section it is detoured (module doc, step 1; ``info["detours"]``
        counts the detours made), drawing from a generator spawned from ``rng``. Returns (J or None, ok,
        last): ``last`` = (the arm without O_1, the policy's action at section 1) when every link placed
        before the last section is collision-free and the last section is not a dead end (where a repair
        can start), else None."""
        run = policy_rollout(problem, self.observer, self.policy, check=True)
        own = None
        for _ in range(self.detours):
            if run.end != "collides" or run.section == 1:
                break
            before, action = run.steps[-1]
            own = rng.spawn(1)[0] if own is None else own
            joint = self._detour(problem, own, run.section, before, action, info)
            if joint is None:
                break
            info["detours"] += 1
            run = policy_rollout(problem, self.observer, self.policy, check=True,
                                 start=(problem.with_joint(before, run.section, joint), run.section - 1))
        if run.end == "complete":
            return run.joints, True, None
        if run.end == "dead_end":
            return None, False, None
        last = run.steps[-1]                   # (the arm without O_section, the policy's action there)
        return None, False, (last if run.end == "outside_box" or run.section == 1 else None)

    def _repair_last(self, problem, J, action, info):
        """The repair of step 1 (module doc): a complete arm or None."""
        cand = last_bends_in_box(problem, J, action, self.repair)
        for start in range(0, len(cand), REPAIR_BATCH):
            batch = cand[start:start + REPAIR_BATCH]
            info["candidates"] += len(batch)
            hit = np.flatnonzero(~Walk.candidate_collides(problem, 1, batch, J))   # the verification's test
            if hit.size:
                return problem.with_joint(J, 1, batch[hit[0]])
        return None

    # ------------------------------------------------------------------ plan
    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """Policy first, repair, then the beam or depth-first search (module doc; see :meth:`Planner.propose`)."""
        info = {"policy_arm": False, "repaired": False, "rounds": 0, "candidates": 0, "oracle_runs": 0,
                "oracle_solved": False, "beam_repaired": False, "detours": 0}
        if self.policy_first:
            J, ok, last = self._policy_arm(problem, rng, info)
            if ok:
                info["policy_arm"] = True
                return Proposal(J, attempts=1, info=info)
            if last is not None and self.repair:
                J = self._repair_last(problem, last[0], last[1], info)
                if J is not None:
                    info["repaired"] = True
                    return Proposal(J, attempts=1, info=info)
        if self.strategy == "dfs":
            return self._dfs_plan(problem, rng, info)
        best_fail = None
        for r in range(self.rounds):
            info["rounds"] = r + 1
            grow = 2 ** r
            found, fail = self._beam(problem, rng, max(1, self.samples * grow), info, width=self.beam * grow,
                                     spread=self.spread * (1 + r), uniform=(self.samples * grow) // 2 if r else 0)
            if found is not None:
                return Proposal(found, attempts=r + 1, info=info)
            best_fail = fail if fail is not None else best_fail
            if self.oracle_budget and r + 1 < self.rounds:          # the portfolio's other half (module doc)
                info["oracle_runs"] += 1
                got = OraclePlanner(budget=self.oracle_budget * grow).propose(problem, rng)
                if got.joints is not None and not got.reason:
                    info["oracle_solved"] = True
                    return Proposal(got.joints, attempts=r + 1, info=info)
        return Proposal(best_fail, reason="beam found no collision-free arm within the joint box",
                        dead_end=best_fail is None, attempts=self.rounds, info=info)

    def _proposals(self, obs, rng, samples, spread, uniform=0):
        """(B, M, 3) actions: mean, mean with the branch flipped, ``samples`` Gaussian draws (std
        ``exp(log_std) * spread``, at least ``min_std``) and ``uniform`` uniform draws in [-1, 1]^3."""
        mean = self.policy.mean(obs)               # (B, 3)
        parts = [self._around(mean, rng, samples, spread)]
        if uniform:
            parts.append(rng.uniform(-1.0, 1.0, size=(mean.shape[0], uniform, mean.shape[1])))
        return np.clip(np.concatenate(parts, axis=1), -1.0, 1.0)

    def _around(self, mean, rng, samples, spread):
        """(B, 2 + samples, 3), unclipped: each of the B actions ``mean``, it with the branch flipped, and
        ``samples`` draws from the policy's Gaussian about it (std ``exp(log_std) * spread``, at least
        ``min_std``)."""
        std = np.maximum(self.policy.std * spread, self.min_std)
        flip = mean.copy()
        flip[:, 2] = -np.sign(mean[:, 2]) * np.maximum(np.abs(mean[:, 2]), 0.5)
        draws = mean[:, None, :] + std * rng.standard_normal((mean.shape[0], samples, mean.shape[1]))
        return np.concatenate([mean[:, None], flip[:, None], draws], axis=1)

    def _beam(self, problem, rng, samples, info, width, spread, uniform=0):
        chain = problem.chain
        consts = problem.consts
        inscribed = self._inscribed(chain)
        span = np.maximum(chain.max_bend - inscribed, 1e-9)
        J0 = problem.start()
        beam = [(J0, math.inf, 0.0, None)]          # (J, min clearance so far, bend excess so far, last link's)
        best_fail = outside = None                  # a colliding complete arm inside the box / one outside it
        sections = tuple(problem.sections)
        for si, section in enumerate(sections):
            nxt = sections[si + 1] if si + 1 < len(sections) else None
            Js = np.stack([b[0] for b in beam])
            intervals = consts.intervals_many(section, Js[:, section + 1], Js[:, section + 2])
            obs = self.observer.many(problem, section, Js, intervals)
            acts = self._proposals(obs, rng, samples, spread, uniform)
            live = np.flatnonzero(intervals[0])          # partial arms whose section can be placed
            cand = np.zeros((0, 3))
            if live.size:                              # every partial arm's candidates in one batch
                pts = place_rows(section, intervals[1][live], acts[live], consts.lengths[section],
                                 consts.lengths[section + 1])
                # de-duplicate identical placements per partial arm (clipped actions, flipped branch at phi = 0)
                cand, own = unique_rows(np.round(pts.reshape(-1, 3), 12), np.repeat(live, pts.shape[1]))
                Jc = Js[own]                           # (T, n+1, 3), a copy: each candidate's partial arm
                Jc[:, section] = cand
                if nxt is None:                        # the last section: the joint box first, no query outside it
                    within = Walk.within_limits_many(problem, Jc)
                    if not within.all():
                        outside = Jc[int(np.argmin(within))].copy() if outside is None else outside
                        cand, own, Jc = cand[within], own[within], Jc[within]
            children = []                             # (min clearance so far, bend excess, J, clearance)
            if len(cand):
                info["candidates"] += len(cand)
                c = Walk.candidate_clearance(problem, section, cand, Jc, bound=max(self.cap, COLLIDES_MARGIN))
                # bend at O_{i+1} (UJ i+2) between link i+2 and link i+1
                bend = self._bend(Jc[:, section + 2], Jc[:, section + 1], cand)
                clr0 = np.array([b[1] for b in beam])[own]
                ex = np.array([b[2] for b in beam])[own] + np.maximum(bend - inscribed[section + 1], 0.0) / span[section + 1]
                free = c > COLLISION_TOL
                if best_fail is None and section == 1 and not free.all():
                    best_fail = Jc[int(np.argmin(free))].copy()          # the first colliding complete arm
                if nxt is not None:                    # dead end ahead (pure geometry, no query)
                    free &= consts.sections_ok(nxt, cand, Jc[:, section + 1])
                for m in np.flatnonzero(free).tolist():
                    cm = float(c[m])
                    children.append((min(float(clr0[m]), cm), float(ex[m]), Jc[m], cm))
            if section == 1:                           # every child is a collision-free arm inside the box
                if children:
                    return max(children, key=lambda ch: ch[0])[2].copy(), None
                for k, (J, *_rest) in enumerate(beam if self.repair else ()):   # the last section's repair
                    found = self._repair_last(problem, J, acts[k, 0], info)
                    if found is not None:
                        info["beam_repaired"] = True
                        return found, None
                return None, (best_fail if best_fail is not None else outside)
            if not children:
                return None, best_fail
            scores = np.array([min(ch[0], self.cap) - self.limit_weight * ch[1] for ch in children])
            if self.value_weight > 0 and len(children) > width:
                v = self.policy.value(self.observer.many(problem, nxt, np.stack([ch[2] for ch in children])))
                scores = scores + self.value_weight * v
            order = np.argsort(-scores, kind="stable")[:width]
            beam = [(children[j][2], children[j][0], children[j][1], children[j][3]) for j in order]
        return None, best_fail


    # ------------------------------------------------------------------ depth-first variant
    def _dfs_plan(self, problem, rng, info):
        """``strategy=dfs``: depth-first over the policy's proposals. Per node the proposals (mean, flipped
        branch, ``samples`` draws; uniform draws too after the first visit of a depth) are checked in
        batches of ``beam``, children in decreasing clearance; backtrack on a collision, a dead end or the
        joint box at the last section; stop after ``budget`` collision queries."""
        sections = tuple(problem.sections)
        q0 = problem.query_count
        best_fail = [None]

        def visit(J, si, depth_visits):
            section = sections[si]
            nxt = sections[si + 1] if si + 1 < len(sections) else None
            obs = self.observer(problem, section, J)[None]
            depth_visits[si] += 1
            uniform = self.samples // 2 if depth_visits[si] > 1 else 0
            acts = self._proposals(obs, rng, self.samples, self.spread * min(depth_visits[si], 3), uniform)[0]
            pls = problem.place_many(section, J, acts)
            ok = np.asarray(pls.ok, bool)
            cand = unique_rows(np.round(pls.joints[ok], 12)) if ok.any() else np.zeros((0, 3))
            # keep the policy's order (mean first): unique_rows sorted them, so re-rank by distance to the mean
            if len(cand):
                mean_joint = problem.place_many(section, J, acts[:1]).joints[0]
                cand = cand[np.argsort(np.linalg.norm(cand - mean_joint, axis=1), kind="stable")]
            if nxt is None and len(cand):                 # the last section: the joint box first, no query outside it
                full = Walk.complete_many(problem, J, cand)
                within = Walk.within_limits_many(problem, full)
                if not within.all() and best_fail[0] is None:
                    best_fail[0] = full[int(np.argmin(within))]
                cand = cand[within]
            for start in range(0, len(cand), self.beam):
                if problem.query_count - q0 >= self.budget:
                    return None
                batch = cand[start:start + self.beam]
                info["candidates"] += len(batch)
                c = Walk.candidate_clearance(problem, section, batch, J)
                for m in np.argsort(-c, kind="stable"):
                    if c[m] <= COLLISION_TOL:
                        continue
                    Jm = problem.with_joint(J, section, batch[m])
                    if nxt is None:
                        return Jm
                    if not problem.interval(nxt, Jm).ok:
                        continue
                    found = visit(Jm, si + 1, depth_visits)
                    if found is not None:
                        return found
                    if problem.query_count - q0 >= self.budget:
                        return None
            return None

        visits = [0] * len(sections)
        found = visit(problem.start(), 0, visits)
        info["rounds"] = 1
        info["nodes"] = sum(visits)
        if found is not None:
            return Proposal(found, attempts=sum(visits), info=info)
        return Proposal(best_fail[0], reason=f"depth-first search found no arm within {self.budget} queries",
                        dead_end=best_fail[0] is None, attempts=sum(visits), info=info)


def make(model: str | None = None, beam: int | None = None, samples: int | None = None, spread: float = 1.0,
         min_std: float = 0.15, rounds: int = 4, cap: float = 0.1, limit_weight: float = 0.5,
         value_weight: float | None = None, policy_first: bool = True, strategy: str = "beam", budget: int = 5000,
         repair: int = 32, oracle_budget: int | None = None, detours: int = DETOURS,
         detour_draws: int = DETOUR_DRAWS) -> PolicySearchPlanner:
    """Registry factory of ``policy-search`` (``policy-search:beam=8:samples=16``); each option's meaning
    is in :class:`PolicySearchPlanner`.

    Parameters
    ----------
    model : str, optional
    beam : int, optional
    samples : int, optional
    spread : float, default 1.0
    min_std : float, default 0.15
    rounds : int, default 4
    cap : float, default 0.1
    limit_weight : float, default 0.5
    value_weight : float, optional
    policy_first : bool, default True
    strategy : {"beam", "dfs"}, default "beam"
    budget : int, default 5000
    repair : int, default 32
    oracle_budget : int, optional
    detours : int, default :data:`DETOURS`
    detour_draws : int, default :data:`DETOUR_DRAWS`

    Returns
    -------
    PolicySearchPlanner
    """
    return PolicySearchPlanner(model=model, beam=beam, samples=samples, spread=spread, min_std=min_std,
                               rounds=rounds, cap=cap, limit_weight=limit_weight, value_weight=value_weight,
                               policy_first=policy_first, strategy=strategy, budget=budget, repair=repair,
                               oracle_budget=oracle_budget, detours=detours, detour_draws=detour_draws)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {
    "model": Option("path", none_ok=True), "beam": Option("int", low=1, none_ok=True),
    "samples": Option("int", low=1, none_ok=True), "spread": Option("float", low=0.0),
    "min_std": Option("float", low=0.0), "rounds": Option("int", low=1), "cap": Option("float", low=0.0, strict=True),
    "limit_weight": Option("float", low=0.0), "value_weight": Option("float", low=0.0, none_ok=True),
    "policy_first": Option("bool"), "strategy": Option("choice", choices=("beam", "dfs")),
    "budget": Option("int", low=1), "repair": Option("int", low=0), "oracle_budget": Option("int", low=0, none_ok=True),
    "detours": Option("int", low=0), "detour_draws": Option("int", low=1)}
