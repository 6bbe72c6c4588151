"""Per-configuration kinematics in plain Python floats (the environment's hot path).

Everything here handles ONE configuration with ``math`` on floats: single-element numpy calls would
dominate an environment step (docs/env.md); the frame and the interval's bounds are small compiled
functions (:func:`frame_numbers`, :func:`interval_numbers`) that the batched forms share. The batched, compiled forms (many actions, distance pairs or
states at once) are in :mod:`gsj_env.geometry_batch`. The batched, independent reference is gsj_core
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

__all__ = ["Interval", "section_interval", "place", "place_theta_phi",
           "action_of",
           "angles_and_tool", "angles_of_rows", "bend_angle", "section_distances", "link_quaternion",
           "placement_frame", "frame_numbers", "interval_numbers", "DEAD_ENDS", "TINY"]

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
    r = frame_numbers(float(p1[0]), float(p1[1]), float(p1[2]), float(p2[0]), float(p2[1]), float(p2[2]))
    return (r[0], r[1], r[2]), (r[3], r[4], r[5]), (r[6], r[7], r[8]), r[9], r[10], r[11]


@njit(cache=True, nogil=True, error_model="numpy")
def frame_numbers(x1, y1, z1, x2, y2, z2):
    """:func:`placement_frame`'s numbers, compiled (it and gsj_env.geometry_batch use them): (e1x, e1y, e1z,
    e2x, e2y, e2z, e3x, e3y, e3z, Q, cos A, sin A) for P1 = (x1, y1, z1), P2 = (x2, y2, z2)."""
    dx, dy, dz = x1 - x2, y1 - y2, z1 - z2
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
    return (dx, dy, dz, ex2, ey2, ez2, dy * ez2 - dz * ey2, dz * ex2 - dx * ez2, dx * ey2 - dy * ex2, Q, cosA,
            sinA)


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
    code, lo, hi, psi_a, psi_b = interval_numbers(section, Q, cosA, sinA, L, theta_max, lO_min, lO_max, l1)
    if code:
        return Interval(False, lo, hi, 0.0, 0.0, frame, p1, L, l2, psi_a, psi_b, section, DEAD_ENDS[code])
    return Interval(True, lo, hi, _lv(L, l2, hi), _lv(L, l2, lo), frame, p1, L, l2, psi_a, psi_b, section)


#: why a section has no admissible placement, by :func:`interval_numbers`' code (0: it has one)
DEAD_ENDS = ("", "O_2 at the base", "spheres (O_0, l_1) and (O_2, l_2) miss", "no admissible l_O",
             "no admissible l_O on the sphere around O_{i+1}",
             "no admissible l_v (bend cone and l_O interval do not meet)")


@njit(cache=True, nogil=True, error_model="numpy")
def interval_numbers(section, Q, cosA, sinA, L, theta_max, lO_min, lO_max, l1):
    """:func:`section_interval`'s tests and bounds from the frame's Q and A, compiled (it and
    gsj_env.geometry_batch use them): (code, theta_lo, theta_hi, psi_a, psi_b), code 0 where the section has
    an admissible placement, else the index of its reason in :data:`DEAD_ENDS` (the bounds then as
    section_interval reports them)."""
    A = math.atan2(sinA, cosA)
    if section == 1:
        if Q <= TINY:
            return 1, 0.0, 0.0, 0.0, 0.0
        c = (Q * Q + L * L - l1 * l1) / (2.0 * L * Q)
        if c > 1.0 + 1e-12 or c < -1.0 - 1e-12:
            return 2, 0.0, 0.0, 0.0, 0.0
        psi_a = psi_b = math.acos(-1.0 if c < -1.0 else (1.0 if c > 1.0 else c))
    elif Q <= TINY:                 # O_{i+1} at the base: |O_i| = L for every direction
        if not (lO_min - 1e-12 <= L <= lO_max + 1e-12):
            return 3, 0.0, 0.0, 0.0, math.pi
        psi_a, psi_b = 0.0, math.pi
    else:
        inv = 1.0 / (2.0 * L * Q)
        ca = (Q * Q + L * L - lO_min * lO_min) * inv
        cb = (Q * Q + L * L - lO_max * lO_max) * inv
        if ca < -1.0 - 1e-12 or cb > 1.0 + 1e-12:
            return 4, 0.0, 0.0, 0.0, 0.0
        psi_a = math.acos(-1.0 if ca < -1.0 else (1.0 if ca > 1.0 else ca))
        psi_b = math.acos(-1.0 if cb < -1.0 else (1.0 if cb > 1.0 else cb))
    lo = max(0.0, A - psi_b, psi_a - A)
    hi = min(theta_max, A + psi_b, _TWO_PI - psi_a - A)
    if lo > hi:
        if lo - hi > 1e-12:
            return 5, lo, hi, psi_a, psi_b
        hi = lo
    return 0, lo, hi, psi_a, psi_b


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
