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
from typing import NamedTuple

from gymnasium import spaces
from numba import njit

__all__ = ["ReachObservation", "ArmObservation", "fan_directions", "OBS_VERSION", "LAYOUTS", "layout", "Packed",
           "observe_packed", "hits_into"]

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
        self._dirs_a = np.array(self.dirs_a, dtype=np.float64).reshape(-1, 3)
        self._dirs_b = np.array(self.dirs_b, dtype=np.float64).reshape(-1, 3)
        self._inv_r = 1.0 / consts.reach
        P = np.zeros((n - 1, 13))
        for sec in range(1, n - 1):
            P[sec, :3] = consts.lengths[sec], consts.max_bend[sec + 1], consts.prefix_reach[sec + 1]
        self._packed = Packed(1, self._inv_r, P, self._dirs_a, self._dirs_b, self.low, self.high,
                              self.blocks["rays"].start)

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

    def packed(self) -> "Packed":
        """This layout's numbers for compiled code (:func:`observe_packed`; built with the layout): per
        section L = l_{i+1}, the bend cone of UJ i+2 and l_1 + ... + l_{i+1}, the numbers every build uses."""
        return self._packed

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
        sec = max(section, 1) if done else section
        p1 = rows[sec + 1]
        if iv is None:
            iv = self.consts.interval(sec, p1, rows[sec + 2])
        (e1x, e1y, e1z), (e2x, e2y, e2z), (e3x, e3y, e3z), Q, cosA, sinA = iv.frame
        tip = problem.tip
        pn, an = tip.p_n, tip.a_n
        obs, origins, ends = _reach_kernel(
            np.array(rows, dtype=np.float64), section, sec, done, self.n, iv.ok, iv.theta_lo, iv.theta_hi, e1x,
            e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z, Q, cosA, sinA, pn[0], pn[1], pn[2], an[0], an[1], an[2],
            self._inv_r, *self._packed.P[sec, :3], self._dirs_a, self._dirs_b, self.low, self.high)
        if not done:
            _with_hits(obs[None], problem.rays(origins, ends), self._packed)
        return obs

    def build_many(self, problem, section: int, R, ok, table) -> np.ndarray:
        """:meth:`build` of B states of one section at once (none ended): the same observations, their rays
        cast in one ``problem.rays`` call.

        Parameters
        ----------
        problem : gsj_env.problem.Problem
        section : int
            The section to place next, n-2..1.
        R : numpy.ndarray
            (B, n+1, 3) joint centres, NaN where not placed.
        ok, table : numpy.ndarray
            The section's intervals in those states (``ChainConstants.intervals_many``).

        Returns
        -------
        numpy.ndarray
            (B, size) float32.
        """
        return _build_many(self._packed, self.n, problem, section, R, ok, table)


def _build_many(pk, n, problem, section, R, ok, table):
    """Either layout's ``build_many`` from its :class:`Packed` numbers: every row by :func:`observe_packed`
    in one compiled call, the rays cast in one ``problem.rays`` call."""
    tip = problem.tip
    obs, origins, ends = _packed_many(pk.kind, np.ascontiguousarray(R, dtype=np.float64), section, n, ok, table,
                                      np.array([*tip.p_n, *tip.a_n], dtype=np.float64), pk.inv_r, pk.P,
                                      pk.dirs_a, pk.dirs_b, pk.low, pk.high)
    return _with_hits(obs, problem.rays(origins, ends), pk)


def _with_hits(obs, hits, pk):
    """``obs`` (B, size; a view writes through) with the rays block set to ``hits`` (B * F, as cast):
    :func:`hits_into`."""
    hits_into(obs, pk.rays, np.asarray(hits, dtype=np.float64).reshape(-1), pk.low, pk.high)
    return obs


_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT)
def _in_frame(vx, vy, vz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """(v . a, v . b, v . c): a vector's components along three axes, each sum left to right."""
    return vx * ax + vy * ay + vz * az, vx * bx + vy * by + vz * bz, vx * cx + vy * cy + vz * cz


@njit(**_JIT)
def _interval_block(out, k, iv_ok, done, theta_lo, theta_hi, tmax):
    """The ``interval`` block at out[k:k+2] (0 for a dead end or an ended episode)."""
    if iv_ok and not done:
        out[k] = theta_lo / tmax
        out[k + 1] = theta_hi / tmax
    else:
        out[k] = 0.0
        out[k + 1] = 0.0


@njit(**_JIT)
def _base_blocks(out, k, pnx, pny, pnz, anx, any_, anz, inv_r, e1x, e1y, e1z, e2x, e2y, e2z):
    """The ``target_base`` and ``frame_base`` blocks at out[k:k+12]."""
    out[k] = pnx * inv_r
    out[k + 1] = pny * inv_r
    out[k + 2] = pnz * inv_r
    out[k + 3] = anx
    out[k + 4] = any_
    out[k + 5] = anz
    out[k + 6] = e1x
    out[k + 7] = e1y
    out[k + 8] = e1z
    out[k + 9] = e2x
    out[k + 10] = e2y
    out[k + 11] = e2z


@njit(**_JIT)
def _fan(origins, ends, j0, dirs, ox, oy, oz, length, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z):
    """Rays j0.. of a fan: from (ox, oy, oz), ``length`` along each of ``dirs`` (placement-frame components)."""
    for j in range(dirs.shape[0]):
        d1, d2, d3 = dirs[j, 0], dirs[j, 1], dirs[j, 2]
        r = j0 + j
        origins[r, 0], origins[r, 1], origins[r, 2] = ox, oy, oz
        ends[r, 0] = ox + length * (d1 * e1x + d2 * e2x + d3 * e3x)
        ends[r, 1] = oy + length * (d1 * e1y + d2 * e2y + d3 * e3y)
        ends[r, 2] = oz + length * (d1 * e1z + d2 * e2z + d3 * e3z)


@njit(**_JIT)
def _rays_and_clip(out, k, done, low, high):
    """The rays block from out[k] on (1 when ``done``, else 0 until the hits are written), and out[:k]
    clipped to [low, high] as np.maximum / np.minimum do (NaN stays NaN)."""
    for j in range(k, out.shape[0]):
        out[j] = 1.0 if done else 0.0
    for j in range(k):
        v = out[j]
        if v < low[j]:
            out[j] = low[j]
        elif v > high[j]:
            out[j] = high[j]


@njit(**_JIT)
def _reach_kernel(R, section, sec, done, n, iv_ok, theta_lo, theta_hi, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y,
                  e3z, Q, cosA, sinA, pnx, pny, pnz, anx, any_, anz, inv_r, L, tmax, prefix, dirs_a, dirs_b, low,
                  high):
    """:meth:`ReachObservation.build`'s arithmetic, value by value in the order of the module doc's table
    (the same float64s, so the same float32 observation): every block but the rays' hit fractions, clipped
    to [low, high], and the rays' origins and ends (fan A from P1, fan B from the straight-ahead point; 1
    in the rays block when ``done``, else 0 until the caller writes the hits)."""
    out = np.empty(low.shape[0], np.float32)
    S = n - 2
    for j in range(S):
        out[j] = 0.0
    if not done:
        out[n - 2 - section] = 1.0
    x0, y0, z0 = R[sec + 1, 0], R[sec + 1, 1], R[sec + 1, 2]
    a1, a2, a3 = e1x * inv_r, e1y * inv_r, e1z * inv_r
    b1, b2, b3 = e2x * inv_r, e2y * inv_r, e2z * inv_r
    c1, c2, c3 = e3x * inv_r, e3y * inv_r, e3z * inv_r
    k = S
    u1, u2, u3 = _in_frame(x0, y0, z0, a1, a2, a3, b1, b2, b3, c1, c2, c3)
    out[k], out[k + 1], out[k + 2] = -u1, -u2, -u3
    out[k + 3], out[k + 4], out[k + 5] = _in_frame(anx, any_, anz, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    k += 6
    m = k + 3 * n                      # the placed block
    for j in range(n):
        r = j + 1
        if R[r, 0] == R[r, 0]:         # not NaN
            out[k], out[k + 1], out[k + 2] = _in_frame(R[r, 0] - x0, R[r, 1] - y0, R[r, 2] - z0,
                                                       a1, a2, a3, b1, b2, b3, c1, c2, c3)
            out[m + j] = 1.0
        else:
            out[k], out[k + 1], out[k + 2] = 0.0, 0.0, 0.0
            out[m + j] = 0.0
        k += 3
    k = m + n
    _interval_block(out, k, iv_ok, done, theta_lo, theta_hi, tmax)
    out[k + 2] = Q / prefix
    out[k + 3] = math.atan2(sinA, cosA) / math.pi
    _base_blocks(out, k + 4, pnx, pny, pnz, anx, any_, anz, inv_r, e1x, e1y, e1z, e2x, e2y, e2z)
    k += 16
    FA = dirs_a.shape[0]
    origins = np.empty((FA + dirs_b.shape[0], 3))
    ends = np.empty_like(origins)
    _fan(origins, ends, 0, dirs_a, x0, y0, z0, RAY_A * L, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    _fan(origins, ends, FA, dirs_b, x0 + L * e1x, y0 + L * e1y, z0 + L * e1z, RAY_B * L, e1x, e1y, e1z, e2x, e2y,
         e2z, e3x, e3y, e3z)
    _rays_and_clip(out, k, done, low, high)
    return out, origins, ends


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
        self._dirs = np.array(self.dirs_a, dtype=np.float64)
        self._inv_r = 1.0 / consts.reach
        P = np.zeros((self.n - 1, 13))
        for sec in range(1, self.n - 1):
            L, r_left, tmax, arm = self._section_numbers(sec)
            P[sec, :3] = L, r_left, tmax
            P[sec, 3:] = arm
        self._packed = Packed(2, self._inv_r, P, self._dirs, np.zeros((0, 3)), self.low, self.high,
                              self.blocks["rays"].start)

    def _section_numbers(self, sec):
        """(L, R_i, the bend cone of UJ i+2, the ``arm`` block) of section ``sec`` (class doc)."""
        c = self.consts
        L = c.lengths[sec]
        inv_l = 1.0 / L
        r_left = c.prefix_reach[sec + 1]
        tmax = c.max_bend[sec + 1]
        cs = c.twists_cs[sec]
        arm = (c.lengths[sec + 1] * inv_l, c.lengths[sec - 1] * inv_l, (r_left - L) * inv_l / sec,
               c.chain.link_radius * inv_l, tmax, c.max_bend[sec], c.inscribed[sec + 1], c.inscribed[sec],
               c.inscribed[0], abs(math.atan2(cs[1], cs[0])))
        return L, r_left, tmax, np.array(arm, dtype=np.float64)

    def packed(self) -> "Packed":
        """This layout's numbers for compiled code (:func:`observe_packed`; built with the layout): per
        section L, R_i, the bend cone of UJ i+2 and the ``arm`` block (class doc), the numbers every build
        uses."""
        return self._packed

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
        """The observation before placing ``section``; the arguments' meanings are those of
        :meth:`ReachObservation.build` (with ``done`` the progress and interval blocks are 0, the rays 1).

        Parameters
        ----------
        problem : gsj_env.problem.Problem
        section : int
        rows : sequence of tuple of float
        iv : gsj_env.geometry.Interval, optional
        done : bool

        Returns
        -------
        numpy.ndarray
            (size,) float32, clipped to the bounds of ``space``.
        """
        sec = max(section, 1) if done else section
        p1 = rows[sec + 1]
        if iv is None:
            iv = self.consts.interval(sec, p1, rows[sec + 2])
        (e1x, e1y, e1z), (e2x, e2y, e2z), (e3x, e3y, e3z), Q, cosA, sinA = iv.frame
        p = self._packed.P[sec]
        L, r_left, tmax, arm = p[0], p[1], p[2], p[3:]
        tip = problem.tip
        pn, an = tip.p_n, tip.a_n
        obs, origins, ends = _arm_kernel(
            np.array(rows, dtype=np.float64), sec, done, self.n, iv.ok, iv.theta_lo, iv.theta_hi, e1x, e1y, e1z,
            e2x, e2y, e2z, e3x, e3y, e3z, Q, cosA, sinA, pn[0], pn[1], pn[2], an[0], an[1], an[2], self._inv_r, L,
            r_left, tmax, arm, self._dirs, self.low, self.high)
        if not done:
            _with_hits(obs[None], problem.rays(origins, ends), self._packed)
        return obs

    def build_many(self, problem, section: int, R, ok, table) -> np.ndarray:
        """:meth:`build` of B states of one section at once (none ended): the same observations, their rays
        cast in one ``problem.rays`` call (the arguments of :meth:`ReachObservation.build_many`).

        Returns
        -------
        numpy.ndarray
            (B, size) float32.
        """
        return _build_many(self._packed, self.n, problem, section, R, ok, table)


@njit(**_JIT)
def _arm_kernel(R, sec, done, n, iv_ok, theta_lo, theta_hi, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z, Q, cosA,
                sinA, pnx, pny, pnz, anx, any_, anz, inv_r, L, r_left, tmax, arm, dirs, low, high):
    """:meth:`ArmObservation.build`'s arithmetic, value by value in the same order (the same float64s, so the
    same float32 observation): every block but the rays' hit fractions, clipped to [low, high], and the
    rays' origins and ends ((F, 3) each; the rays' values 1 when ``done``, else 0 until the caller writes
    the hits)."""
    out = np.empty(low.shape[0], np.float32)
    if done:
        for j in range(4):
            out[j] = 0.0
    else:
        out[0] = (sec if sec < MAX_SECTIONS else MAX_SECTIONS) / MAX_SECTIONS
        out[1] = 1.0 if sec == 1 else 0.0
        out[2] = 1.0 if sec == 2 else 0.0
        out[3] = 1.0 if sec == 3 else 0.0
    x0, y0, z0 = R[sec + 1, 0], R[sec + 1, 1], R[sec + 1, 2]
    inv_l = 1.0 / L
    s = 1.0 / r_left
    u1, u2, u3 = _in_frame(x0, y0, z0, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    out[4], out[5], out[6] = -u1 * s, -u2 * s, -u3 * s
    out[7], out[8], out[9] = _in_frame(anx, any_, anz, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    k = 10
    m = k + 3 * WINDOW
    for j in range(WINDOW):
        r = sec + 3 + j
        if r <= n:
            out[k], out[k + 1], out[k + 2] = _in_frame((R[r, 0] - x0) * inv_l, (R[r, 1] - y0) * inv_l,
                                                       (R[r, 2] - z0) * inv_l, e1x, e1y, e1z, e2x, e2y, e2z,
                                                       e3x, e3y, e3z)
            out[m + j] = 1.0
        else:
            out[k], out[k + 1], out[k + 2] = 0.0, 0.0, 0.0
            out[m + j] = 0.0
        k += 3
    k = m + WINDOW
    _interval_block(out, k, iv_ok, done, theta_lo, theta_hi, tmax)
    out[k + 2] = Q / r_left
    out[k + 3] = math.atan2(sinA, cosA) / math.pi
    out[k + 4] = Q * inv_l / MAX_SECTIONS
    _base_blocks(out, k + 5, pnx, pny, pnz, anx, any_, anz, inv_r, e1x, e1y, e1z, e2x, e2y, e2z)
    k += 17
    for j in range(arm.shape[0]):
        out[k + j] = arm[j]
    k += arm.shape[0]
    origins = np.empty((dirs.shape[0], 3))
    ends = np.empty_like(origins)
    _fan(origins, ends, 0, dirs, x0, y0, z0, RAY_A * L, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    _rays_and_clip(out, k, done, low, high)
    return out, origins, ends


class Packed(NamedTuple):
    """A layout's numbers for compiled code (``ReachObservation.packed``, ``ArmObservation.packed``): the
    arguments of :func:`observe_packed` and :func:`hits_into` that depend on the chain only."""

    kind: int                #: the layout's version (1 or 2)
    inv_r: float             #: 1 / the chain's reach
    P: np.ndarray            #: (n-1, 13) per section (row i) the numbers its build passes, row 0 unused
    dirs_a: np.ndarray       #: (F_A, 3) fan A's directions
    dirs_b: np.ndarray       #: (F_B, 3) fan B's (layout 1; empty for 2)
    low: np.ndarray          #: (size,) float32 bounds
    high: np.ndarray
    rays: int                #: where the rays block starts


@njit(**_JIT)
def observe_packed(kind, R, sec, n, ok, t, pn, an, inv_r, P, dirs_a, dirs_b, low, high):
    """The observation before placing ``sec`` (not ended) from a layout's :class:`Packed` numbers: the
    layout's own kernel (the numbers of its ``build``), every block but the rays' hits, and the rays'
    origins and ends; ``t`` is the section's row of ``gsj_env.geometry_batch.intervals_batch``'s table,
    ``ok`` its flag, ``pn``, ``an`` the target's p_n and a_n. Write the hits with :func:`hits_into`."""
    p = P[sec]
    if kind == 1:
        return _reach_kernel(R, sec, sec, False, n, ok, t[0], t[1], t[4], t[5], t[6], t[7], t[8], t[9], t[10], t[11],
                             t[12], t[13], t[14], t[15], pn[0], pn[1], pn[2], an[0], an[1], an[2], inv_r, p[0], p[1],
                             p[2], dirs_a, dirs_b, low, high)
    return _arm_kernel(R, sec, False, n, ok, t[0], t[1], t[4], t[5], t[6], t[7], t[8], t[9], t[10], t[11], t[12],
                       t[13], t[14], t[15], pn[0], pn[1], pn[2], an[0], an[1], an[2], inv_r, p[0], p[1], p[2],
                       p[3:], dirs_a, low, high)


@njit(**_JIT)
def _packed_many(kind, R, sec, n, ok, table, tip, inv_r, P, dirs_a, dirs_b, low, high):
    """:func:`observe_packed` for each of B states (rows of ``table``: gsj_env.geometry_batch.BATCH_COLUMNS;
    ``tip`` p_n then a_n): (B, size) observations, the (B * F, 3) rays' origins and ends."""
    B, F = R.shape[0], dirs_a.shape[0] + dirs_b.shape[0]
    obs = np.empty((B, low.shape[0]), np.float32)
    origins = np.empty((B * F, 3))
    ends = np.empty((B * F, 3))
    for b in range(B):
        o, org, end = observe_packed(kind, R[b], sec, n, ok[b], table[b], tip[:3], tip[3:], inv_r, P, dirs_a,
                                     dirs_b, low, high)
        obs[b] = o
        origins[b * F:(b + 1) * F] = org
        ends[b * F:(b + 1) * F] = end
    return obs, origins, ends


@njit(**_JIT)
def hits_into(obs, k, hits, low, high):
    """The rays block from column k on of B observations ((B, size)) from their B * F hit fractions (in
    cast order): as float32, clipped to [low, high] as ``np.minimum(np.maximum(h, low), high)`` clips."""
    B = obs.shape[0]
    F = hits.shape[0] // B
    for b in range(B):
        for j in range(F):
            h = np.float32(hits[b * F + j])
            if h < low[k + j]:
                h = low[k + j]
            if h > high[k + j]:
                h = high[k + j]
            obs[b, k + j] = h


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
