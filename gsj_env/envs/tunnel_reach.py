"""gsj/TunnelReach-v0: reach one target deep in a narrow space by choosing the closed form's distances.

The dynamics are the paper's closed-form inverse kinematics (Lou et al. 2021): the target fixes the tip
link (Eq. 4), and each step places one joint centre from the tip inwards, section i = n-2 down to 1
(Eq. 7-9), until the arm reaches the base. pybullet measures the clearance of every link as soon as
both its ends are known.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from gsj_core import Chain

from .. import geometry as geo
from ..observation import OBS_VERSION, layout
from ..sim import COLLISION_TOL
from ._base import ENV_MARGIN, TunnelEnvBase, clip_action, parse_action, reward_weights

__all__ = ["TunnelReachEnv", "DEFAULT_REWARD"]

#: reward weights (see the class doc); pass ``reward={...}`` to change any of them
DEFAULT_REWARD = {"clearance": 0.1, "clearance_ref": 0.05, "bend": 0.1, "collision": 1.0, "dead_end": 1.0,
                  "success": 1.0, "limits": 0.5, "limits_ref": 0.1, "invalid_action": 1.0}

#: the keys of info, in order (TunnelReachEnv._info)
_INFO_KEYS = ("is_success", "termination_reason", "section", "min_clearance", "clearance", "joints", "placed",
              "action_clipped", "action_excess", "reward_terms", "world", "queries", "beta", "gamma", "distances",
              "branches", "roll_error", "within_limits", "collision_free", "position_error", "approach_error",
              "limit_excess")
#: the key of the first observation and interval in the target's memo (gsj_env.problem.Tip.memo)
_FIRST = "tunnel_reach.first"


class TunnelReachEnv(TunnelEnvBase):
    """Place the joints of an n-UJ arm, tip first, so that it reaches the target without touching walls.

    **Episode.** reset() picks a world (see gsj_env.envs._base) and its target; link n is fixed by it.
    Each step places the joint of the current section i (n-2, ..., 1), so an episode has n-2 steps unless
    it ends early. It ends (``terminated``) when the arm is complete, when a link collides, when no
    admissible placement is left for the next section (a dead end), or on an invalid action. There is
    no truncation.

    **Action** ``Box(-1, 1, (3,), float32)``, the distances of the section (gsj_env.geometry.place):

    - ``a[0]``: l_{v,i+1} inside its admissible interval, linearly in the bend angle theta at O_{i+1}
      (-1: the straightest, largest l_v; +1: the most bent allowed). The interval is the Eq. (11) bend
      cone intersected with the l_v for which an admissible l_O exists, so the spheres never miss.
    - ``a[1]``: l_{O,i} inside its admissible interval (gsj_core.lO_interval), linearly in the angle |phi|
      on the placing circle (-1: nearest the base). Ignored for section 1 (l_{O,1} = l_1).
    - ``a[2] >= 0``: branch True (gsj_core's convention: O_i . (O_{i+1} x O_{i+2}) >= 0).

    Components outside [-1, 1] are clipped and reported (``info["action_clipped"]``,
    ``info["action_excess"]``). An action with NaN/inf or of the wrong shape ends the episode
    (``termination_reason = "invalid_action"``, reward ``-invalid_action``), it never raises.

    **Observation** ``Box(float32)``: gsj_env.observation (the section, the target, the joints placed so
    far and rays sensing the walls, in the placement frame; layout in that module and docs/env.md). When
    the episode ends, the last observation with the section and interval blocks 0 and the rays 1.

    **Reward** (weights in ``DEFAULT_REWARD``; c = clearance of the links a step fixes, from pybullet):

    - each placement: ``+clearance * min(c, clearance_ref) / clearance_ref`` (c <= clearance_ref
      pays proportionally, up to 0.1 per step) ``- bend * min(e, 1)``, e the excess of the bend at the
      new joint(s) beyond the inscribed cone of the joint box, as a fraction of the way to the bend cone
      (a bend inside the inscribed cone can never violate the box; the l_v bound keeps every bend inside
      the cone, the base joint's excepted);
    - a collision (c <= gsj_env.sim.COLLISION_TOL): ``-collision`` instead, and the episode ends;
    - a dead end after the placement: ``-dead_end`` added, and the episode ends;
    - the arm complete: ``+success`` if it is within the joint box (and collision-free), else
      ``-limits * (1 + min(1, x / limits_ref)) / 2`` with x the largest excess over the box (rad).

    **info** (every step; no NaN, so that seeded replays compare equal): ``is_success`` (complete,
    collision-free, within the box, target position and approach met; the roll is not controlled, see
    ``roll_error``), ``termination_reason`` ("" while running, "complete", "collision", "dead_end",
    "invalid_action"), ``section`` (the section to place next, 0 when over), ``min_clearance`` (over the
    links measured so far), ``clearance`` (n,) (inf: not measured yet), ``joints`` (n+1, 3) and ``placed``
    (n+1,) bool (unplaced rows are 0), ``distances`` (2n-5,) (0: unknown), ``branches`` (n-2,) int8
    (1/0, -1 unknown); once the arm is complete also ``beta``/``gamma`` (n,), ``roll_error``,
    ``within_limits``, ``position_error``, ``approach_error``, ``limit_excess`` (None before);
    ``collision_free``,
    ``action_clipped``, ``action_excess``, ``reward_terms``, ``world`` (name), ``queries`` (link
    clearances the episode used: the tip link's is computed once per target and reused).

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        Any n >= 3 (default the world's, else the paper's arm).
    world, target, suite, family, pool_size, refresh_every, suite_order
        Where the worlds come from (gsj_env.envs._base: :class:`TunnelEnvBase`).
    render_mode : {None, "rgb_array", "human"}
        "rgb_array": the TinyRenderer, headless; "human": the pybullet GUI.
    margin : float
        The clearance query margin (default ENV_MARGIN).
    reward : dict of str to float, optional
        Weights replacing some of ``DEFAULT_REWARD``.
    render_size : tuple of int
        (width, height) of ``render()``.
    obs_version : int
        The observation layout (gsj_env.observation.LAYOUTS): 2 (default, :data:`OBS_VERSION`: the
        same size for every n) or 1 (the layout of the n = 5 model shipped before it).
    arms : str or dict or gsj_env.arms.ArmSampler, optional
        A distribution of arms for the training family (gsj_env.envs._base); needs ``obs_version`` 2.
    """

    def __init__(self, chain: Chain | None = None, world=None, target=None, suite: str | None = None,
                 family: str = "train", render_mode: str | None = None, margin: float = ENV_MARGIN,
                 pool_size: int = 16, refresh_every: int = 4000, suite_order: str = "random",
                 reward: dict | None = None, render_size: tuple = (480, 360), obs_version: int = OBS_VERSION,
                 arms=None):
        if arms is not None and obs_version != 2:
            raise ValueError(f"obs_version: arms need the layout of the same size for every n (2), got {obs_version!r}")
        self.obs_version = obs_version
        super().__init__(chain, world, target, suite, family, render_mode, margin, pool_size, refresh_every,
                         suite_order, render_size, arms)
        self.reward_weights = reward_weights(DEFAULT_REWARD, reward, positive=("clearance_ref", "limits_ref"))
        self.obs_spec = layout(obs_version, self.consts)
        self.observation_space = self.obs_spec.space
        self.action_space = spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
        n = self.chain.n
        self._n = n
        self._rows = None
        self._done = True

    # ------------------------------------------------------------------ helpers
    def _chain_changed(self):
        """A new arm (``arms``): its observation spec (the same space) and n."""
        self.obs_spec = layout(self.obs_version, self.consts)
        self._n = self.chain.n

    def _render_joints(self):
        return np.array(self._rows, float) if self._rows is not None else self.problem.start()

    def _info(self, reason, clipped=False, excess=0.0, terms=None, ev=None):
        """The info dict (class doc). No NaN anywhere (seeded replays must compare equal): unknown
        scalars are None, unmeasured clearances inf, unplaced joints 0 (see ``placed``), unknown
        distances 0 and branches -1. (Built in one dict literal with one pass over the clearances:
        it runs at every reset and step.)"""
        known = []
        clear = []
        for c in self._clear:
            if c == c:
                known.append(c)
                clear.append(c)
            else:
                clear.append(math.inf)
        mc = min(known) if known else None
        head = (ev is not None and ev.success, reason, self._section if not self._done else 0, mc,
                np.array(clear), self._joints.copy(), self._placed.copy(), bool(clipped), float(excess), terms or {},
                self.problem.world.name, len(known))
        if ev is not None:
            tail = (ev.beta, ev.gamma, ev.distances, ev.branches.astype(np.int8), float(ev.roll_error),
                    bool(ev.within_limits), bool(ev.collision_free), float(ev.position_error),
                    float(ev.approach_error), float(ev.limit_excess))
        else:
            tail = (None, None, self._dist.copy(), self._br.copy(), None, None,
                    None if mc is None or mc > COLLISION_TOL else False, None, None, None)
        return dict(zip(_INFO_KEYS, head + tail))

    def _record_joint(self, i, joint):
        """Place O_i in the rows and in the info arrays kept up to date step by step: joints, placed, and
        the section's distances and branch (gsj_env.geometry.section_distances); unknown ones stay 0 / -1."""
        r = self._rows
        r[i] = joint
        self._joints[i] = joint
        self._placed[i] = True
        k = self._n - 2 - i
        l_v, l_O, branch = geo.section_distances(joint, r[i + 1], r[i + 2])
        self._dist[2 * k] = l_v
        if i > 1:
            self._dist[2 * k + 1] = l_O
        self._br[k] = branch

    def _terminal_obs(self):
        """The observation returned when the episode ends: the last one with the section block 0 and the
        rays 1 (no rays cast), as gsj_env.observation documents for an ended episode."""
        return self.obs_spec.ended(self._last_obs)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        """Start an episode (gymnasium's API): pick a world (``options={"index": k}`` picks world k of a
        suite, or training world k), fix link n by its target.

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random``: the same seed, the same episode.
        options : dict, optional
            ``{"index": k}``.

        Returns
        -------
        tuple
            (observation, info) as the class doc describes.
        """
        prob = self._start_episode(seed, options)
        tip = prob.tip
        n = self._n
        nan = (math.nan, math.nan, math.nan)
        rows = [nan] * (n + 1)
        rows[0] = (0.0, 0.0, 0.0)
        rows[n - 1] = tip.o_n1
        rows[n] = tip.p_n
        self._rows = rows
        self._joints = np.zeros((n + 1, 3))
        self._joints[n - 1], self._joints[n] = rows[n - 1], rows[n]
        self._placed = np.zeros(n + 1, bool)
        self._placed[[0, n - 1, n]] = True
        self._dist = np.zeros(2 * n - 5)
        self._br = np.full(n - 2, -1, np.int8)
        tip_c = prob.tip_clearance            # computed once per target and reused
        self._clear = [math.nan] * n
        self._clear[n - 1] = tip_c
        self._section = n - 2
        self._done = False
        # the first observation and interval depend on the world and target only: kept in the target's
        # memo beside the tip clearance (read-only here)
        first = tip.memo.get(_FIRST)
        if first is None:
            iv = self.consts.interval(n - 2, rows[n - 1], rows[n])
            first = tip.memo[_FIRST] = (self.obs_spec.build(prob, n - 2, rows, iv), iv)
        self._last_obs, self._iv = first
        self._pending_dead = not self._iv.ok or tip_c <= COLLISION_TOL
        return first[0].copy(), self._info("")

    def step(self, action) -> tuple:
        """Place the joint of the current section (gymnasium's API; the class doc).

        Parameters
        ----------
        action : array_like
            (3,) in [-1, 1] (clipped and reported outside; NaN or a wrong shape ends the episode).

        Returns
        -------
        tuple
            (observation, reward, terminated, truncated (always False), info).
        """
        if self._done:
            raise RuntimeError("step: the episode has ended, call reset()")
        w = self.reward_weights
        acts, bad = parse_action(action, 3)
        if bad is not None:
            return self._end("invalid_action", -w["invalid_action"], {"invalid_action": -w["invalid_action"]},
                             invalid=bad)
        (a0, a1, a2), clipped, excess = clip_action(acts)
        if self._pending_dead:          # only for a world whose first section has no admissible placement
            return self._end("dead_end", -w["dead_end"], {"dead_end": -w["dead_end"]}, clipped, excess)
        c_new, bend = self._place(a0, a1, a2)
        if c_new <= COLLISION_TOL:
            return self._end("collision", -w["collision"], {"collision": -w["collision"]}, clipped, excess)
        reward, terms = self._placement_reward(c_new, bend)
        if self._section == 1:
            return self._complete(reward, terms, clipped, excess)
        return self._next_section(reward, terms, clipped, excess)

    # ------------------------------------------------------------------ the parts of a step
    def _place(self, a0, a1, a2):
        """Place O_i (gsj_env.geometry.place in the current interval) and measure the link(s) it fixes
        (links i+1, and link 1 after link 2 for section 1: Problem.segment_clearance, counted). Returns the
        clearance that decides the step (the smaller, or link 2's when it collides) and the bend excess
        (ChainConstants.bend_excess; for section 1 also at UJ 2 and at UJ 1 from the base z axis)."""
        prob = self.problem
        c = self.consts
        i = self._section
        rows = self._rows
        joint, theta, phi, branch = geo.place(self._iv, a0, a1, a2)
        self._record_joint(i, joint)
        bend = c.bend_excess(i + 1, theta)
        if i == 1:
            c2 = prob.segment_clearance(joint, rows[2], 2)
            c1 = prob.segment_clearance(rows[0], joint, 1) if c2 > COLLISION_TOL else math.nan
            self._clear[1] = c2
            self._clear[0] = c1
            c_new = c2 if c2 <= COLLISION_TOL else min(c1, c2)
            bend = max(bend, c.bend_excess(1, geo.bend_angle(rows[0], joint, rows[2])),
                       c.bend_excess(0, geo.bend_angle((0.0, 0.0, -1.0), rows[0], joint)))
        else:
            c_new = prob.segment_clearance(joint, rows[i + 1], i + 1)
            self._clear[i] = c_new
        return c_new, bend

    def _placement_reward(self, c_new, bend):
        """The reward of a placement that did not collide (class doc) and its terms."""
        w = self.reward_weights
        ref = w["clearance_ref"]
        terms = {"clearance": w["clearance"] * (c_new if c_new < ref else ref) / ref,
                 "bend": -w["bend"] * (bend if bend < 1.0 else 1.0)}
        return terms["clearance"] + terms["bend"], terms

    def _complete(self, reward, terms, clipped, excess):
        """The arm is complete: the verdict (Problem.evaluate_rows, no query) and the final reward."""
        w = self.reward_weights
        ev = self.problem.evaluate_rows(self._rows, self._clear)
        if ev.success:
            terms["success"] = w["success"]
        elif not ev.within_limits:
            x = ev.limit_excess / w["limits_ref"]
            terms["limits"] = -w["limits"] * (1.0 + (x if x < 1.0 else 1.0)) / 2.0
        reward += terms.get("success", 0.0) + terms.get("limits", 0.0)
        return self._end("complete", reward, terms, clipped, excess, ev)

    def _next_section(self, reward, terms, clipped, excess):
        """Move on to section i-1: its interval, a dead end if it is empty, else the next observation."""
        nxt = self._section - 1
        rows = self._rows
        iv = self.consts.interval(nxt, rows[nxt + 1], rows[nxt + 2])
        self._iv = iv
        self._section = nxt
        if not iv.ok:
            terms["dead_end"] = -self.reward_weights["dead_end"]
            return self._end("dead_end", reward - self.reward_weights["dead_end"], terms, clipped, excess)
        obs = self.obs_spec.build(self.problem, nxt, rows, iv)
        self._last_obs = obs
        return obs.copy(), reward, False, False, self._info("", clipped, excess, terms)

    def _end(self, reason, reward, terms, clipped=False, excess=0.0, ev=None, invalid=None):
        """The step that ends the episode: the terminal observation, ``terminated`` True."""
        self._done = True
        info = self._info(reason, clipped, excess, terms, ev)
        if invalid is not None:
            info["invalid_action"] = invalid
        return self._terminal_obs(), reward, True, False, info
