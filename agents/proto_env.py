"""EXPERIMENTAL prototype of a learning-friendly TunnelReach (not shipped; see docs/training.md).

While gsj_env's TunnelReach is being written, this env (built only from gsj_env's finished parts: the
procedural tunnels, the pybullet Sim, the placement geometry) is where observation and reward designs
are measured. Whatever works here is requested from gsj_env (docs/planners_needs.md, "training"); the
shipped policy trains on the registered env.

One episode = one world; steps = sections i = n-2 .. 1; action (3,) in [-1, 1] as gsj_env's mapping.
Observation (all in the placement frame e1, e2, e3 at O_{i+1}; see geometry.placement_frame):
  [0 : n-2]            section one-hot
  [+5]                 theta_lo/theta_max, theta_hi/theta_max, Q / (l_1 + .. + l_{i+1}), cos A, sin A
  [+3]                 approach vector a_n in the frame
  [+R]                 ray hit fractions from O_{i+1}: e1 and rings of 8 at theta_max/2, theta_max (17),
                       length ``ray_len`` x l_{i+1}, and 8 more at 1.6 theta_max
  [+n]                 bends placed so far / theta_max (0 where not placed)
  [+2*G]               look-ahead on the joint box at the last section: for G values of a0 and both
                       branches, the box excess of the completed arm (/ limit), 0 elsewhere
Reward: +1 success; collision -1 (terminates); dead end -1; outside the box -0.5 - excess/limit;
plus ``clearance_reward`` * min(clearance, cap)/cap per placement.
"""

from __future__ import annotations

import math
import pickle
import os

import gymnasium as gym
import numpy as np

from gsj_core import Chain, angles_from_joints, distance_bounds
from gsj_env import geometry as geo
from gsj_env.sim import Sim

__all__ = ["ProtoReach", "world_cache"]

G_LOOK = 5


def world_cache(family: str, split: str, count: int, path: str | None = None, chain=None):
    """``count`` worlds of (family, split), built once and pickled to ``path``."""
    from gsj_env.worlds.tunnel import build_tunnel

    chain = chain or Chain.paper()
    if path and os.path.isfile(path):
        with open(path, "rb") as fh:
            ws = pickle.load(fh)
        if len(ws) >= count:
            return ws[:count]
    ws = [build_tunnel(chain, family, split, i) for i in range(count)]
    if path:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as fh:
            pickle.dump(ws, fh)
    return ws


def _ray_dirs():
    """Unit directions (in the placement frame) as (c_theta_frac, azimuth) pairs."""
    dirs = [(0.0, 0.0)]
    for frac in (0.5, 1.0, 1.6):
        for k in range(8):
            dirs.append((frac, 2 * math.pi * k / 8))
    return dirs


class ProtoReach(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, worlds=None, cache: str = "runs/cache/train_2000.pkl", count: int = 2000,
                 family: str = "train", split: str = "train", ordered: bool = False, clearance_reward: float = 0.1,
                 cap: float = 0.1, ray_len: float = 1.5, lookahead: bool = True, pool: int = 32,
                 refresh: int = 1500):
        self.chain = Chain.paper()
        self.worlds = worlds if worlds is not None else world_cache(family, split, count, cache, self.chain)
        self.ordered = ordered
        self.clearance_reward = clearance_reward
        self.cap = cap
        self.ray_len = ray_len
        self.lookahead = lookahead
        ch = self.chain
        self.n = ch.n
        self.sections = tuple(range(ch.n - 2, 0, -1))
        self.bounds = distance_bounds(ch)
        self.dirs = _ray_dirs()
        self.obs_dim = (ch.n - 2) + 5 + 3 + len(self.dirs) + ch.n + 2 * G_LOOK
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.sim = Sim(ch)
        self._loaded = {}
        self._t = 0
        self.pool, self.refresh = pool, refresh
        self._pool = None
        self._eps = 0
        self.lim = float(np.min(np.abs(np.concatenate([ch.beta_lo, ch.beta_hi, ch.gamma_lo, ch.gamma_hi]))))

    def close(self):
        self.sim.close()

    # ---------------------------------------------------------------- world
    def _activate(self, k):
        if k not in self._loaded:
            if len(self._loaded) >= 2 * self.pool + 8:
                self.sim.clear()
                self._loaded = {}
            self._loaded[k] = self.sim.load(self.worlds[k])
        self.sim.activate(self._loaded[k])

    def _interval(self, s, J):
        ch = self.chain
        if s == 1:
            return geo.section_interval(1, J[2], J[3], ch.lengths[1], ch.lengths[2], ch.max_bend[2], 0, 0, ch.lengths[0])
        return geo.section_interval(s, J[s + 1], J[s + 2], ch.lengths[s], ch.lengths[s + 1], ch.max_bend[s + 1],
                                    self.bounds.lO_min[s], self.bounds.lO_max[s])

    def _place(self, s, J, a):
        iv = self._interval(s, J)
        if not iv.ok:
            return None
        a = np.clip(a, -1, 1)
        p, theta, phi, br = geo.place(iv, float(a[0]), float(a[1]), float(a[2]))
        return np.array(p)

    # ---------------------------------------------------------------- obs
    def observe(self, s, J):
        ch = self.chain
        iv = self._interval(s, J)
        e1, e2, e3, Q, cosA, sinA = iv.frame if iv.frame else (None,) * 6
        e1, e2, e3 = np.array(e1), np.array(e2), np.array(e3)
        tmax = ch.max_bend[s + 1]
        o = []
        oh = np.zeros(ch.n - 2)
        oh[ch.n - 2 - s] = 1
        o += list(oh)
        reach = ch.lengths[: s + 1].sum()
        o += [iv.theta_lo / tmax if iv.ok else -1, iv.theta_hi / tmax if iv.ok else -1, Q / reach, cosA, sinA]
        a_n = self.target[:3, 2]
        o += [a_n @ e1, a_n @ e2, a_n @ e3]
        p1 = J[s + 1]
        L = ch.lengths[s] * self.ray_len
        ends = []
        for frac, az in self.dirs:
            th = frac * tmax
            d = math.cos(th) * e1 + math.sin(th) * (math.cos(az) * e2 + math.sin(az) * e3)
            ends.append(p1 + L * d)
        o += self.sim.rays([p1] * len(ends), ends)
        bends = np.zeros(ch.n)
        for k in range(1, ch.n):     # bend at UJ k+1, at O_k
            if np.all(np.isfinite(J[k - 1:k + 2])):
                bends[k] = geo.bend_angle(J[k - 1], J[k], J[k + 1]) / ch.max_bend[k]
        o += list(bends)
        look = np.zeros(2 * G_LOOK)
        if s == 1 and self.lookahead and iv.ok:
            acts = [(a0, 0.0, br) for br in (1.0, -1.0) for a0 in np.linspace(-1, 1, G_LOOK)]
            full = np.repeat(J[None], len(acts), 0)
            for m, a in enumerate(acts):
                full[m, 1] = geo.place(iv, *a)[0]
            beta, gamma = angles_from_joints(ch, full)
            exc = np.maximum(0, np.maximum(np.abs(beta), np.abs(gamma)) - self.lim).max(axis=1)
            look = exc / self.lim
        o += list(look)
        return np.asarray(o, np.float32)

    # ---------------------------------------------------------------- gym
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if self.ordered:
            k = self._t % len(self.worlds)
            self._t += 1
        else:
            if self._pool is None or self._eps >= self.refresh:
                self._pool = self.np_random.integers(len(self.worlds), size=self.pool)
                self._eps = 0
            self._eps += 1
            k = int(self._pool[int(self.np_random.integers(self.pool))])
        self._activate(k)
        w = self.worlds[k]
        self.world = w
        self.target = w.target
        ch = self.chain
        J = np.full((ch.n + 1, 3), np.nan)
        J[0] = 0
        J[ch.n] = w.target[:3, 3]
        J[ch.n - 1] = w.target[:3, 3] - ch.lengths[-1] * w.target[:3, 2]
        self.J = J
        self.k = 0
        return self.observe(self.sections[0], J), {}

    def step(self, action):
        s = self.sections[self.k]
        ch = self.chain
        p = self._place(s, self.J, np.asarray(action, float))
        if p is None:
            return np.zeros(self.obs_dim, np.float32), -1.0, True, False, {"is_success": False, "dead_end": True}
        J = self.J.copy()
        J[s] = p
        self.J = J
        c = self.sim.segment_clearance(J[s], J[s + 1], ch.lengths[s])
        if s == 1:
            c = min(c, self.sim.segment_clearance(J[0], J[1], ch.lengths[0]))
        if c <= 0:
            return np.zeros(self.obs_dim, np.float32), -1.0, True, False, {"is_success": False, "collision": True}
        r = self.clearance_reward * min(c, self.cap) / self.cap
        if s == 1:
            beta, gamma = angles_from_joints(ch, J)
            within = bool(ch.within_limits(beta, gamma))
            exc = float(max(0.0, np.max(np.maximum(np.abs(beta), np.abs(gamma))) - self.lim))
            r += 1.0 if within else (-0.5 - exc / self.lim)
            return np.zeros(self.obs_dim, np.float32), r, True, False, {"is_success": within, "limit_excess": exc}
        self.k += 1
        return self.observe(self.sections[self.k], J), r, False, False, {}


gym.register("gsjproto/ProtoReach-v0", entry_point="agents.proto_env:ProtoReach")
