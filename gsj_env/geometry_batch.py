"""Many placements at once, compiled (numba): the batched forms of gsj_env.geometry's per-configuration
functions, each the same arithmetic in the same order, so the same numbers (tests/env/test_geometry.py
checks them against the scalar functions to the bit).

* :func:`place_batch`, :func:`place_distances_batch`: K actions, or K distance pairs, in one interval
  (``Problem.place_many``, ``Problem.place_distances``; the oracle's and the grid's searches);
* :func:`intervals_batch`: :func:`gsj_env.geometry.section_interval` for K states of one section, through
  the same compiled pieces (``ChainConstants.intervals_many`` and ``sections_ok``; policy-search's beam);
* :func:`place_rows`: M actions in each of B intervals given as rows of :func:`intervals_batch`'s table.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry import TINY, Interval, frame_numbers, interval_numbers

__all__ = ["place_batch", "place_distances_batch", "intervals_batch", "place_rows", "BATCH_COLUMNS", "intervals_kernel",
           "place_rows_kernel"]


def place_batch(iv: Interval, actions: np.ndarray, p2=None):
    """:func:`place` for K actions of one section at once (compiled: the same formulas, action by action).

    Parameters
    ----------
    iv : Interval
        ``iv.ok`` must be True.
    actions : numpy.ndarray
        (K, 3) float, already clipped to [-1, 1].
    p2 : sequence of float, optional
        O_{i+2}: when given, the distances |O_i - O_{i+2}| (l_v) and |O_i| (l_O) are returned too.

    Returns
    -------
    tuple of numpy.ndarray
        (joints (K, 3), theta (K,), branch (K,) bool), as :func:`place` gives them one by one; with ``p2``
        also (l_v (K,), l_O (K,)).
    """
    e1, e2, e3, _, cosA, sinA = iv.frame
    q2 = (0.0, 0.0, 0.0) if p2 is None else p2
    joints, theta, branch, lv, lO = _place_kernel(
        np.ascontiguousarray(actions, dtype=np.float64), iv.theta_lo, iv.theta_hi, cosA, sinA,
        math.cos(iv.psi_a), math.cos(iv.psi_b), iv.section == 1, e1[0], e1[1], e1[2], e2[0], e2[1], e2[2],
        e3[0], e3[1], e3[2], iv.p1[0], iv.p1[1], iv.p1[2], iv.L, q2[0], q2[1], q2[2])
    if p2 is None:
        return joints, theta, branch
    return joints, theta, branch, lv, lO


@njit(cache=True, nogil=True, error_model="numpy")
def _place_kernel(actions, theta_lo, theta_hi, cosA, sinA, cos_psi_a, cos_psi_b, first, e1x, e1y, e1z,
                  e2x, e2y, e2z, e3x, e3y, e3z, px, py, pz, L, qx, qy, qz):
    """:func:`place`'s arithmetic for each action (:func:`_phi_range`'s for sections above 1), and the
    distances of each joint to O_{i+2} = q and to O_0."""
    K = actions.shape[0]
    joints = np.empty((K, 3))
    theta = np.empty(K)
    branch = np.empty(K, np.bool_)
    lv = np.empty(K)
    lO = np.empty(K)
    for k in range(K):
        a0, a1, a2 = actions[k, 0], actions[k, 1], actions[k, 2]
        th = theta_lo + 0.5 * (a0 + 1.0) * (theta_hi - theta_lo)
        ct, st = math.cos(th), math.sin(th)
        br = a2 >= 0.0
        den = st * sinA
        if den <= 1e-12:                                # the circle degenerates: the whole of it
            mag = 0.5 * (a1 + 1.0) * math.pi
        else:
            lo = math.acos(min(max((cos_psi_a - ct * cosA) / den, -1.0), 1.0))
            if first:
                mag = lo
            else:
                hi = math.acos(min(max((cos_psi_b - ct * cosA) / den, -1.0), 1.0))
                if lo > hi:                             # rounding at the ends of the theta interval
                    lo = hi = 0.5 * (lo + hi)
                mag = lo + 0.5 * (a1 + 1.0) * (hi - lo)
        phi = -mag if br else mag
        a, b = st * math.cos(phi), st * math.sin(phi)
        x = px + L * (ct * e1x + a * e2x + b * e3x)
        y = py + L * (ct * e1y + a * e2y + b * e3y)
        z = pz + L * (ct * e1z + a * e2z + b * e3z)
        joints[k, 0], joints[k, 1], joints[k, 2] = x, y, z
        theta[k] = th
        branch[k] = br
        dx, dy, dz = x - qx, y - qy, z - qz
        lv[k] = math.sqrt(dx * dx + dy * dy + dz * dz)
        lO[k] = math.sqrt(x * x + y * y + z * z)
    return joints, theta, branch, lv, lO


def place_distances_batch(iv: Interval, l_v: np.ndarray, l_O: np.ndarray, branch: np.ndarray):
    """O_i from explicit distances in the frame of ``iv``, for K distance pairs of one section (the paper's
    Eq. 7-9, the spheres' circle; compiled, pair by pair: ``Problem.place_distances`` and the grid
    planner's Eq. 14 grids go through it).

    Parameters
    ----------
    iv : Interval
        The section's interval (its frame; used whether or not ``iv.ok``).
    l_v, l_O : numpy.ndarray
        (K,) float: l_{v,i+1} and |O_i| (l_1 for section 1).
    branch : numpy.ndarray
        (K,) bool: the root of Eq. 9 (True: phi <= 0).

    Returns
    -------
    ok : numpy.ndarray
        (K,) bool, False where the spheres miss.
    joints : numpy.ndarray
        (K, 3), NaN where not ``ok``.
    theta : numpy.ndarray
        (K,) the bends, NaN where not ``ok``.
    """
    e1, e2, e3, Q, cosA, sinA = iv.frame
    return _distances_kernel(np.ascontiguousarray(l_v, dtype=np.float64), np.ascontiguousarray(l_O, dtype=np.float64),
                             np.ascontiguousarray(branch, dtype=np.bool_), iv.L, iv.l2, Q, cosA, sinA,
                             e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], e3[0], e3[1], e3[2],
                             iv.p1[0], iv.p1[1], iv.p1[2], TINY)


@njit(cache=True, nogil=True, error_model="numpy")
def _distances_kernel(l_v, l_O, branch, L, l2, Q, cosA, sinA, e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z,
                      px, py, pz, tiny):
    """Per pair: the bend theta from l_v (law of cosines at O_{i+1}), the circle angle phi from l_O (both
    clipped to their range within 1e-12 / 1e-9, else a miss; phi = 0 where the circle degenerates), then
    :func:`place_theta_phi`'s arithmetic. l_v squared as l_v * l_v (``** 2`` is libm's pow, an ulp off at
    times)."""
    K = l_v.shape[0]
    ok = np.zeros(K, np.bool_)
    joints = np.full((K, 3), np.nan)
    theta = np.full(K, np.nan)
    for k in range(K):
        lv, lO = l_v[k], l_O[k]
        ct = (lv * lv - L * L - l2 * l2) / (2 * L * l2)
        if not -1.0 - 1e-12 <= ct <= 1.0 + 1e-12:
            continue
        ct = max(-1.0, min(1.0, ct))
        th = math.acos(ct)
        st = math.sin(th)
        if Q <= tiny:
            if abs(lO - L) > 1e-9:
                continue
            cphi = 1.0
        else:
            cpsi = (Q * Q + L * L - lO * lO) / (2 * L * Q)
            den = st * sinA
            if den <= 1e-12:
                if abs(cpsi - ct * cosA) > 1e-9:
                    continue
                cphi = 1.0
            else:
                cphi = (cpsi - ct * cosA) / den
                if not -1.0 - 1e-9 <= cphi <= 1.0 + 1e-9:
                    continue
                cphi = max(-1.0, min(1.0, cphi))
        mag = math.acos(cphi)
        phi = -mag if branch[k] else mag
        ct2, st2 = math.cos(th), math.sin(th)               # place_theta_phi's, from theta
        cp, sp = math.cos(phi), math.sin(phi)
        a, b = st2 * cp, st2 * sp
        joints[k, 0] = px + L * (ct2 * e1x + a * e2x + b * e3x)
        joints[k, 1] = py + L * (ct2 * e1y + a * e2y + b * e3y)
        joints[k, 2] = pz + L * (ct2 * e1z + a * e2z + b * e3z)
        theta[k] = th
        ok[k] = True
    return ok, joints, theta


#: the columns of :func:`intervals_batch`'s table, after ``ok``
BATCH_COLUMNS = ("theta_lo", "theta_hi", "psi_a", "psi_b", "e1x", "e1y", "e1z", "e2x", "e2y", "e2z", "e3x", "e3y",
                 "e3z", "Q", "cosA", "sinA", "p1x", "p1y", "p1z")


def intervals_batch(section: int, P1: np.ndarray, P2: np.ndarray, L: float, l2: float, theta_max: float,
                    lO_min: float, lO_max: float, l1: float = 0.0) -> tuple:
    """:func:`section_interval` for K states of one section at once (row by row through the compiled
    ``gsj_env.geometry.frame_numbers`` and ``interval_numbers`` that it uses itself, so the same numbers; the
    beam of ``policy-search`` asks it of every partial arm and child).

    Parameters
    ----------
    section : int
        i, 1..n-2.
    P1, P2 : numpy.ndarray
        (K, 3) float: O_{i+1} and O_{i+2} of each state.
    L, l2, theta_max, lO_min, lO_max, l1 : float
        As :func:`section_interval`.

    Returns
    -------
    ok : numpy.ndarray
        (K,) bool, each state's ``Interval.ok``.
    table : numpy.ndarray
        (K, 19) float: per state the :data:`BATCH_COLUMNS` (the interval's bends and psi bounds, its frame's
        axes, Q, cos A, sin A, and P1); equal to the Interval's fields where ``ok``, unspecified elsewhere.
    """
    return intervals_kernel(section, np.ascontiguousarray(P1, dtype=np.float64),
                             np.ascontiguousarray(P2, dtype=np.float64), L, theta_max, lO_min, lO_max, l1)


@njit(cache=True, nogil=True, error_model="numpy")
def intervals_kernel(section, P1, P2, L, theta_max, lO_min, lO_max, l1):
    """:func:`placement_frame` and :func:`section_interval`'s numbers (gsj_env.geometry.frame_numbers,
    interval_numbers), row by row: :func:`intervals_batch` without its conversions (contiguous float64
    (K, 3) arrays), callable from other compiled code."""
    K = P1.shape[0]
    ok = np.zeros(K, np.bool_)
    out = np.zeros((K, 19))
    for k in range(K):
        x1, y1, z1 = P1[k, 0], P1[k, 1], P1[k, 2]
        f = frame_numbers(x1, y1, z1, P2[k, 0], P2[k, 1], P2[k, 2])
        row = out[k]
        for j in range(12):
            row[4 + j] = f[j]
        row[16], row[17], row[18] = x1, y1, z1
        code, lo, hi, psi_a, psi_b = interval_numbers(section, f[9], f[10], f[11], L, theta_max, lO_min, lO_max, l1)
        if code == 0:
            ok[k] = True
            row[0], row[1], row[2], row[3] = lo, hi, psi_a, psi_b
    return ok, out


def place_rows(section: int, table: np.ndarray, actions: np.ndarray, L: float, l2: float) -> np.ndarray:
    """:func:`place` of M actions in each of B intervals given as rows of :func:`intervals_batch`'s table
    (compiled: :func:`place_batch`'s kernel, interval by interval; the same joints).

    Parameters
    ----------
    section : int
        i, 1..n-2.
    table : numpy.ndarray
        (B, 19) rows of admissible intervals (``ok`` True).
    actions : numpy.ndarray
        (B, M, 3) float, already clipped to [-1, 1]: row b's actions are placed in interval b.
    L, l2 : float
        l_{i+1} and l_{i+2}.

    Returns
    -------
    numpy.ndarray
        (B, M, 3) joints O_i.
    """
    return place_rows_kernel(section == 1, np.ascontiguousarray(table, dtype=np.float64),
                        np.ascontiguousarray(actions, dtype=np.float64), L, l2)


@njit(cache=True, nogil=True, error_model="numpy")
def place_rows_kernel(first, table, actions, L, l2):
    """:func:`place_rows` without its conversions (``first``: section == 1; contiguous float64 arrays),
    callable from other compiled code."""
    B, M = actions.shape[0], actions.shape[1]
    out = np.empty((B, M, 3))
    for b in range(B):
        r = table[b]
        px, py, pz = r[16], r[17], r[18]
        joints = _place_kernel(actions[b], r[0], r[1], r[14], r[15], math.cos(r[2]), math.cos(r[3]), first,
                               r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11], r[12], px, py, pz, L,
                               px - l2 * r[4], py - l2 * r[5], pz - l2 * r[6])[0]
        out[b] = joints
    return out
