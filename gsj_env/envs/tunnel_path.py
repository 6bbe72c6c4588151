"""gsj/TunnelPath-v0: follow a path of targets inside a narrow space, one complete configuration per waypoint.

Paths: the paper's straight lines (-x, +y, -z) and circle from the Section 4.1 pose in its 0.55 cylinder
(``suite="paper"``), and insertion paths along procedural tunnels (the default training family and the
"heldout" / "heldout-hard" path suites): gsj_env.worlds.path_suite.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from gsj_core import Chain

from .. import geometry as geo
from ..observation import fan_directions
from ..sim import COLLISION_TOL
from ._base import ENV_MARGIN, TunnelEnvBase, clip_action, parse_action, reward_weights

__all__ = ["TunnelPathEnv", "DEFAULT_PATH_REWARD"]

#: reward weights (class doc)
DEFAULT_PATH_REWARD = {"waypoint": 0.5, "clearance": 0.1, "clearance_ref": 0.05, "continuity": 0.2,
                       "continuity_ref": 0.1, "failure": 1.0, "path": 1.0, "invalid_action": 1.0}
#: lateral rays per reference joint
_LATERAL = 6
_RAY = 1.0


class TunnelPathEnv(TunnelEnvBase):
    """Follow the world's path of W targets: step t solves waypoint t with one complete configuration.

    **Action** ``Box(-1, 1, (3 (n-2),), float32)``: for each section i = n-2 .. 1 in turn, the triple of
    gsj/TunnelReach-v0 (bend -> l_v, circle angle -> l_O, branch), mapped into the admissible intervals
    given the joints already placed in this step. The branch component follows the path by continuity
    (MATH.md: the +/- of Eq. 9 is not a continuous label along a path): from the second waypoint on,
    ``a[3k+2] >= 0`` picks the root nearest the previous waypoint's O_i, ``< 0`` the other root; at the
    first waypoint it is gsj_core's branch (>= 0: True). Out-of-range components are clipped and reported;
    NaN or a wrong shape end the episode ("invalid_action").

    **Observation** ``Box(float32)``, blocks (R = reach; W = waypoints):

    ==============  ========  ==============================================================  =========
    progress        1         t / (W - 1)                                                      [0, 1]
    target          6         p_t / R, a_t (base frame)                                        [-2, 2]
    next_delta      3         (p_{t+1} - p_t) / R (0 at the last waypoint)                     [-1, 1]
    previous        3(n-1)+1  O_1..O_{n-1} of the previous waypoint / R; 1 if there is one     [-2, 2]
    prev_dist       2n-5      previous distances scaled to their Eq. (11) ranges               [-1, 2]
    prev_branch     n-2       previous branches (+1 / -1; 0 at the first waypoint)             [-1, 1]
    rays            6(n-1)    hit fractions of 6 rays perpendicular to the arm around each     [0, 1]
                              reference joint: the previous O_1..O_{n-1}, or at the first
                              waypoint points along O_0 -> O_{n-1} (length 1)
    ==============  ========  ==============================================================  =========

    **Reward** per waypoint (``DEFAULT_PATH_REWARD``): ``+waypoint`` when the configuration is a success
    (collision-free, within the joint box), ``+clearance * min(c, ref)/ref`` with c its smallest link
    clearance, ``-continuity * min(1, d / continuity_ref)`` with d the largest change of a joint angle
    from the previous waypoint (rad); a collision, a dead end or a joint-box violation gives ``-failure``
    and ends the episode; completing the path adds ``+path``.

    **info** (no NaN: unknown values are None, unmeasured clearances inf, unplaced joints 0 with
    ``placed`` False): ``is_success`` (the whole path followed), ``waypoint``, ``waypoint_success``,
    ``termination_reason`` ("", "complete", "collision", "dead_end", "joint_limits", "invalid_action"),
    ``min_clearance``, ``clearance``, ``joints``, ``beta``, ``gamma``, ``distances``, ``branches``,
    ``roll_error``, ``within_limits``, ``collision_free``, ``continuity`` (rad), ``action_clipped``,
    ``action_excess``, ``reward_terms``, ``world``, ``queries`` (link clearances this waypoint used).

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        Any n >= 3 (default the world's, else the paper's arm).
    world : gsj_env.worlds.World, optional
        A world with a path (``world.path``); ``target`` is not accepted (the path gives the targets).
    suite : str, optional
        A path suite (gsj_env.worlds.PATH_SUITES).
    family, pool_size, refresh_every, suite_order, render_mode, margin, render_size
        As gsj/TunnelReach-v0 (gsj_env.envs._base: :class:`TunnelEnvBase`).
    reward : dict of str to float, optional
        Weights replacing some of ``DEFAULT_PATH_REWARD``.
    """

    _path_worlds = True

    def __init__(self, chain: Chain | None = None, world=None, target=None, suite: str | None = None,
                 family: str = "train", render_mode: str | None = None, margin: float = ENV_MARGIN,
                 pool_size: int = 16, refresh_every: int = 2000, suite_order: str = "random",
                 reward: dict | None = None, render_size: tuple = (480, 360)):
        if target is not None and world is None:
            raise ValueError("target: TunnelPath takes its targets from the world's path (use world=)")
        super().__init__(chain, world, target, suite, family, render_mode, margin, pool_size, refresh_every,
                         suite_order, render_size)
        self.reward_weights = reward_weights(DEFAULT_PATH_REWARD, reward, positive=("clearance_ref", "continuity_ref"))
        n = self.chain.n
        self._n = n
        S = n - 2
        self.action_space = spaces.Box(-1.0, 1.0, (3 * S,), dtype=np.float32)
        blocks = [(1, 0.0, 1.0), (6, -2.0, 2.0), (3, -1.0, 1.0), (3 * (n - 1) + 1, -2.0, 2.0),
                  (2 * n - 5, -1.0, 2.0), (S, -1.0, 1.0), (_LATERAL * (n - 1), 0.0, 1.0)]
        low, high = [], []
        for size, lo, hi in blocks:
            low += [lo] * size
            high += [hi] * size
        self._low = np.array(low, np.float32)
        self._high = np.array(high, np.float32)
        self.observation_space = spaces.Box(self._low, self._high, dtype=np.float32)
        b = self.consts.bounds
        self._dlo = [float(x) for x in b.lower]
        self._dspan = [max(float(h - l), 1e-9) for l, h in zip(b.lower, b.upper)]
        self._lat = [(d[1], d[2]) for d in fan_directions(((90.0, _LATERAL),))]
        self._done = True
        self._rows = None
        self._targets = None
        self._targets_of = None

    def _render_joints(self):
        if self._rows is not None:
            return np.array(self._rows, float)
        return self.problem.start()

    # ------------------------------------------------------------------ observation
    def _observe(self):
        n = self._n
        prob = self.problem
        inv_r = 1.0 / self.consts.reach
        W = self._W
        t = min(self._t, W - 1)
        tip = self._targets[t]
        pn, an = tip.p_n, tip.a_n
        out = [t / max(W - 1, 1), pn[0] * inv_r, pn[1] * inv_r, pn[2] * inv_r, an[0], an[1], an[2]]
        if t + 1 < W:
            q = self._targets[t + 1].p_n
            out += [(q[0] - pn[0]) * inv_r, (q[1] - pn[1]) * inv_r, (q[2] - pn[2]) * inv_r]
        else:
            out += [0.0, 0.0, 0.0]
        prev = self._prev
        if prev is not None:
            for k in range(1, n):
                r = prev[k]
                out += [r[0] * inv_r, r[1] * inv_r, r[2] * inv_r]
            out.append(1.0)
            out += [(d - lo) / sp for d, lo, sp in zip(self._prev_dist, self._dlo, self._dspan)]
            out += [1.0 if b else -1.0 for b in self._prev_br]
            refs = [prev[k] for k in range(0, n)]
        else:
            out += [0.0] * (3 * (n - 1) + 1)
            out += [0.0] * (2 * n - 5)
            out += [0.0] * (n - 2)
            p = tip.o_n1
            refs = [(p[0] * k / (n - 1), p[1] * k / (n - 1), p[2] * k / (n - 1)) for k in range(0, n)]
        if self._done:
            out += [1.0] * (_LATERAL * (n - 1))
        else:
            origins, ends = [], []
            for k in range(1, n):
                a, b = refs[k - 1], refs[k]
                tx, ty, tz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
                tn = math.sqrt(tx * tx + ty * ty + tz * tz) or 1.0
                e1 = (tx / tn, ty / tn, tz / tn)
                if abs(e1[0]) < 0.9:
                    ux, uy, uz = 0.0, e1[2], -e1[1]
                else:
                    ux, uy, uz = -e1[2], 0.0, e1[0]
                un = math.sqrt(ux * ux + uy * uy + uz * uz)
                u = (ux / un, uy / un, uz / un)
                v = (e1[1] * u[2] - e1[2] * u[1], e1[2] * u[0] - e1[0] * u[2], e1[0] * u[1] - e1[1] * u[0])
                for cw, sw in self._lat:
                    origins.append(b)
                    ends.append((b[0] + _RAY * (cw * u[0] + sw * v[0]), b[1] + _RAY * (cw * u[1] + sw * v[1]),
                                 b[2] + _RAY * (cw * u[2] + sw * v[2])))
            out += prob.rays(origins, ends)
        obs = np.array(out, np.float32)
        np.clip(obs, self._low, self._high, out=obs)
        return obs

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        """Start a path (gymnasium's API): pick a world with a path, make its first waypoint the target.

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random``: the same seed, the same episode.
        options : dict, optional
            ``{"index": k}`` picks world k.

        Returns
        -------
        tuple
            (observation, info) as the class doc describes.
        """
        prob = self._start_episode(seed, options)
        world = prob.world
        if world.path is None:
            raise ValueError(f"world: {world.name!r} has no path of targets")
        if self._targets_of is not prob:
            self._targets = [prob.tip_for(T) for T in world.path]
            self._targets_of = prob
        self._W = len(self._targets)
        self._t = 0
        self._prev = None
        self._prev_angles = None
        self._prev_dist = None
        self._prev_br = None
        self._rows = None
        self._done = False
        prob.use_tip(self._targets[0])
        return self._observe(), self._base_info("")

    def _base_info(self, reason, **kw):
        """The info dict (class doc); no NaN (unknown: None, unmeasured clearance inf, unplaced joints 0)."""
        n = self._n
        info = {"is_success": False, "waypoint": self._t, "waypoint_success": False, "termination_reason": reason,
                "min_clearance": None, "clearance": np.full(n, np.inf), "joints": np.zeros((n + 1, 3)),
                "placed": np.zeros(n + 1, bool), "beta": None, "gamma": None,
                "distances": np.zeros(2 * n - 5), "branches": np.full(n - 2, -1, np.int8), "roll_error": None,
                "within_limits": None, "collision_free": None, "continuity": None, "action_clipped": False,
                "action_excess": 0.0, "reward_terms": {}, "world": self.problem.world.name, "queries": 0}
        info.update(kw)
        return info

    def step(self, action) -> tuple:
        """Solve the current waypoint with one complete configuration (gymnasium's API; the class doc).

        Parameters
        ----------
        action : array_like
            (3 (n-2),) in [-1, 1]: a triple per section, n-2 first (clipped and reported outside; NaN or
            a wrong shape ends the episode).

        Returns
        -------
        tuple
            (observation, reward, terminated, truncated (always False), info).
        """
        if self._done:
            raise RuntimeError("step: the episode has ended, call reset()")
        w = self.reward_weights
        acts, bad = parse_action(action, 3 * (self._n - 2))
        if bad is not None:
            self._done = True
            info = self._base_info("invalid_action", invalid_action=bad,
                                   reward_terms={"invalid_action": -w["invalid_action"]})
            return self._observe(), -w["invalid_action"], True, False, info
        acts, clipped, excess = clip_action(acts)
        rows, clear, reason = self._place_all(acts)
        if reason:
            return self._fail(reason, rows, clear, clipped, excess)
        ev = self.problem.evaluate_rows(rows, clear)
        return self._waypoint_done(ev, rows, clipped, excess)

    # ------------------------------------------------------------------ the parts of a step
    def _place_all(self, acts):
        """Place O_{n-2}..O_1 for the current waypoint, measuring every link as it is fixed
        (Problem.segment_clearance, counted). Returns the rows, the clearances (NaN: not measured) and
        why it stopped early ("collision", "dead_end"; "" when complete)."""
        n = self._n
        prob = self.problem
        c = self.consts
        tip = self._targets[self._t]
        prob.use_tip(tip)
        nan = (math.nan, math.nan, math.nan)
        rows = [nan] * (n + 1)
        rows[0] = (0.0, 0.0, 0.0)
        rows[n - 1] = tip.o_n1
        rows[n] = tip.p_n
        self._rows = rows
        clear = [math.nan] * n
        clear[n - 1] = prob.tip_clearance
        if clear[n - 1] <= COLLISION_TOL:
            return rows, clear, "collision"
        for k, i in enumerate(range(n - 2, 0, -1)):
            iv = c.interval(i, rows[i + 1], rows[i + 2])
            if not iv.ok:
                return rows, clear, "dead_end"
            a0, a1, a2 = acts[3 * k], acts[3 * k + 1], acts[3 * k + 2]
            if self._prev is None:
                joint = geo.place(iv, a0, a1, a2)[0]
            else:
                j_pos, theta, phi, _ = geo.place(iv, a0, a1, 1.0)
                j_neg = geo.place_theta_phi(iv, theta, -phi)
                p = self._prev[i]
                near_pos = math.dist(j_pos, p) <= math.dist(j_neg, p)
                joint = (j_pos if near_pos else j_neg) if a2 >= 0.0 else (j_neg if near_pos else j_pos)
            rows[i] = joint
            if i == 1:
                clear[1] = prob.segment_clearance(joint, rows[2], 2)
                clear[0] = prob.segment_clearance(rows[0], joint, 1) if clear[1] > COLLISION_TOL else math.nan
                if clear[1] <= COLLISION_TOL or clear[0] <= COLLISION_TOL:
                    return rows, clear, "collision"
            else:
                clear[i] = prob.segment_clearance(joint, rows[i + 1], i + 1)
                if clear[i] <= COLLISION_TOL:
                    return rows, clear, "collision"
        return rows, clear, ""

    def _fail(self, reason, rows, clear, clipped, excess):
        """The step that failed before the arm was complete: ``-failure``, the episode ends."""
        w = self.reward_weights
        self._done = True
        terms = {"failure": -w["failure"]}
        known = [x for x in clear if x == x]
        placed = [r[0] == r[0] for r in rows]
        info = self._base_info(reason, joints=np.array([r if p else (0.0, 0.0, 0.0) for r, p in zip(rows, placed)]),
                               placed=np.array(placed), clearance=np.array([x if x == x else math.inf for x in clear]),
                               queries=sum(1 for x in clear if x == x),
                               min_clearance=float(min(known)) if known else math.nan, collision_free=False
                               if reason == "collision" else None, action_clipped=clipped,
                               action_excess=excess, reward_terms=terms)
        return self._observe(), -w["failure"], True, False, info

    def _waypoint_done(self, ev, rows, clipped, excess):
        """The arm complete at waypoint t: the reward (class doc), the state kept for the next waypoint
        (continuity, the observation's previous blocks), the next target made current."""
        w = self.reward_weights
        n = self._n
        t = self._t
        terms = {}
        reason = ""
        ref = w["clearance_ref"]
        terms["clearance"] = w["clearance"] * min(ev.min_clearance, ref) / ref
        cont = math.nan
        angles = list(ev.beta) + list(ev.gamma)
        if self._prev_angles is not None:
            cont = max(abs(x - y) for x, y in zip(angles, self._prev_angles))
            terms["continuity"] = -w["continuity"] * min(1.0, cont / w["continuity_ref"])
        if not ev.within_limits:
            reason = "joint_limits"
            terms["failure"] = -w["failure"]
        else:
            terms["waypoint"] = w["waypoint"]
        self._prev = rows
        self._prev_angles = angles
        self._prev_dist = ev.distances.tolist()
        self._prev_br = ev.branches.tolist()
        self._t = t + 1
        complete = not reason and self._t >= self._W
        if complete:
            reason = "complete"
            terms["path"] = w["path"]
        terminated = bool(reason)
        self._done = terminated
        reward = float(sum(terms.values()))
        info = self._base_info(reason, is_success=complete, waypoint=t, waypoint_success=bool(ev.success), queries=n,
                               min_clearance=ev.min_clearance, clearance=ev.clearance, joints=ev.joints,
                               placed=np.ones(n + 1, bool),
                               beta=ev.beta, gamma=ev.gamma, distances=ev.distances,
                               branches=ev.branches.astype(np.int8), roll_error=float(ev.roll_error),
                               within_limits=bool(ev.within_limits), collision_free=bool(ev.collision_free),
                               continuity=None if cont != cont else cont, action_clipped=clipped,
                               action_excess=excess, reward_terms=terms)
        if not terminated:
            self.problem.use_tip(self._targets[self._t])
        return self._observe(), reward, terminated, False, info
