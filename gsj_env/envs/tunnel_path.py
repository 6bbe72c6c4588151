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

from ..pathobs import PathObservation, PathPrevious, place_waypoint
from ..sim import COLLISION_TOL
from ._base import ENV_MARGIN, TunnelEnvBase, clip_action, parse_action, reward_weights

__all__ = ["TunnelPathEnv", "DEFAULT_PATH_REWARD", "PATH_OBS_VERSION"]

#: reward weights (class doc)
DEFAULT_PATH_REWARD = {"waypoint": 0.5, "clearance": 0.1, "clearance_ref": 0.05, "continuity": 0.2,
                       "continuity_ref": 0.1, "failure": 1.0, "path": 1.0, "invalid_action": 1.0}
#: the name of this env's observation layout (models record it as ``obs_version``; not a layout of
#: gsj_env.observation.LAYOUTS, which are TunnelReach's)
PATH_OBS_VERSION = "path-1"
#: worlds whose path Tips the env keeps (a training pool is 16)
_TIPS_KEPT = 64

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
    and ends the episode; so does a joint step larger than ``max_joint_step`` (when given); completing
    the path adds ``+path``.

    **info** (no NaN: unknown values are None, unmeasured clearances inf, unplaced joints 0 with
    ``placed`` False): ``is_success`` (the whole path followed), ``waypoint``, ``waypoint_success``,
    ``termination_reason`` ("", "complete", "collision", "dead_end", "joint_limits", "joint_step",
    "invalid_action"),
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
    max_joint_step : float, optional
        Largest change of any joint angle between consecutive waypoints (rad) a path may have: a larger
        one ends the episode as a failure ("joint_step"). Default None: no limit (only the continuity
        penalty).
    """

    _path_worlds = True
    obs_version = PATH_OBS_VERSION

    def __init__(self, chain: Chain | None = None, world=None, target=None, suite: str | None = None,
                 family: str = "train", render_mode: str | None = None, margin: float = ENV_MARGIN,
                 pool_size: int = 16, refresh_every: int = 2000, suite_order: str = "random",
                 reward: dict | None = None, render_size: tuple = (480, 360), max_joint_step: float | None = None):
        if target is not None and world is None:
            raise ValueError("target: TunnelPath takes its targets from the world's path (use world=)")
        super().__init__(chain, world, target, suite, family, render_mode, margin, pool_size, refresh_every,
                         suite_order, render_size)
        self.reward_weights = reward_weights(DEFAULT_PATH_REWARD, reward, positive=("clearance_ref", "continuity_ref"))
        if max_joint_step is not None and (isinstance(max_joint_step, bool) or not isinstance(max_joint_step, (int, float))
                                           or not math.isfinite(max_joint_step) or max_joint_step <= 0):
            raise ValueError(f"max_joint_step: expected a positive number of radians or None, got {max_joint_step!r}")
        self.max_joint_step = None if max_joint_step is None else float(max_joint_step)
        n = self.chain.n
        self._n = n
        self.action_space = spaces.Box(-1.0, 1.0, (3 * (n - 2),), dtype=np.float32)
        self.obs_builder = PathObservation(self.consts)
        self.observation_space = spaces.Box(self.obs_builder.low, self.obs_builder.high, dtype=np.float32)
        self._done = True
        self._rows = None
        self._targets = None
        self._tips = {}          # id(Problem) -> (Problem, its path's Tips): tip_for once per world and waypoint

    def _render_joints(self):
        if self._rows is not None:
            return np.array(self._rows, float)
        return self.problem.start()

    # ------------------------------------------------------------------ observation
    def _observe(self):
        prev = None if self._prev is None else PathPrevious(self._prev, self._prev_dist, self._prev_br)
        return self.obs_builder.build(self.problem, self._targets, self._t, prev, ended=self._done)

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
        got = self._tips.get(id(prob))
        if got is None or got[0] is not prob:
            if len(self._tips) >= _TIPS_KEPT:
                self._tips.clear()
            got = self._tips[id(prob)] = (prob, [prob.tip_for(T) for T in world.path])
        self._targets = got[1]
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
        """Place O_{n-2}..O_1 for the current waypoint (gsj_env.pathobs.place_waypoint) and measure the
        links in the order they are fixed (Problem.segment_clearance, counted), stopping at the first
        collision (the joints below it then count as unplaced). Returns the rows, the clearances (NaN: not
        measured) and why it stopped early ("collision", "dead_end"; "" when complete)."""
        n = self._n
        prob = self.problem
        tip = self._targets[self._t]
        prob.use_tip(tip)
        rows, dead = place_waypoint(self.consts, tip, acts, self._prev)
        clear = [math.nan] * n
        clear[n - 1] = prob.tip_clearance
        hit = 0
        if clear[n - 1] <= COLLISION_TOL:
            hit = n - 1
        else:
            for i in range(n - 2, dead, -1):
                joint = rows[i]
                if i == 1:
                    clear[1] = prob.segment_clearance(joint, rows[2], 2)
                    clear[0] = prob.segment_clearance(rows[0], joint, 1) if clear[1] > COLLISION_TOL else math.nan
                    if clear[1] <= COLLISION_TOL or clear[0] <= COLLISION_TOL:
                        hit = 1
                        break
                else:
                    clear[i] = prob.segment_clearance(joint, rows[i + 1], i + 1)
                    if clear[i] <= COLLISION_TOL:
                        hit = i
                        break
        if hit:
            nan = (math.nan, math.nan, math.nan)
            rows = [rows[0]] + [nan] * (hit - 1) + rows[hit:]
        self._rows = rows
        if hit:
            return rows, clear, "collision"
        return rows, clear, "dead_end" if dead else ""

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
        elif self.max_joint_step is not None and cont > self.max_joint_step:      # (NaN at the first waypoint)
            reason = "joint_step"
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
