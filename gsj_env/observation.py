"""The TunnelReach observation: what the arm knows before placing section i, in the placement frame.

Placement frame at P1 = O_{i+1} (gsj_env.geometry): e1 = (O_{i+1} - O_{i+2}) / l_{i+2} continues the arm
inwards, e2 points towards the base (the part of O_0 - O_{i+1} orthogonal to e1), e3 = e1 x e2. The
joint being placed lies at bend theta from e1 and at angle phi from e2 about it (branch True is the
e3 <= 0 side). Lengths are divided by the chain's reach R = sum l_k.

Layout (float32; N = n, S = n - 2 sections; size S + 4N + 22 + F = 58 for n = 5; the slices are in
:attr:`ReachObservation.blocks`). Version :data:`OBS_VERSION`. The observation needs no collision query
(only rays), so a policy decides without any (docs/env.md).

====================  =====  ==========================================================================
block                 size   content (bounds)
====================  =====  ==========================================================================
section               S      one-hot of the section to place, index n-2-i; all 0 once the episode ended
base_local            3      O_0 - O_{i+1} in the frame, / R                                   [-2, 2]
approach_local        3      the target approach a_n in the frame                              [-1, 1]
joints_local          3N     O_1..O_n - O_{i+1} in the frame / R, 0 where not placed           [-2, 2]
placed                N      1 where O_k is placed                                              [0, 1]
interval              2      theta_lo, theta_hi of the admissible bend / the bend cone          [0, 1]
reach                 2      |O_{i+1}| / (l_1 + ... + l_{i+1}),  A / pi (A = angle(e1, O_0 - O_{i+1}))  [0, 2]
target_base           6      p_n / R and a_n in the base frame                                 [-2, 2]
frame_base            6      e1 and e2 in the base frame (relates the frame to the joint box)  [-1, 1]
rays                  F      hit fractions (1 = nothing within the ray) of the ray fans        [0, 1]
====================  =====  ==========================================================================

Rays (``rays`` block, F = 1 + 6 + 6 = 13): from P1 along e1 and at polar angles 20 and 40 deg from e1
(6 azimuths each, the first along e2), length 1.2 l_{i+1} (the link and its envelope): they cover the
bend cone where the next link goes (34.8 deg for the paper's arm) and see the walls beyond it. Rays
are the largest part of a step's cost (docs/env.md), hence only 13. (``FAN_B``, rays from the
straight-ahead point, is empty by default: too expensive for what it adds.) They sense the walls around where
the remaining joints go, in the frame of the decision (a prototype learned faster in such a local frame:
issue 4). When an episode ends the env returns its last observation with the section and interval
blocks 0 and the rays 1 (``build(..., done=True)`` gives the same blocks for the final state).
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

__all__ = ["ReachObservation", "ArmObservation", "fan_directions", "OBS_VERSION", "LAYOUTS", "layout"]

#: version of the observation layout the environments build by default (and of the action mapping it goes
#: with): a model trained on one version is not valid for another. 1: :class:`ReachObservation` (58 values
#: for n = 5, its size grows with n); 2: :class:`ArmObservation` (the same size for every n).
OBS_VERSION = 2

#: (polar angle deg, number of azimuths) of fan A and fan B
FAN_A = ((0.0, 1), (20.0, 6), (40.0, 6))
FAN_B = ()
RAY_A = 1.2
RAY_B = 0.6


def fan_directions(fan) -> list:
    """Unit directions of a ray fan in the placement frame.

    Parameters
    ----------
    fan : sequence of (float, int)
        ((polar angle from e1 in degrees, number of azimuths), ...); azimuth 0 along e2.

    Returns
    -------
    list of tuple of float
        (c1, c2, c3) components along e1, e2, e3, fan by fan.
    """
    out = []
    for polar, count in fan:
        a = math.radians(polar)
        for k in range(count):
            w = 2 * math.pi * k / count
            out.append((math.cos(a), math.sin(a) * math.cos(w), math.sin(a) * math.sin(w)))
    return out


class ReachObservation:
    """Builds the observation vector (module doc) for a chain.

    Parameters
    ----------
    consts : gsj_env.problem.ChainConstants
        The chain's numbers.

    Attributes
    ----------
    space : gymnasium.spaces.Box
        The observation space (float32, bounds of the module doc).
    blocks : dict of str to slice
        Where each block of the module doc lies in the vector.
    size : int
        The vector's length.
    version : int
        1.
    """

    version = 1

    def __init__(self, consts):
        self.consts = consts
        n = consts.n
        self.n = n
        self.S = n - 2
        self.dirs_a = fan_directions(FAN_A)
        self.dirs_b = fan_directions(FAN_B)
        self.n_rays = len(self.dirs_a) + len(self.dirs_b)
        blocks = [("section", self.S, 0.0, 1.0), ("base_local", 3, -2.0, 2.0), ("approach_local", 3, -1.0, 1.0),
                  ("joints_local", 3 * n, -2.0, 2.0), ("placed", n, 0.0, 1.0), ("interval", 2, 0.0, 1.0),
                  ("reach", 2, 0.0, 2.0), ("target_base", 6, -2.0, 2.0),
                  ("frame_base", 6, -1.0, 1.0), ("rays", self.n_rays, 0.0, 1.0)]
        self.blocks, self.size, self.low, self.high = _bounds(blocks)
        self.space = spaces.Box(self.low, self.high, dtype=np.float32)

    def ended(self, obs: np.ndarray) -> np.ndarray:
        """A copy of ``obs`` as an ended episode shows it: the section and interval blocks 0, the rays 1.

        Parameters
        ----------
        obs : numpy.ndarray
            An observation of this layout.

        Returns
        -------
        numpy.ndarray
        """
        return _ended(obs, self.blocks, "section")

    def build(self, problem, section: int, rows, iv=None, done: bool = False) -> np.ndarray:
        """The observation before placing ``section``.

        Parameters
        ----------
        problem : gsj_env.problem.Problem
            Gives the target (``problem.tip``) and casts the rays (``problem.rays``, counted).
        section : int
            The section to place next, n-2..1.
        rows : sequence of tuple of float
            n+1 joint centres (x, y, z), NaN where not placed.
        iv : gsj_env.geometry.Interval, optional
            The section's admissible interval if already computed.
        done : bool
            The episode has ended: section and interval blocks 0, rays 1 (none cast).

        Returns
        -------
        numpy.ndarray
            (size,) float32, clipped to the bounds of ``space``.
        """
        c = self.consts
        n = self.n
        inv_r = 1.0 / c.reach
        if done:
            sec = max(section, 1)
        else:
            sec = section
        p1, p2 = rows[sec + 1], rows[sec + 2]
        if iv is None:
            iv = c.interval(sec, p1, p2)
        e1, e2, e3, Q, cosA, sinA = iv.frame
        out = [0.0] * self.S
        if not done:
            out[n - 2 - section] = 1.0
        x0, y0, z0 = p1
        a1, a2, a3 = e1[0] * inv_r, e1[1] * inv_r, e1[2] * inv_r
        b1, b2, b3 = e2[0] * inv_r, e2[1] * inv_r, e2[2] * inv_r
        c1, c2, c3 = e3[0] * inv_r, e3[1] * inv_r, e3[2] * inv_r
        out += (-(x0 * a1 + y0 * a2 + z0 * a3), -(x0 * b1 + y0 * b2 + z0 * b3), -(x0 * c1 + y0 * c2 + z0 * c3))
        tip = problem.tip
        an = tip.a_n
        out += (an[0] * e1[0] + an[1] * e1[1] + an[2] * e1[2], an[0] * e2[0] + an[1] * e2[1] + an[2] * e2[2],
                an[0] * e3[0] + an[1] * e3[1] + an[2] * e3[2])
        placed = []
        for k in range(1, n + 1):
            r = rows[k]
            if r[0] == r[0]:          # not NaN
                dx, dy, dz = r[0] - x0, r[1] - y0, r[2] - z0
                out += (dx * a1 + dy * a2 + dz * a3, dx * b1 + dy * b2 + dz * b3, dx * c1 + dy * c2 + dz * c3)
                placed.append(1.0)
            else:
                out += (0.0, 0.0, 0.0)
                placed.append(0.0)
        out += placed
        tmax = c.max_bend[sec + 1]
        if iv.ok and not done:
            out += (iv.theta_lo / tmax, iv.theta_hi / tmax)
        else:
            out += (0.0, 0.0)
        out += (Q / c.prefix_reach[sec + 1], math.atan2(sinA, cosA) / math.pi)
        pn = tip.p_n
        out += (pn[0] * inv_r, pn[1] * inv_r, pn[2] * inv_r, an[0], an[1], an[2])
        out += (e1[0], e1[1], e1[2], e2[0], e2[1], e2[2])
        if done:
            out += [1.0] * self.n_rays
        else:
            L = c.lengths[sec]
            la, lb = RAY_A * L, RAY_B * L
            # (frame components in locals: the same arithmetic, in the same order, as written out below)
            e1x, e1y, e1z = e1
            e2x, e2y, e2z = e2
            e3x, e3y, e3z = e3
            origins = [p1] * len(self.dirs_a)
            ends = [(x0 + la * (d1 * e1x + d2 * e2x + d3 * e3x),
                     y0 + la * (d1 * e1y + d2 * e2y + d3 * e3y),
                     z0 + la * (d1 * e1z + d2 * e2z + d3 * e3z)) for d1, d2, d3 in self.dirs_a]
            qb = (x0 + L * e1[0], y0 + L * e1[1], z0 + L * e1[2])
            for d1, d2, d3 in self.dirs_b:
                origins.append(qb)
                ends.append((qb[0] + lb * (d1 * e1[0] + d2 * e2[0] + d3 * e3[0]),
                             qb[1] + lb * (d1 * e1[1] + d2 * e2[1] + d3 * e3[1]),
                             qb[2] + lb * (d1 * e1[2] + d2 * e2[2] + d3 * e3[2])))
            out += problem.rays(origins, ends)
        obs = np.array(out, dtype=np.float32)
        np.maximum(obs, self.low, out=obs)
        np.minimum(obs, self.high, out=obs)
        return obs


def _ended(obs, blocks, first):
    """A copy of ``obs`` with blocks ``first`` and ``interval`` 0 and ``rays`` 1 (an ended episode)."""
    out = obs.copy()
    out[blocks[first]] = 0.0
    out[blocks["interval"]] = 0.0
    out[blocks["rays"]] = 1.0
    return out


def _bounds(blocks):
    """(blocks dict, size, low, high) of a list of (name, size, lo, hi)."""
    out, low, high, k = {}, [], [], 0
    for name, size, lo, hi in blocks:
        out[name] = slice(k, k + size)
        low += [lo] * size
        high += [hi] * size
        k += size
    return out, k, np.array(low, np.float32), np.array(high, np.float32)


#: ArmObservation: how many placed joints beyond O_{i+2} the window shows (O_{i+3} .. O_{i+2+WINDOW})
WINDOW = 3
#: ArmObservation: the section count that the ``progress`` block saturates at
MAX_SECTIONS = 16


class ArmObservation:
    """Observation version 2: the same size for every arm (n >= 3), for one policy on many arms.

    In the placement frame at P1 = O_{i+1} (the module doc). With L = l_{i+1} (the link being placed),
    R_i = l_1 + ... + l_{i+1} (the reach left from P1 to the base, the Eq. 11 bound's), R = sum l_k:

    ====================  =====  ======================================================================
    block                 size   content (bounds)
    ====================  =====  ======================================================================
    progress              4      min(i, 16) / 16; i == 1; i == 2; i == 3 (all 0 once ended)      [0, 1]
    base_local            3      O_0 - O_{i+1} in the frame / R_i                                 [-2, 2]
    approach_local        3      the target approach a_n in the frame                             [-1, 1]
    window                3W     O_{i+3} .. O_{i+2+W} - O_{i+1} in the frame / L, 0 beyond O_n    [-8, 8]
    window_mask           W      1 where that joint exists (index <= n)                            [0, 1]
    interval              2      theta_lo, theta_hi of the admissible bend / the bend cone        [0, 1]
    reach                 3      |O_{i+1}| / R_i; A / pi; |O_{i+1}| / (16 L)                      [0, 2]
    target_base           6      p_n / R and a_n in the base frame                                [-2, 2]
    frame_base            6      e1 and e2 in the base frame                                      [-1, 1]
    arm                   10     l_{i+2} / L, l_i / L, (R_i - L) / (i L) (mean of the links left),  [0, 4]
                                 delta / L, the bend cones of UJ i+2, UJ i+1 and their inscribed
                                 cones (rad), the base joint's inscribed cone (rad), the twist
                                 alpha_{i+1} (rad, |.|)
    rays                  F      the same fans as version 1, length 1.2 L (hit fractions)          [0, 1]
    ====================  =====  ======================================================================

    W = :data:`WINDOW` (3): 62 values. Lengths in the frame are scaled by the arm's own lengths, the
    angles are the arm's own (Eq. 11 cones, joint box), so the policy sees arms of any n and size alike.

    Parameters
    ----------
    consts : gsj_env.chainconsts.ChainConstants
        The chain's numbers.

    Attributes
    ----------
    space : gymnasium.spaces.Box
    blocks : dict of str to slice
    size : int
    version : int
        2.
    """

    version = 2

    def __init__(self, consts):
        self.consts = consts
        self.n = consts.n
        self.dirs_a = fan_directions(FAN_A)
        self.n_rays = len(self.dirs_a)
        W = WINDOW
        self.blocks, self.size, self.low, self.high = _bounds(
            [("progress", 4, 0.0, 1.0), ("base_local", 3, -2.0, 2.0), ("approach_local", 3, -1.0, 1.0),
             ("window", 3 * W, -8.0, 8.0), ("window_mask", W, 0.0, 1.0), ("interval", 2, 0.0, 1.0),
             ("reach", 3, 0.0, 2.0), ("target_base", 6, -2.0, 2.0), ("frame_base", 6, -1.0, 1.0),
             ("arm", 10, 0.0, 4.0), ("rays", self.n_rays, 0.0, 1.0)])
        self.space = spaces.Box(self.low, self.high, dtype=np.float32)

    def ended(self, obs: np.ndarray) -> np.ndarray:
        """A copy of ``obs`` as an ended episode shows it: the progress and interval blocks 0, the rays 1.

        Parameters
        ----------
        obs : numpy.ndarray
            An observation of this layout.

        Returns
        -------
        numpy.ndarray
        """
        return _ended(obs, self.blocks, "progress")

    def build(self, problem, section: int, rows, iv=None, done: bool = False) -> np.ndarray:
        """The observation before placing ``section`` (the same arguments as :meth:`ReachObservation.build`).

        Parameters
        ----------
        problem : gsj_env.problem.Problem
            Gives the target (``problem.tip``) and casts the rays (``problem.rays``, counted).
        section : int
            The section to place next, n-2..1.
        rows : sequence of tuple of float
            n+1 joint centres (x, y, z), NaN where not placed.
        iv : gsj_env.geometry.Interval, optional
            The section's admissible interval if already computed.
        done : bool
            The episode has ended: progress and interval blocks 0, rays 1 (none cast).

        Returns
        -------
        numpy.ndarray
            (size,) float32, clipped to the bounds of ``space``.
        """
        c = self.consts
        n = self.n
        sec = max(section, 1) if done else section
        p1, p2 = rows[sec + 1], rows[sec + 2]
        if iv is None:
            iv = c.interval(sec, p1, p2)
        e1, e2, e3, Q, cosA, sinA = iv.frame
        L = c.lengths[sec]
        inv_l = 1.0 / L
        r_left = c.prefix_reach[sec + 1]
        if done:
            out = [0.0, 0.0, 0.0, 0.0]
        else:
            out = [min(sec, MAX_SECTIONS) / MAX_SECTIONS, float(sec == 1), float(sec == 2), float(sec == 3)]
        x0, y0, z0 = p1
        e1x, e1y, e1z = e1
        e2x, e2y, e2z = e2
        e3x, e3y, e3z = e3
        s = 1.0 / r_left
        out += (-(x0 * e1x + y0 * e1y + z0 * e1z) * s, -(x0 * e2x + y0 * e2y + z0 * e2z) * s,
                -(x0 * e3x + y0 * e3y + z0 * e3z) * s)
        tip = problem.tip
        an = tip.a_n
        out += (an[0] * e1x + an[1] * e1y + an[2] * e1z, an[0] * e2x + an[1] * e2y + an[2] * e2z,
                an[0] * e3x + an[1] * e3y + an[2] * e3z)
        mask = []
        for k in range(sec + 3, sec + 3 + WINDOW):
            if k <= n:
                r = rows[k]
                dx, dy, dz = (r[0] - x0) * inv_l, (r[1] - y0) * inv_l, (r[2] - z0) * inv_l
                out += (dx * e1x + dy * e1y + dz * e1z, dx * e2x + dy * e2y + dz * e2z,
                        dx * e3x + dy * e3y + dz * e3z)
                mask.append(1.0)
            else:
                out += (0.0, 0.0, 0.0)
                mask.append(0.0)
        out += mask
        tmax = c.max_bend[sec + 1]
        if iv.ok and not done:
            out += (iv.theta_lo / tmax, iv.theta_hi / tmax)
        else:
            out += (0.0, 0.0)
        out += (Q / r_left, math.atan2(sinA, cosA) / math.pi, Q * inv_l / MAX_SECTIONS)
        inv_r = 1.0 / c.reach
        pn = tip.p_n
        out += (pn[0] * inv_r, pn[1] * inv_r, pn[2] * inv_r, an[0], an[1], an[2])
        out += (e1x, e1y, e1z, e2x, e2y, e2z)
        cs = c.twists_cs[sec]
        out += (c.lengths[sec + 1] * inv_l, c.lengths[sec - 1] * inv_l, (r_left - L) * inv_l / sec,
                c.chain.link_radius * inv_l, tmax, c.max_bend[sec], c.inscribed[sec + 1], c.inscribed[sec],
                c.inscribed[0], abs(math.atan2(cs[1], cs[0])))
        if done:
            out += [1.0] * self.n_rays
        else:
            la = RAY_A * L
            ends = [(x0 + la * (d1 * e1x + d2 * e2x + d3 * e3x),
                     y0 + la * (d1 * e1y + d2 * e2y + d3 * e3y),
                     z0 + la * (d1 * e1z + d2 * e2z + d3 * e3z)) for d1, d2, d3 in self.dirs_a]
            out += problem.rays([p1] * len(ends), ends)
        obs = np.array(out, dtype=np.float32)
        np.maximum(obs, self.low, out=obs)
        np.minimum(obs, self.high, out=obs)
        return obs


#: observation version -> layout class
LAYOUTS = {1: ReachObservation, 2: ArmObservation}


def layout(version, consts):
    """The observation layout of ``version`` for a chain.

    Parameters
    ----------
    version : int or str
        A key of :data:`LAYOUTS` (a model's JSON stores it as a string).
    consts : gsj_env.chainconsts.ChainConstants

    Returns
    -------
    ReachObservation or ArmObservation

    Raises
    ------
    ValueError
        For an unknown version.
    """
    try:
        v = int(version)
    except (TypeError, ValueError):
        v = None
    if v not in LAYOUTS:
        raise ValueError(f"obs_version: expected one of {sorted(LAYOUTS)}, got {version!r}")
    return LAYOUTS[v](consts)
