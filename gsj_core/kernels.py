"""Compiled (numba) kernels of the closed form: one target at a time, looped by the batched drivers.

One implementation of the equations serves every path: :func:`gsj_core.solve` calls
:func:`solve_batch` for one target or a million, :func:`gsj_core.ik` calls :func:`place_section` and
:func:`angles_target` from its own compiled search, and code elsewhere may call them from its own
``numba.njit`` functions (their arguments are floats and small arrays, no Python objects).

* :func:`intersect` : Eq. (7)-(9) in the local frame (the robust form of gsj_core.spheres), one section.
* :func:`place_tip` : O_0, O_n and O_{n-1} of a target (Eq. 4).
* :func:`place_section` : O_i of section i from O_{i+1}, O_{i+2}, its distances and branch.
* :func:`angles_target` : Eq. (17)-(19) and (6) from the joint centres, with the forward kinematics
  (Eq. 1-3) of the angles found (the tool rotation and tip), read without trigonometry.
* :func:`joint_step` : one joint of :func:`angles_target` (Eq. 17-19, 6 and 2).
* :func:`solve_target` / :func:`solve_batch` : Eq. (4), the sections i = n-2 .. 1, the angles and the
  checks of :class:`gsj_core.Solution`, per target / for a batch (two targets at a time, interleaved
  step by step through the same functions, so that the processor overlaps their chains of dependent
  divisions and square roots).

The small per-step functions are inlined into their callers (numba ``inline="always"``: no call and
no array views per target); solve_target and angles_target are not (inlined into gsj_core.ik's several
call sites they cost more compile time than they save, benchmarks/README.md). Every function is
compiled with ``cache=True`` (once per machine, then loaded from ``__pycache__``) and
``error_model="numpy"`` (IEEE division: 1/0 = inf, as the numpy reference computes). The chain enters as
the packed array of :func:`chain_params`.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
from numba import njit

from .chain import Chain
from .elementary import atan2
from .spheres import COLLINEAR_TOL, EXIST_TOL, TANGENT_FACTOR

__all__ = ["chain_params", "intersect", "place_section", "place_tip", "joint_step", "angles_target", "solve_target",
           "solve_batch", "angles_batch", "within_box", "tool_errors", "check_inputs", "FLOAT_FIELDS", "BOOL_FIELDS",
           "LIMIT_TOL", "INPUT_OK", "INPUT_NONFINITE_POSE", "INPUT_LAST_ROW", "INPUT_NONFINITE_DISTANCES",
           "INPUT_NONPOSITIVE_DISTANCES"]

_EPS = float(np.finfo(float).eps)
_COL2 = COLLINEAR_TOL ** 2
#: slack of the joint-limit test (as :meth:`gsj_core.Chain.within_limits`' default)
LIMIT_TOL = 1e-9

#: return codes of the input checks of :func:`solve_batch`
INPUT_OK = 0
INPUT_NONFINITE_POSE = 1
INPUT_LAST_ROW = 2
INPUT_NONFINITE_DISTANCES = 3
INPUT_NONPOSITIVE_DISTANCES = 4

#: float results per target, in the order of the float buffer: (name, width as a function of n)
FLOAT_FIELDS = (("beta", lambda n: n), ("gamma", lambda n: n), ("joints", lambda n: 3 * (n + 1)),
                ("roll_error", lambda n: 1), ("position_error", lambda n: 1), ("approach_error", lambda n: 1))
#: boolean results per target, in the order of the bool buffer
BOOL_FIELDS = (("feasible", lambda n: 1), ("degenerate", lambda n: 1), ("within_limits", lambda n: 1),
               ("section_feasible", lambda n: n - 2))

_PARAMS: "weakref.WeakKeyDictionary[Chain, np.ndarray]" = weakref.WeakKeyDictionary()


def chain_params(chain: Chain) -> np.ndarray:
    """The chain packed for the kernels (cached per chain object).

    Parameters
    ----------
    chain : Chain
        The arm.

    Returns
    -------
    numpy.ndarray
        (7, n) read-only rows: lengths, cos(alpha), sin(alpha), beta_lo, beta_hi, gamma_lo, gamma_hi.
    """
    p = _PARAMS.get(chain)
    if p is None:
        p = np.stack([chain.lengths, np.cos(chain.twists), np.sin(chain.twists), chain.beta_lo, chain.beta_hi,
                      chain.gamma_lo, chain.gamma_hi])
        p.setflags(write=False)
        _PARAMS[chain] = p
    return p


_JIT = dict(cache=True, nogil=True, error_model="numpy")
#: the small per-target pieces, inlined into their callers (numba IR inlining: no call, no array
#: structs passed per call)
_INLINE = dict(_JIT, inline="always")


@njit(**_INLINE)
def intersect(u1x, u1y, u1z, u2x, u2y, u2z, r0, r1, r2):
    """Three spheres about c0 = origin (r0), c1 = u1 (r1), c2 = u2 (r2): Eq. (7)-(9), robust local frame.

    The scalar form of ``gsj_core.spheres._intersect`` (the numpy reference; its docstring derives the
    rounding estimate and the tangent, miss and collinear rules, which this follows step by step).

    Parameters
    ----------
    u1x, u1y, u1z, u2x, u2y, u2z : float
        c1 - c0 and c2 - c0.
    r0, r1, r2 : float
        The radii.

    Returns
    -------
    tuple
        (bx, by, bz, ezx, ezy, ezz, z, exists, tangent, degenerate): the roots are base +/- z e_z.
    """
    d2 = u1x * u1x + u1y * u1y + u1z * u1z
    q2 = u2x * u2x + u2y * u2y + u2z * u2z
    r02, r12, r22 = r0 * r0, r1 * r1, r2 * r2
    s2 = max(max(d2, q2), max(r02, max(r12, r22)))
    d = np.sqrt(d2)
    inv_d = 1.0 / d
    exx, exy, exz = u1x * inv_d, u1y * inv_d, u1z * inv_d
    i = u2x * exx + u2y * exy + u2z * exz
    wx, wy, wz = u2x - i * exx, u2y - i * exy, u2z - i * exz
    j = np.sqrt(wx * wx + wy * wy + wz * wz)
    collinear = (j * j <= _COL2 * s2) or (d2 <= _COL2 * s2)
    if collinear:
        inv_j = 1.0
        sx, sy, sz = (exx, exy, exz) if d > 0 else (0.0, 0.0, 1.0)
        if abs(sx) < 0.9:                          # any_perpendicular: u x (1, 0, 0) or u x (0, 1, 0)
            vx, vy, vz = 0.0, sz, -sy
        else:
            vx, vy, vz = -sz, 0.0, sx
        inv_v = 1.0 / np.sqrt(vx * vx + vy * vy + vz * vz)
        eyx, eyy, eyz = vx * inv_v, vy * inv_v, vz * inv_v
    else:
        inv_j = 1.0 / j
        eyx, eyy, eyz = wx * inv_j, wy * inv_j, wz * inv_j
    ezx, ezy, ezz = exy * eyz - exz * eyy, exz * eyx - exx * eyz, exx * eyy - exy * eyx
    x = (r02 - r12 + d2) * (0.5 * inv_d)
    y = 0.0 if collinear else (r02 - r22 + q2 - 2 * i * x) * (0.5 * inv_j)
    z2 = r02 - x * x - y * y
    s1 = np.sqrt(s2)
    err = _EPS * (s2 + 2 * abs(x) * s2 * inv_d + 2 * abs(y) * (s2 + abs(i) * s1) * inv_j)
    tol = TANGENT_FACTOR * err
    miss_tol = max(tol, EXIST_TOL * s2)
    exists = z2 >= -miss_tol
    if collinear:
        consistent = abs((x - i) ** 2 + z2 - r22) <= 1e-9 * s2
        exists = consistent and exists and (d2 > _COL2 * s2)
    tangent = exists and (z2 <= tol)
    degenerate = collinear and exists and not tangent
    z = 0.0 if tangent else np.sqrt(max(z2, 0.0))
    if degenerate:                 # the two arbitrary roots at +/- the circle radius along e_y
        y = z
        ezx, ezy, ezz = eyx, eyy, eyz
        eyx, eyy, eyz = 0.0, 0.0, 0.0
    return (x * exx + y * eyx, x * exy + y * eyy, x * exz + y * eyz, ezx, ezy, ezz, z, exists, tangent,
            degenerate)


@njit(**_INLINE)
def place_section(params, i, p, r0, lv, branch):
    """O_i of section i (Eq. 7-9): at r0 = l_{O,i} from O_0, l_{i+1} from O_{i+1}, lv = l_{v,i+1} from O_{i+2}.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    i : int
        Section, 1 <= i <= n-2 (r0 = l_1 for i = 1).
    p : numpy.ndarray
        (n+1, 3) joint centres; rows i+1, i+2 are read, row i is written.
    r0, lv : float
        The distances of the section.
    branch : bool
        True: the root on the positive side of the plane (O_0, O_{i+1}, O_{i+2}) (gsj_core.spheres).

    Returns
    -------
    tuple
        (ok, degenerate): the intersection exists and is unique; the centres were collinear with a
        whole circle of solutions.
    """
    bx, by, bz, ezx, ezy, ezz, z, exists, tangent, degen = intersect(
        p[i + 1, 0], p[i + 1, 1], p[i + 1, 2], p[i + 2, 0], p[i + 2, 1], p[i + 2, 2], r0, params[0, i], lv)
    sz = z if branch else -z
    p[i, 0] = bx + sz * ezx
    p[i, 1] = by + sz * ezy
    p[i, 2] = bz + sz * ezz
    return exists and not degen, degen


@njit(**_INLINE)
def joint_step(params, p, k, r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """Joint k of :func:`angles_target`: Eq. (17)-(19) and (6) from the centres, then Eq. (2).

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    p : numpy.ndarray
        (n+1, 3) joint centres; rows k and k+1 are read.
    k : int
        The joint, 0-based.
    r00, r01, r02, r10, r11, r12, r20, r21, r22 : float
        The rotation ^0R_k of the joints before (row-major).

    Returns
    -------
    tuple of float
        (beta_k, gamma_k, then ^0R_{k+1} row-major).
    """
    wx = p[k + 1, 0] - p[k, 0]                                                 # Eq. (17), unnormalized
    wy = p[k + 1, 1] - p[k, 1]
    wz = p[k + 1, 2] - p[k, 2]
    ax = r00 * wx + r10 * wy + r20 * wz                                        # Eq. (19): R^T a
    ay = r01 * wx + r11 * wy + r21 * wz
    az = r02 * wx + r12 * wy + r22 * wz
    cg = math.sqrt(ax * ax + az * az)
    bk = atan2(ax, az)                                                         # Eq. (6)
    gk = atan2(-ay, cg)
    na = math.sqrt(cg * cg + ay * ay)
    if cg > 0.0:
        inv = 1.0 / cg
        sb, cb = ax * inv, az * inv
    else:                                     # the link along the local y axis: beta = 0
        sb, cb = 0.0, 1.0
    inv = 1.0 / na
    sg, cg = -ay * inv, cg * inv
    ca, sa = params[1, k], params[2, k]
    sgsb, sgcb = sg * sb, sg * cb
    m00, m01, m02 = ca * cb + sa * sgsb, ca * sgsb - sa * cb, cg * sb          # Eq. (2)
    m10, m11, m12 = sa * cg, ca * cg, -sg
    m20, m21, m22 = sa * sgcb - ca * sb, sa * sb + ca * sgcb, cg * cb
    r00, r01, r02 = (r00 * m00 + r01 * m10 + r02 * m20, r00 * m01 + r01 * m11 + r02 * m21,
                     r00 * m02 + r01 * m12 + r02 * m22)
    r10, r11, r12 = (r10 * m00 + r11 * m10 + r12 * m20, r10 * m01 + r11 * m11 + r12 * m21,
                     r10 * m02 + r11 * m12 + r12 * m22)
    r20, r21, r22 = (r20 * m00 + r21 * m10 + r22 * m20, r20 * m01 + r21 * m11 + r22 * m21,
                     r20 * m02 + r21 * m12 + r22 * m22)
    return bk, gk, r00, r01, r02, r10, r11, r12, r20, r21, r22


@njit(**_JIT)
def angles_target(params, p, beta, gamma, rot):
    """Eq. (17)-(19) and (6) from the centres ``p`` (n+1, 3), with the forward kinematics of those angles.

    The local rotation of each GSJ (Eq. 2) takes cos/sin of beta and gamma straight from the local
    approach vector (s_beta c_gamma, -s_gamma, c_beta c_gamma), without trigonometry.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    p : numpy.ndarray
        (n+1, 3) joint centres O_0 .. O_n.
    beta, gamma : numpy.ndarray
        (n,) outputs: the joint angles, radians.
    rot : numpy.ndarray
        (3, 3) output: the tool rotation ^0R_n of the angles found.

    Returns
    -------
    tuple
        (px, py, pz): the tool point of the angles found (forward kinematics, Eq. 3).
    """
    n = beta.shape[0]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px = py = pz = 0.0
    for k in range(n):
        bk, gk, r00, r01, r02, r10, r11, r12, r20, r21, r22 = joint_step(params, p, k, r00, r01, r02, r10, r11, r12,
                                                                        r20, r21, r22)
        beta[k], gamma[k] = bk, gk
        li = params[0, k]
        px, py, pz = px + li * r02, py + li * r12, pz + li * r22
    rot[0, 0], rot[0, 1], rot[0, 2] = r00, r01, r02
    rot[1, 0], rot[1, 1], rot[1, 2] = r10, r11, r12
    rot[2, 0], rot[2, 1], rot[2, 2] = r20, r21, r22
    return px, py, pz


@njit(**_INLINE)
def within_box(params, beta, gamma):
    """Every beta_k, gamma_k inside the joint box with :data:`LIMIT_TOL` slack (NaN is outside).

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    beta, gamma : numpy.ndarray
        (n,) radians.

    Returns
    -------
    bool
    """
    for k in range(beta.shape[0]):
        if not (beta[k] >= params[3, k] - LIMIT_TOL and beta[k] <= params[4, k] + LIMIT_TOL
                and gamma[k] >= params[5, k] - LIMIT_TOL and gamma[k] <= params[6, k] + LIMIT_TOL):
            return False
    return True


@njit(**_INLINE)
def tool_errors(t, rot, px, py, pz):
    """Roll, position and approach errors of a reached tool against the target.

    roll: signed angle about the (normalized) target approach from the reached n to the target's n.

    Parameters
    ----------
    t : numpy.ndarray
        (16,) the target, row-major.
    rot : numpy.ndarray
        (3, 3) the reached tool rotation.
    px, py, pz : float
        The reached tool point.

    Returns
    -------
    tuple of float
        (roll_error, position_error, approach_error).
    """
    inv_a = 1.0 / np.sqrt(t[2] * t[2] + t[6] * t[6] + t[10] * t[10])
    ax, ay, az = t[2] * inv_a, t[6] * inv_a, t[10] * inv_a
    nrx, nry, nrz = rot[0, 0], rot[1, 0], rot[2, 0]
    ntx, nty, ntz = t[0], t[4], t[8]
    cx, cy, cz = nry * ntz - nrz * nty, nrz * ntx - nrx * ntz, nrx * nty - nry * ntx
    roll = atan2(cx * ax + cy * ay + cz * az, nrx * ntx + nry * nty + nrz * ntz)
    pe = np.sqrt((px - t[3]) ** 2 + (py - t[7]) ** 2 + (pz - t[11]) ** 2)
    ae = np.sqrt((rot[0, 2] - ax) ** 2 + (rot[1, 2] - ay) ** 2 + (rot[2, 2] - az) ** 2)
    return roll, pe, ae


@njit(**_JIT)
def solve_target(params, t, dist, br, p, beta, gamma, rot, sec_ok):
    """The closed form for one target (Eq. 4, 7-9 for i = n-2 .. 1, 17-19, 6).

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    t : numpy.ndarray
        (16,) the target ^0T_n, row-major (the last row is not read).
    dist : numpy.ndarray
        (2n-5,) distances in the paper's order (gsj_core.distances).
    br : numpy.ndarray
        (n-2,) booleans, sections i = n-2 .. 1.
    p : numpy.ndarray
        (n+1, 3) output: the joint centres (NaN unless feasible).
    beta, gamma : numpy.ndarray
        (n,) outputs: the joint angles (NaN unless feasible).
    rot : numpy.ndarray
        (3, 3) output: the tool rotation of the angles found.
    sec_ok : numpy.ndarray
        (n-2,) bool output: the sections that found their intersection (False after the first failure).

    Returns
    -------
    tuple
        (feasible, degenerate, within_limits, roll_error, position_error, approach_error).
    """
    n = beta.shape[0]
    place_tip(params, t, p)
    alive = True
    degenerate = False
    for i in range(n - 2, 0, -1):
        ok, degen = _section(params, i, p, dist, br)
        alive = alive and ok                        # a failed section fails the rest
        sec_ok[n - 2 - i] = alive
        degenerate = degenerate or degen
    if not alive:
        p[:, :] = np.nan
    px, py, pz = angles_target(params, p, beta, gamma, rot)
    within = alive and within_box(params, beta, gamma)
    roll, pe, ae = tool_errors(t, rot, px, py, pz)
    return alive, degenerate, within, roll, pe, ae


@njit(**_INLINE)
def place_tip(params, t, p):
    """O_0, O_n and O_{n-1} (Eq. 4) into ``p``.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    t : numpy.ndarray
        (16,) the target, row-major.
    p : numpy.ndarray
        (n+1, 3) output: rows 0, n-1 and n are written.
    """
    n = p.shape[0] - 1
    inv_a = 1.0 / np.sqrt(t[2] * t[2] + t[6] * t[6] + t[10] * t[10])
    ln = params[0, n - 1]
    p[0, 0] = p[0, 1] = p[0, 2] = 0.0
    p[n, 0], p[n, 1], p[n, 2] = t[3], t[7], t[11]
    p[n - 1, 0] = t[3] - ln * t[2] * inv_a                                          # Eq. (4)
    p[n - 1, 1] = t[7] - ln * t[6] * inv_a
    p[n - 1, 2] = t[11] - ln * t[10] * inv_a


@njit(**_INLINE)
def _section(params, i, p, dist, br):
    """Section i of :func:`solve_target` (Eq. 7-9) with its distances from the paper-order ``dist``."""
    k = p.shape[0] - 3 - i
    r0 = dist[2 * k + 1] if i > 1 else params[0, 0]
    return place_section(params, i, p, r0, dist[2 * k], br[k])


@njit(**_INLINE)
def _solve_pair(params, ta, da, ba, tb, db, bb, pa, pb, out_a, out_b, rot, sec_a, sec_b):
    """:func:`solve_target` for two targets a and b at once, step by step (each section, each joint of
    the one, then of the other): the two chains of dependent operations are independent, so the
    processor overlaps them. The same functions (place_section, joint_step, within_box, tool_errors) on
    the same operands as solve_target: the same results. ``out_a``, ``out_b``: (2, n) beta and gamma.
    Returns the two tuples of :func:`solve_target`."""
    n = params.shape[1]
    place_tip(params, ta, pa)
    place_tip(params, tb, pb)
    alive_a = alive_b = True
    dg_a = dg_b = False
    for i in range(n - 2, 0, -1):
        ok_a, d_a = _section(params, i, pa, da, ba)
        ok_b, d_b = _section(params, i, pb, db, bb)
        alive_a, alive_b = alive_a and ok_a, alive_b and ok_b
        sec_a[n - 2 - i], sec_b[n - 2 - i] = alive_a, alive_b
        dg_a, dg_b = dg_a or d_a, dg_b or d_b
    if not alive_a:
        pa[:, :] = np.nan
    if not alive_b:
        pb[:, :] = np.nan
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    xa = ya = za = xb = yb = zb = 0.0
    for k in range(n):                                # angles_target, the two interleaved
        out_a[0, k], out_a[1, k], a00, a01, a02, a10, a11, a12, a20, a21, a22 = joint_step(
            params, pa, k, a00, a01, a02, a10, a11, a12, a20, a21, a22)
        out_b[0, k], out_b[1, k], b00, b01, b02, b10, b11, b12, b20, b21, b22 = joint_step(
            params, pb, k, b00, b01, b02, b10, b11, b12, b20, b21, b22)
        li = params[0, k]
        xa, ya, za = xa + li * a02, ya + li * a12, za + li * a22
        xb, yb, zb = xb + li * b02, yb + li * b12, zb + li * b22
    rot[0, 0], rot[0, 1], rot[0, 2] = a00, a01, a02
    rot[1, 0], rot[1, 1], rot[1, 2] = a10, a11, a12
    rot[2, 0], rot[2, 1], rot[2, 2] = a20, a21, a22
    va = (alive_a, dg_a, alive_a and within_box(params, out_a[0], out_a[1])) + tool_errors(ta, rot, xa, ya, za)
    rot[0, 0], rot[0, 1], rot[0, 2] = b00, b01, b02
    rot[1, 0], rot[1, 1], rot[1, 2] = b10, b11, b12
    rot[2, 0], rot[2, 1], rot[2, 2] = b20, b21, b22
    vb = (alive_b, dg_b, alive_b and within_box(params, out_b[0], out_b[1])) + tool_errors(tb, rot, xb, yb, zb)
    return va, vb


@njit(**_JIT)
def check_inputs(tip, dist):
    """The value checks of :func:`gsj_core.solve`, compiled.

    Finite pose, last row [0, 0, 0, 1] (to 1e-3), finite and positive distances; then the rotation
    block: worst |R^T R - I| and smallest det R.

    Parameters
    ----------
    tip : numpy.ndarray
        (B, 16) poses, row-major.
    dist : numpy.ndarray
        (B, 2n-5) distances (or (0, 0) to check poses only).

    Returns
    -------
    tuple
        (code, worst, det_min) with code one of the ``INPUT_*`` constants (the first failure met).
    """
    code = INPUT_OK
    worst, det_min = 0.0, np.inf
    for b in range(tip.shape[0]):
        t = tip[b]
        acc = 0.0
        for k in range(16):                           # x - x is NaN exactly when x is NaN or infinite
            acc += t[k] - t[k]
        if acc != 0.0:
            return INPUT_NONFINITE_POSE, worst, det_min
        if (abs(t[12]) > 1e-3 or abs(t[13]) > 1e-3 or abs(t[14]) > 1e-3 or abs(t[15] - 1.0) > 1e-3) \
                and code == INPUT_OK:
            code = INPUT_LAST_ROW
        for k in range(3):
            for m in range(k, 3):
                s = t[k] * t[m] + t[4 + k] * t[4 + m] + t[8 + k] * t[8 + m]
                worst = max(worst, abs(s - 1.0) if k == m else abs(s))
        det = ((t[4] * t[9] - t[8] * t[5]) * t[2] + (t[8] * t[1] - t[0] * t[9]) * t[6]
               + (t[0] * t[5] - t[4] * t[1]) * t[10])
        det_min = min(det_min, det)
    for b in range(dist.shape[0]):
        acc = 0.0
        for k in range(dist.shape[1]):
            acc += dist[b, k] - dist[b, k]
        if acc != 0.0:
            return INPUT_NONFINITE_DISTANCES, worst, det_min
    if code != INPUT_OK:
        return code, worst, det_min
    for b in range(dist.shape[0]):
        for k in range(dist.shape[1]):
            if not dist[b, k] > 0:
                return INPUT_NONPOSITIVE_DISTANCES, worst, det_min
    return code, worst, det_min


@njit(**_JIT)
def solve_batch(params, tip, dist, br, fout, bout):
    """:func:`solve_target` for every row.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    tip : numpy.ndarray
        (B, 16) targets, row-major.
    dist : numpy.ndarray
        (B, 2n-5) distances.
    br : numpy.ndarray
        (B, n-2) bool branches.
    fout : numpy.ndarray
        (B, 5n+6) float output, in the order of :data:`FLOAT_FIELDS`.
    bout : numpy.ndarray
        (B, n+1) bool output, in the order of :data:`BOOL_FIELDS`.

    Returns
    -------
    tuple
        :func:`check_inputs` of ``tip`` and ``dist``, run first; the outputs are written in any case
        (the caller raises on a code other than ``INPUT_OK``, or on a bad rotation block).
    """
    checks = check_inputs(tip, dist)
    n = params.shape[1]
    rot = np.empty((3, 3))
    p = np.empty((2, n + 1, 3))                       # two targets' outputs, copied into their rows after
    ang = np.empty((2, 2, n))
    sec = np.empty((2, n - 2), np.bool_)
    count = tip.shape[0]
    for b in range(0, count, 2):                      # two at a time (_solve_pair); an odd last one paired with itself
        c = min(b + 1, count - 1)
        va, vb = _solve_pair(params, tip[b], dist[b], br[b], tip[c], dist[c], br[c], p[0], p[1], ang[0], ang[1], rot,
                             sec[0], sec[1])
        _write_row(fout[b], bout[b], p[0], ang[0], sec[0], va)
        if c > b:
            _write_row(fout[c], bout[c], p[1], ang[1], sec[1], vb)
    return checks


@njit(**_INLINE)
def _write_row(f, bo, p, ang, sec, v):
    """One target's results into its float and bool rows (the layout of FLOAT_FIELDS / BOOL_FIELDS)."""
    n = ang.shape[1]
    for k in range(n):
        f[k] = ang[0, k]
        f[n + k] = ang[1, k]
    for k in range(n + 1):
        f[2 * n + 3 * k] = p[k, 0]
        f[2 * n + 3 * k + 1] = p[k, 1]
        f[2 * n + 3 * k + 2] = p[k, 2]
    j = 5 * n + 3
    feas, degen, within, roll, pe, ae = v
    f[j], f[j + 1], f[j + 2] = roll, pe, ae
    bo[0], bo[1], bo[2] = feas, degen, within
    for k in range(n - 2):
        bo[3 + k] = sec[k]


@njit(**_JIT)
def angles_batch(params, joints, beta, gamma):
    """:func:`angles_target` for every row.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`chain_params`.
    joints : numpy.ndarray
        (B, n+1, 3) joint centres.
    beta, gamma : numpy.ndarray
        (B, n) outputs, radians.
    """
    rot = np.empty((3, 3))
    for b in range(joints.shape[0]):
        angles_target(params, joints[b], beta[b], gamma[b], rot)
