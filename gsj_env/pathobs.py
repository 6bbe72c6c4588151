"""gsj/TunnelPath-v0's observation and action-to-joints map, outside the env.

The environment (gsj_env.envs.tunnel_path) and the learned path planners (agents.paths.policy,
policy_search) build the same observation and place the same joints from the same action through
this module, so a model sees in a planner exactly what it saw in training. Neither function makes a
collision query: :meth:`PathObservation.build` casts rays (counted in ``Problem.ray_count``),
:func:`place_waypoint` is geometry only (Eq. 7-11 through gsj_env.geometry).

The previous waypoint's state is a :class:`PathPrevious`: its joints O_0..O_n, distances (Eq. 10
order) and branches (Eq. 9).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import geometry as geo
from .chainconsts import ChainConstants
from .observation import fan_directions

__all__ = ["PathObservation", "PathPrevious", "place_waypoint", "previous_of", "LATERAL_RAYS", "RAY_LENGTH"]

#: lateral rays per reference joint
LATERAL_RAYS = 6
#: length of every lateral ray (base-frame units)
RAY_LENGTH = 1.0


class PathPrevious(NamedTuple):
    """The configuration of the previous waypoint as the observation and the branch rule read it.

    Attributes
    ----------
    rows : list of tuple of float
        n+1 joint centres O_0..O_n, each (x, y, z).
    distances : list of float
        2n-5 distances (Eq. 10 order).
    branches : list of bool
        n-2 branches (Eq. 9), section n-2 first.
    """
    rows: list
    distances: list
    branches: list


class PathObservation:
    """The observation of gsj/TunnelPath-v0 (the env's class doc has the table of blocks).

    Parameters
    ----------
    consts : gsj_env.chainconsts.ChainConstants
        The chain's constants (reach, the Eq. 11 distance bounds).

    Attributes
    ----------
    low, high : numpy.ndarray
        float32 bounds of every component (the observation is clipped to them).
    size : int
    """

    def __init__(self, consts: ChainConstants):
        n = consts.n
        self.n = n
        self.consts = consts
        S = n - 2
        blocks = [(1, 0.0, 1.0), (6, -2.0, 2.0), (3, -1.0, 1.0), (3 * (n - 1) + 1, -2.0, 2.0),
                  (2 * n - 5, -1.0, 2.0), (S, -1.0, 1.0), (LATERAL_RAYS * (n - 1), 0.0, 1.0)]
        low, high = [], []
        for size, lo, hi in blocks:
            low += [lo] * size
            high += [hi] * size
        self.low = np.array(low, np.float32)
        self.high = np.array(high, np.float32)
        self.size = len(low)
        b = consts.bounds
        self._dlo = [float(x) for x in b.lower]
        self._dspan = [max(float(h - l), 1e-9) for l, h in zip(b.lower, b.upper)]
        self._lat = [(d[1], d[2]) for d in fan_directions(((90.0, LATERAL_RAYS),))]

    def build(self, problem, targets: list, t: int, prev: PathPrevious | None, ended: bool = False) -> np.ndarray:
        """The observation before solving waypoint ``t``.

        Parameters
        ----------
        problem : gsj_env.Problem
            Its world is where the rays are cast (counted in ``problem.ray_count``); no collision query.
        targets : list of gsj_env.problem.Tip
            The path's waypoints (``Problem.tip_for``), W of them.
        t : int
            The waypoint about to be solved (clamped to W-1).
        prev : PathPrevious or None
            The previous waypoint's configuration (None at the first waypoint).
        ended : bool, default False
            The episode has ended: the ray block is all 1 (no ray cast).

        Returns
        -------
        numpy.ndarray
            (size,) float32, clipped to [low, high].
        """
        n = self.n
        inv_r = 1.0 / self.consts.reach
        W = len(targets)
        t = min(t, W - 1)
        tip = targets[t]
        pn, an = tip.p_n, tip.a_n
        out = [t / max(W - 1, 1), pn[0] * inv_r, pn[1] * inv_r, pn[2] * inv_r, an[0], an[1], an[2]]
        if t + 1 < W:
            q = targets[t + 1].p_n
            out += [(q[0] - pn[0]) * inv_r, (q[1] - pn[1]) * inv_r, (q[2] - pn[2]) * inv_r]
        else:
            out += [0.0, 0.0, 0.0]
        if prev is not None:
            rows = prev.rows
            for k in range(1, n):
                r = rows[k]
                out += [r[0] * inv_r, r[1] * inv_r, r[2] * inv_r]
            out.append(1.0)
            out += [(d - lo) / sp for d, lo, sp in zip(prev.distances, self._dlo, self._dspan)]
            out += [1.0 if b else -1.0 for b in prev.branches]
            refs = [rows[k] for k in range(0, n)]
        else:
            out += [0.0] * (3 * (n - 1) + 1)
            out += [0.0] * (2 * n - 5)
            out += [0.0] * (n - 2)
            p = tip.o_n1
            refs = [(p[0] * k / (n - 1), p[1] * k / (n - 1), p[2] * k / (n - 1)) for k in range(0, n)]
        if ended:
            out += [1.0] * (LATERAL_RAYS * (n - 1))
        else:
            out += problem.rays(*self._lateral_rays(refs))
        obs = np.array(out, np.float32)
        np.clip(obs, self.low, self.high, out=obs)
        return obs

    def _lateral_rays(self, refs):
        """Origins and ends of the LATERAL_RAYS rays perpendicular to each link refs[k-1] -> refs[k]
        around refs[k], k = 1..n-1."""
        origins, ends = [], []
        for k in range(1, self.n):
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
                ends.append((b[0] + RAY_LENGTH * (cw * u[0] + sw * v[0]), b[1] + RAY_LENGTH * (cw * u[1] + sw * v[1]),
                             b[2] + RAY_LENGTH * (cw * u[2] + sw * v[2])))
        return origins, ends


def place_waypoint(consts: ChainConstants, tip, acts, prev_rows=None) -> tuple:
    """The joints an action places for one waypoint (geometry only, no collision query).

    Section by section (i = n-2 .. 1) the triple ``acts[3k:3k+3]`` is mapped into the admissible interval
    of section i given O_{i+1}, O_{i+2} (Eq. 7-11, gsj_env.geometry.place). From the second waypoint on
    (``prev_rows`` given) the branch component follows the path by continuity (MATH.md: the +/- of Eq. 9
    is no continuous label along a path): ``>= 0`` picks the root nearest the previous O_i, ``< 0`` the
    other one; at the first waypoint it is gsj_core's branch (``>= 0``: True).

    Parameters
    ----------
    consts : gsj_env.chainconsts.ChainConstants
    tip : gsj_env.problem.Tip
        The waypoint (O_{n-1} and O_n come from it, Eq. 4).
    acts : sequence of float
        3 (n-2) components, already in [-1, 1].
    prev_rows : sequence of sequence of float, optional
        The previous waypoint's O_0..O_n.

    Returns
    -------
    tuple
        (rows, dead_end): rows the n+1 joint centres as (x, y, z) Python floats, the unplaced ones NaN;
        ``dead_end`` the section whose admissible interval is empty (its joint and those below unplaced),
        or 0 when every joint is placed.
    """
    n = consts.n
    nan = (math.nan, math.nan, math.nan)
    rows = [nan] * (n + 1)
    rows[0] = (0.0, 0.0, 0.0)
    rows[n - 1] = tip.o_n1
    rows[n] = tip.p_n
    for k, i in enumerate(range(n - 2, 0, -1)):
        iv = consts.interval(i, rows[i + 1], rows[i + 2])
        if not iv.ok:
            return rows, i
        a0, a1, a2 = float(acts[3 * k]), float(acts[3 * k + 1]), float(acts[3 * k + 2])
        if prev_rows is None:
            rows[i] = geo.place(iv, a0, a1, a2)[0]
        else:
            j_pos, theta, phi, _ = geo.place(iv, a0, a1, 1.0)
            j_neg = geo.place_theta_phi(iv, theta, -phi)
            p = prev_rows[i]
            near_pos = math.dist(j_pos, p) <= math.dist(j_neg, p)
            rows[i] = (j_pos if near_pos else j_neg) if a2 >= 0.0 else (j_neg if near_pos else j_pos)
    return rows, 0


def previous_of(rows) -> PathPrevious:
    """The :class:`PathPrevious` of a complete configuration: its distances and branches read off the
    joints (gsj_env.geometry.section_distances, Eq. 10 order; l_{O,1} dropped, it is l_1).

    Parameters
    ----------
    rows : sequence of sequence of float
        n+1 joint centres O_0..O_n, every row placed.

    Returns
    -------
    PathPrevious
    """
    rows = [tuple(float(x) for x in r) for r in rows]
    n = len(rows) - 1
    dist, br = [], []
    for i in range(n - 2, 0, -1):
        l_v, l_O, branch = geo.section_distances(rows[i], rows[i + 1], rows[i + 2])
        dist.append(l_v)
        if i > 1:
            dist.append(l_O)
        br.append(bool(branch))
    return PathPrevious(rows, dist, br)
