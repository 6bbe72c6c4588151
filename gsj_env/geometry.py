"""Per-configuration kinematics in plain Python floats (the environment's hot path).

Everything here handles ONE configuration with ``math`` on floats: single-element numpy calls would
dominate an environment step (docs/env.md). The batched, independent reference is gsj_core
(``solve``, ``lO_interval``, ``lv2_interval``, ``angles_from_joints``); tests/env/test_geometry.py checks
every function here against it.

Placing one joint (MATH.md, "an equivalent view"): for section i >= 2 the joint O_i lies on the sphere of
radius L = l_{i+1} around P1 = O_{i+1}. Write its direction from P1 as

    w = cos(theta) e1 + sin(theta) (cos(phi) e2 + sin(phi) e3)

in the *placement frame* at P1: e1 = (O_{i+1} - O_{i+2}) / l_{i+2} continues the arm inwards, e2 is the
unit part of (O_0 - O_{i+1}) orthogonal to e1 (towards the base), e3 = e1 x e2. Then

* theta is the bend at UJ i+2 (at O_{i+1}) and fixes l_{v,i+1}:
  l_v^2 = L^2 + l_{i+2}^2 + 2 L l_{i+2} cos(theta)        (the Eq. 11 lower bound of l_v is theta <= theta_max)
* |phi| fixes l_{O,i} = |O_i|:  |O_i|^2 = Q^2 + L^2 - 2 L Q cos(psi),
  cos(psi) = cos(theta) cos(A) + sin(theta) sin(A) cos(phi), Q = |O_{i+1}|, A = angle(e1, O_0 - O_{i+1});
  phi = 0 is the point of the placing circle nearest O_0 (gsj_core.point_on_circle's phi).
* the sign of phi is the branch: gsj_core's branch True (O_i . (O_{i+1} x O_{i+2}) >= 0) is
  sin(phi) <= 0, because e3 = -(O_{i+1} x O_{i+2}) / |...|.

The admissible set for the Eq. (11) interval [lO_min, lO_max] of l_O, i.e. psi in [psi_a, psi_b], and
the bend cone theta <= theta_max is exactly

    theta in [max(0, A - psi_b, psi_a - A), min(theta_max, A + psi_b, 2 pi - psi_a - A)]

(the ring of bend theta around e1 spans psi in [|A - theta|, pi - |pi - A - theta|]) and, given theta,
|phi| in [phi_lo, phi_hi] from the psi bounds. Every point so chosen has Delta >= 0 in Eq. (9): no
action misses the spheres. Section 1 is the same with the sphere (O_0, l_1) in place of the l_O
interval: psi = psi_1 is fixed, theta ranges over [|A - psi_1|, ...] within the bend cone of UJ 3, and
|phi| follows from theta.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gsj_core.kernels import angles_target

__all__ = ["Interval", "section_interval", "sections_ok", "place", "place_batch", "place_theta_phi", "place_distances_batch",
           "action_of",
           "angles_and_tool", "angles_of_rows", "bend_angle", "section_distances", "link_quaternion",
           "placement_frame", "TINY"]

#: below this (relative) a direction or a sine counts as zero (collinear / straight configurations)
TINY = 1e-12
_TWO_PI = 2.0 * math.pi


def _clip1(x: float) -> float:
    return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)


def placement_frame(p1, p2) -> tuple:
    """The placement frame at P1 = O_{i+1}, P2 = O_{i+2} (module doc).

    e2 falls back to a fixed perpendicular of e1 when O_0 lies on the line of the last link (then the
    placing circle is centred on that line and every phi gives the same l_O).

    Parameters
    ----------
    p1, p2 : sequence of float
        O_{i+1} and O_{i+2} (3-sequences of Python floats).

    Returns
    -------
    tuple
        (e1, e2, e3, Q, cosA, sinA): the axes as 3-tuples, Q = |O_{i+1}|, A the angle between e1 and
        O_0 - O_{i+1}.
    """
    x1, y1, z1 = p1
    dx, dy, dz = x1 - p2[0], y1 - p2[1], z1 - p2[2]
    dn = math.sqrt(dx * dx + dy * dy + dz * dz)
    dx, dy, dz = dx / dn, dy / dn, dz / dn
    qx, qy, qz = -x1, -y1, -z1
    Q = math.sqrt(qx * qx + qy * qy + qz * qz)
    qa = qx * dx + qy * dy + qz * dz
    px, py, pz = qx - qa * dx, qy - qa * dy, qz - qa * dz
    pn = math.sqrt(px * px + py * py + pz * pz)
    if pn <= TINY * max(Q, 1.0):
        # deterministic perpendicular (as gsj_core._vec.any_perpendicular)
        if abs(dx) < 0.9:
            px, py, pz = 0.0, dz, -dy          # d x (1, 0, 0)
        else:
            px, py, pz = -dz, 0.0, dx          # d x (0, 1, 0)
        pn = math.sqrt(px * px + py * py + pz * pz)
        sinA = 0.0
        cosA = 1.0 if qa >= 0 else -1.0
        if Q <= TINY:
            cosA = 1.0
    else:
        sinA = pn / Q
        cosA = qa / Q
    ex2, ey2, ez2 = px / pn, py / pn, pz / pn
    e3 = (dy * ez2 - dz * ey2, dz * ex2 - dx * ez2, dx * ey2 - dy * ex2)
    return (dx, dy, dz), (ex2, ey2, ez2), e3, Q, cosA, sinA


class Interval:
    """Admissible placement of one section (made by :func:`section_interval`).

    Parameters
    ----------
    ok : bool
        False: a dead end (``reason`` says why).
    theta_lo, theta_hi : float
        The admissible bend at O_{i+1} (rad).
    lv_lo, lv_hi : float
        The matching l_v interval (l_v decreases with theta).
    frame : tuple
        :func:`placement_frame`.
    p1 : tuple of float
        O_{i+1}.
    L, l2 : float
        l_{i+1} (the link being placed) and l_{i+2}.
    psi_a, psi_b : float
        The Eq. (11) l_O interval as the interval [psi_a, psi_b] of the angle psi (module doc).
    section : int
    reason : str
    """

    __slots__ = ("ok", "theta_lo", "theta_hi", "lv_lo", "lv_hi", "frame", "p1", "L", "l2", "psi_a", "psi_b",
                 "section", "reason")

    def __init__(self, ok, theta_lo, theta_hi, lv_lo, lv_hi, frame, p1, L, l2, psi_a, psi_b, section, reason=""):
        self.ok = ok
        self.theta_lo = theta_lo
        self.theta_hi = theta_hi
        self.lv_lo = lv_lo
        self.lv_hi = lv_hi
        self.frame = frame
        self.p1 = p1
        self.L = L
        self.l2 = l2
        self.psi_a = psi_a
        self.psi_b = psi_b
        self.section = section
        self.reason = reason

    def __repr__(self):
        return (f"Interval(section={self.section}, ok={self.ok}, theta=[{self.theta_lo:.6g}, {self.theta_hi:.6g}], "
                f"l_v=[{self.lv_lo:.6g}, {self.lv_hi:.6g}]{', ' + self.reason if self.reason else ''})")


def _lv(L, l2, theta):
    return math.sqrt(max(L * L + l2 * l2 + 2.0 * L * l2 * math.cos(theta), 0.0))


def section_interval(section: int, p1, p2, L: float, l2: float, theta_max: float, lO_min: float, lO_max: float,
                     l1: float = 0.0) -> Interval:
    """The admissible bend interval of ``section`` (module doc; Eq. 7-11).

    Parameters
    ----------
    section : int
        i, 1..n-2.
    p1, p2 : sequence of float
        P1 = O_{i+1}, P2 = O_{i+2} (3-sequences of Python floats).
    L : float
        l_{i+1}, the link being placed.
    l2 : float
        l_{i+2} (= |P1 - P2|).
    theta_max : float
        The bend cone of UJ i+2 (Eq. 11's lower bound of l_v).
    lO_min, lO_max : float
        For section >= 2 the Eq. (11) interval of l_O,i (ignored for section 1).
    l1 : float
        For section 1: l_1 (the sphere |O_1| = l_1).

    Returns
    -------
    Interval
    """
    frame = placement_frame(p1, p2)
    _, _, _, Q, cosA, sinA = frame
    A = math.atan2(sinA, cosA)
    if section == 1:
        if Q <= TINY:
            return Interval(False, 0.0, 0.0, 0.0, 0.0, frame, p1, L, l2, 0.0, 0.0, section, "O_2 at the base")
        c = (Q * Q + L * L - l1 * l1) / (2.0 * L * Q)
        if c > 1.0 + 1e-12 or c < -1.0 - 1e-12:
            return Interval(False, 0.0, 0.0, 0.0, 0.0, frame, p1, L, l2, 0.0, 0.0, section,
                            "spheres (O_0, l_1) and (O_2, l_2) miss")
        psi_a = psi_b = math.acos(_clip1(c))
    else:
        if Q <= TINY:       # O_{i+1} at the base: |O_i| = L for every direction
            ok = lO_min - 1e-12 <= L <= lO_max + 1e-12
            psi_a, psi_b = 0.0, math.pi
            if not ok:
                return Interval(False, 0.0, 0.0, 0.0, 0.0, frame, p1, L, l2, psi_a, psi_b, section,
                                "no admissible l_O")
        else:
            inv = 1.0 / (2.0 * L * Q)
            ca = (Q * Q + L * L - lO_min * lO_min) * inv
            cb = (Q * Q + L * L - lO_max * lO_max) * inv
            if ca < -1.0 - 1e-12 or cb > 1.0 + 1e-12:
                return Interval(False, 0.0, 0.0, 0.0, 0.0, frame, p1, L, l2, 0.0, 0.0, section,
                                "no admissible l_O on the sphere around O_{i+1}")
            psi_a = math.acos(_clip1(ca))
            psi_b = math.acos(_clip1(cb))
    lo = max(0.0, A - psi_b, psi_a - A)
    hi = min(theta_max, A + psi_b, _TWO_PI - psi_a - A)
    if lo > hi:
        if lo - hi > 1e-12:
            return Interval(False, lo, hi, 0.0, 0.0, frame, p1, L, l2, psi_a, psi_b, section,
                            "no admissible l_v (bend cone and l_O interval do not meet)")
        hi = lo
    return Interval(True, lo, hi, _lv(L, l2, hi), _lv(L, l2, lo), frame, p1, L, l2, psi_a, psi_b, section)


def sections_ok(section: int, P1: np.ndarray, P2: np.ndarray, L: float, l2: float, theta_max: float,
                lO_min: float, lO_max: float, l1: float = 0.0) -> np.ndarray:
    """:func:`section_interval`'s ``ok`` for K states of one section at once (compiled: its arithmetic, row by
    row in the same order, so the same verdicts; the beam of ``policy-search`` asks it of every child).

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
    numpy.ndarray
        (K,) bool: whether the section has an admissible placement in each state.
    """
    return _ok_kernel(section, np.ascontiguousarray(P1, dtype=np.float64), np.ascontiguousarray(P2, dtype=np.float64),
                      L, l2, theta_max, lO_min, lO_max, l1, TINY)


@njit(cache=True, nogil=True, error_model="numpy")
def _ok_kernel(section, P1, P2, L, l2, theta_max, lO_min, lO_max, l1, tiny):
    """:func:`placement_frame` (its Q and A) and :func:`section_interval`'s tests, row by row."""
    K = P1.shape[0]
    out = np.empty(K, np.bool_)
    two_pi = 2.0 * math.pi
    for k in range(K):
        x1, y1, z1 = P1[k, 0], P1[k, 1], P1[k, 2]
        dx, dy, dz = x1 - P2[k, 0], y1 - P2[k, 1], z1 - P2[k, 2]
        dn = math.sqrt(dx * dx + dy * dy + dz * dz)
        dx, dy, dz = dx / dn, dy / dn, dz / dn
        qx, qy, qz = -x1, -y1, -z1
        Q = math.sqrt(qx * qx + qy * qy + qz * qz)
        qa = qx * dx + qy * dy + qz * dz
        px, py, pz = qx - qa * dx, qy - qa * dy, qz - qa * dz
        pn = math.sqrt(px * px + py * py + pz * pz)
        if pn <= tiny * max(Q, 1.0):
            sinA = 0.0
            cosA = 1.0 if qa >= 0 else -1.0
            if Q <= tiny:
                cosA = 1.0
        else:
            sinA = pn / Q
            cosA = qa / Q
        A = math.atan2(sinA, cosA)
        if section == 1:
            if Q <= tiny:
                out[k] = False
                continue
            c = (Q * Q + L * L - l1 * l1) / (2.0 * L * Q)
            if c > 1.0 + 1e-12 or c < -1.0 - 1e-12:
                out[k] = False
                continue
            psi_a = psi_b = math.acos(-1.0 if c < -1.0 else (1.0 if c > 1.0 else c))
        elif Q <= tiny:
            if not (lO_min - 1e-12 <= L <= lO_max + 1e-12):
                out[k] = False
                continue
            psi_a, psi_b = 0.0, math.pi
        else:
            inv = 1.0 / (2.0 * L * Q)
            ca = (Q * Q + L * L - lO_min * lO_min) * inv
            cb = (Q * Q + L * L - lO_max * lO_max) * inv
            if ca < -1.0 - 1e-12 or cb > 1.0 + 1e-12:
                out[k] = False
                continue
            psi_a = math.acos(-1.0 if ca < -1.0 else (1.0 if ca > 1.0 else ca))
            psi_b = math.acos(-1.0 if cb < -1.0 else (1.0 if cb > 1.0 else cb))
        lo = max(0.0, A - psi_b, psi_a - A)
        hi = min(theta_max, A + psi_b, two_pi - psi_a - A)
        out[k] = not (lo > hi and lo - hi > 1e-12)
    return out


def _phi_range(iv: Interval, ct: float, st: float):
    _, _, _, _, cosA, sinA = iv.frame
    den = st * sinA
    if den <= 1e-12:
        return 0.0, math.pi, True
    c_hi = (math.cos(iv.psi_a) - ct * cosA) / den
    c_lo = (math.cos(iv.psi_b) - ct * cosA) / den
    phi_lo = math.acos(_clip1(c_hi))
    phi_hi = math.acos(_clip1(c_lo))
    if phi_lo > phi_hi:          # rounding at the ends of the theta interval
        phi_lo = phi_hi = 0.5 * (phi_lo + phi_hi)
    return phi_lo, phi_hi, False


def place_theta_phi(iv: Interval, theta: float, phi: float):
    """The joint O_i at bend ``theta`` and signed circle angle ``phi`` (module doc).

    Parameters
    ----------
    iv : Interval
    theta, phi : float
        rad.

    Returns
    -------
    tuple of float
        (x, y, z).
    """
    (e1x, e1y, e1z), (e2x, e2y, e2z), (e3x, e3y, e3z), _, _, _ = iv.frame
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(phi), math.sin(phi)
    a, b = st * cp, st * sp
    L = iv.L
    p = iv.p1
    return (p[0] + L * (ct * e1x + a * e2x + b * e3x),
            p[1] + L * (ct * e1y + a * e2y + b * e3y),
            p[2] + L * (ct * e1z + a * e2z + b * e3z))


def place(iv: Interval, a0: float, a1: float, a2: float):
    """Map an action in [-1, 1]^3 (already clipped) to the joint O_i of ``iv.section``.

    Parameters
    ----------
    iv : Interval
        ``iv.ok`` must be True.
    a0 : float
        Bend theta linear in [theta_lo, theta_hi] (-1 straightest = largest l_v).
    a1 : float
        |phi| linear in its admissible range (-1 nearest O_0 = smallest l_O); ignored for section 1
        except where the geometry is degenerate (the whole circle is admissible).
    a2 : float
        >= 0: branch True (gsj_core convention), i.e. phi <= 0.

    Returns
    -------
    tuple
        (joint (x, y, z), theta, phi, branch).
    """
    theta = iv.theta_lo + 0.5 * (a0 + 1.0) * (iv.theta_hi - iv.theta_lo)
    ct, st = math.cos(theta), math.sin(theta)
    branch = a2 >= 0.0
    if iv.section == 1:
        _, _, _, _, cosA, sinA = iv.frame
        den = st * sinA
        if den <= 1e-12:
            mag = 0.5 * (a1 + 1.0) * math.pi
        else:
            mag = math.acos(_clip1((math.cos(iv.psi_a) - ct * cosA) / den))
    else:
        lo, hi, _ = _phi_range(iv, ct, st)
        mag = lo + 0.5 * (a1 + 1.0) * (hi - lo)
    phi = -mag if branch else mag
    return place_theta_phi(iv, theta, phi), theta, phi, branch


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


def action_of(iv: Interval, joint):
    """The inverse of :func:`place`.

    Parameters
    ----------
    iv : Interval
    joint : sequence of float
        A point at distance L from iv.p1.

    Returns
    -------
    tuple
        ((a0, a1, a2), admissible): the action that places ``joint``, and whether the point lies inside
        the intervals (to 1e-9).
    """
    (e1x, e1y, e1z), (e2x, e2y, e2z), (e3x, e3y, e3z), _, _, _ = iv.frame
    p = iv.p1
    wx, wy, wz = joint[0] - p[0], joint[1] - p[1], joint[2] - p[2]
    c1 = wx * e1x + wy * e1y + wz * e1z
    c2 = wx * e2x + wy * e2y + wz * e2z
    c3 = wx * e3x + wy * e3y + wz * e3z
    theta = math.atan2(math.hypot(c2, c3), c1)
    phi = math.atan2(c3, c2)
    branch = c3 <= 0.0
    span = iv.theta_hi - iv.theta_lo
    a0 = 0.0 if span <= 1e-15 else 2.0 * (theta - iv.theta_lo) / span - 1.0
    ok = iv.ok and iv.theta_lo - 1e-9 <= theta <= iv.theta_hi + 1e-9
    ct, st = math.cos(theta), math.sin(theta)
    if iv.section == 1:
        _, _, _, _, cosA, sinA = iv.frame
        degenerate = st * sinA <= 1e-12
        a1 = 2.0 * abs(phi) / math.pi - 1.0 if degenerate else 0.0
    else:
        lo, hi, degenerate = _phi_range(iv, ct, st)
        mag = abs(phi)
        a1 = 0.0 if hi - lo <= 1e-15 else 2.0 * (mag - lo) / (hi - lo) - 1.0
        if degenerate:
            a1 = 2.0 * mag / math.pi - 1.0
        inside = lo - 1e-7 <= mag <= hi + 1e-7
        if ok and not inside:
            # near an end of the theta interval the phi range opens like a square root of the distance to
            # it, so theta's 1e-9 tolerance is one of ~1e-4 in phi there: the range 1e-9 further in counts
            for t in (theta + 1e-9, theta - 1e-9):
                if iv.theta_lo <= t <= iv.theta_hi:
                    lo_t, hi_t, _ = _phi_range(iv, math.cos(t), math.sin(t))
                    inside = inside or lo_t - 1e-7 <= mag <= hi_t + 1e-7
        ok = ok and inside
    a2 = 1.0 if branch else -1.0
    clip = lambda x: -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)  # noqa: E731
    return (clip(a0), clip(a1), a2), ok


def bend_angle(a, b, c) -> float:
    """The bend at b of the polyline a, b, c: the angle between b - a and c - b.

    Parameters
    ----------
    a, b, c : sequence of float
        3-sequences.

    Returns
    -------
    float
        rad, in [0, pi].
    """
    ux, uy, uz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    vx, vy, vz = c[0] - b[0], c[1] - b[1], c[2] - b[2]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz)


def section_distances(a, b, c):
    """Section i's distances and branch from its joints (gsj_core.distances_from_joints, float port).

    Parameters
    ----------
    a, b, c : sequence of float
        O_i, O_{i+1}, O_{i+2} (3-sequences of Python floats).

    Returns
    -------
    tuple
        (l_{v,i+1} = |O_i - O_{i+2}|, l_{O,i} = |O_i|, branch), branch in gsj_core's convention
        O_i . (O_{i+1} x O_{i+2}) >= 0. For section 1 l_{O,1} is the link length l_1, not a free
        distance: callers drop it.
    """
    cx, cy, cz = b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]
    return (math.sqrt((c[0] - a[0]) ** 2 + (c[1] - a[1]) ** 2 + (c[2] - a[2]) ** 2),
            math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2), a[0] * cx + a[1] * cy + a[2] * cz >= 0)


def angles_and_tool(lengths, twists_cs, joints):
    """The joint angles and the tool frame of a configuration, Eq. (17)-(19), (6), (2).

    gsj_core's compiled angle recovery (:func:`gsj_core.kernels.angles_target`, the one implementation;
    the local rotation of each GSJ, Eq. 2, is read off the local approach vector without trigonometry)
    on Python floats. :meth:`gsj_env.Problem.evaluate_rows` calls the kernel directly with the chain's
    packed parameters.

    Parameters
    ----------
    lengths : list of float
        l_1..l_n.
    twists_cs : list of tuple of float
        (cos alpha_i, sin alpha_i) per joint.
    joints : sequence of sequence of float
        n+1 centres (x, y, z).

    Returns
    -------
    tuple
        (beta, gamma, rotation, position): lists of n floats (rad), the tool rotation as 3x3 nested
        lists (columns n, s, a) and its position.
    """
    n = len(lengths)
    params = np.zeros((7, n))
    params[0] = lengths
    params[1:3] = np.asarray(twists_cs, float).T
    return angles_of_rows(params, joints)


def angles_of_rows(params, joints):
    """:func:`angles_and_tool` with the chain already packed (:func:`gsj_core.kernels.chain_params`).

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) the packed chain (only the lengths and the twists' cos, sin are read).
    joints : sequence
        n+1 joint centres (x, y, z), O_0 first.

    Returns
    -------
    tuple
        As :func:`angles_and_tool`.
    """
    n = params.shape[1]
    beta, gamma, rot = np.empty(n), np.empty(n), np.empty((3, 3))
    pos = angles_target(params, np.array(joints, float), beta, gamma, rot)          # Eq. (17)-(19), (6)
    return beta.tolist(), gamma.tolist(), rot.tolist(), pos


def link_quaternion(ux: float, uy: float, uz: float):
    """The quaternion turning +z onto the unit vector u (capsules are built along z).

    Parameters
    ----------
    ux, uy, uz : float
        A unit vector.

    Returns
    -------
    tuple of float
        (x, y, z, w).
    """
    w = 1.0 + uz
    if w < 1e-9:                      # u = -z: half turn about x
        return (1.0, 0.0, 0.0, 0.0)
    n = math.sqrt(uy * uy + ux * ux + w * w)
    return (-uy / n, ux / n, 0.0, w / n)
