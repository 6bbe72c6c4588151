"""Compiled (numba) kernels of the closed form: per target, and in blocks of targets for a batch.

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
  checks of :class:`gsj_core.Solution`, per target / for a batch (blocks of :data:`BLOCK` targets as
  structures of arrays, each step a loop over the block that LLVM vectorizes across targets, through
  the same scalar functions: :func:`last_joint`, :func:`section_point`, :func:`joint_rotation`,
  :func:`angle_in_box`, :func:`tool_errors_of`).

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
from .elementary import atan2, atan2_inline
from .kernel_checks import (INPUT_LAST_ROW, INPUT_NONFINITE_DISTANCES, INPUT_NONFINITE_POSE,  # noqa: F401
                            INPUT_NONPOSITIVE_DISTANCES, INPUT_OK, check_inputs)
from .spheres import COLLINEAR_TOL, EXIST_TOL, TANGENT_FACTOR

__all__ = ["chain_params", "intersect", "place_section", "place_tip", "joint_step", "angles_target", "solve_target",
           "solve_batch", "angles_batch", "within_box", "tool_errors", "check_inputs", "FLOAT_FIELDS", "BOOL_FIELDS",
           "LIMIT_TOL", "INPUT_OK", "INPUT_NONFINITE_POSE", "INPUT_LAST_ROW", "INPUT_NONFINITE_DISTANCES",
           "INPUT_NONPOSITIVE_DISTANCES"]

_EPS = float(np.finfo(float).eps)
_COL2 = COLLINEAR_TOL ** 2
#: slack of the joint-limit test (as :meth:`gsj_core.Chain.within_limits`' default)
LIMIT_TOL = 1e-9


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


def _with_atan2(make):
    """Two compilations of one inlined scalar function that calls atan2: ``make(atan2)`` for the scalar
    paths (elementary.atan2 called: less to compile into every caller) and ``make(atan2_inline)`` for the
    block loops of :func:`solve_batch` (no call in the loop, so that LLVM vectorizes it)."""
    return njit(**_INLINE)(make(atan2)), njit(**_INLINE)(make(atan2_inline))


@njit(**_INLINE)
def _fmax(a, b):
    """max(a, b) as numba's builtin computes it, written out (the builtin is a call: no vectorizing)."""
    return b if b > a else a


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
    s2 = _fmax(_fmax(d2, q2), _fmax(r02, _fmax(r12, r22)))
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
    miss_tol = _fmax(tol, EXIST_TOL * s2)
    exists = z2 >= -miss_tol
    if collinear:
        consistent = abs((x - i) ** 2 + z2 - r22) <= 1e-9 * s2
        exists = consistent and exists and (d2 > _COL2 * s2)
    tangent = exists and (z2 <= tol)
    degenerate = collinear and exists and not tangent
    z = 0.0 if tangent else np.sqrt(_fmax(z2, 0.0))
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
    x, y, z, ok, degen = section_point(p[i + 1, 0], p[i + 1, 1], p[i + 1, 2], p[i + 2, 0], p[i + 2, 1], p[i + 2, 2],
                                       r0, params[0, i], lv, branch)
    p[i, 0], p[i, 1], p[i, 2] = x, y, z
    return ok, degen


@njit(**_INLINE)
def section_point(c1x, c1y, c1z, c2x, c2y, c2z, r0, r1, lv, branch):
    """O_i of a section (Eq. 7-9) from the centres c1 = O_{i+1}, c2 = O_{i+2} as floats (the scalar step
    of :func:`place_section` and of the block loops of :func:`solve_batch`).

    Parameters
    ----------
    c1x, c1y, c1z, c2x, c2y, c2z : float
        O_{i+1} and O_{i+2}.
    r0, r1, lv : float
        l_{O,i} (the distance from O_0), l_{i+1} (from O_{i+1}) and l_{v,i+1} (from O_{i+2}).
    branch : bool
        The root on the positive side of the plane (O_0, O_{i+1}, O_{i+2}).

    Returns
    -------
    tuple
        (x, y, z, ok, degenerate) as :func:`place_section`.
    """
    bx, by, bz, ezx, ezy, ezz, z, exists, tangent, degen = intersect(c1x, c1y, c1z, c2x, c2y, c2z, r0, r1, lv)
    sz = z if branch else -z
    return bx + sz * ezx, by + sz * ezy, bz + sz * ezz, exists and not degen, degen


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
    return joint_rotation(p[k + 1, 0] - p[k, 0], p[k + 1, 1] - p[k, 1], p[k + 1, 2] - p[k, 2],   # Eq. (17)
                          params[1, k], params[2, k], r00, r01, r02, r10, r11, r12, r20, r21, r22)


def _joint_rotation_of(atan2):
    """:func:`joint_rotation` calling the given atan2 (:func:`_with_atan2`)."""

    def joint_rotation(wx, wy, wz, ca, sa, r00, r01, r02, r10, r11, r12, r20, r21, r22):
        """One joint from its link vector as floats: Eq. (19), (6), then Eq. (2) (the scalar step of
        :func:`joint_step` and of the block loops of :func:`solve_batch`).

        Parameters
        ----------
        wx, wy, wz : float
            O_{k+1} - O_k (Eq. 17, unnormalized).
        ca, sa : float
            cos and sin of the twist alpha_k.
        r00, r01, r02, r10, r11, r12, r20, r21, r22 : float
            ^0R_k (row-major).

        Returns
        -------
        tuple of float
            (beta_k, gamma_k, then ^0R_{k+1} row-major).
        """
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
    return joint_rotation


joint_rotation, _joint_rotation_v = _with_atan2(_joint_rotation_of)


@njit(**_JIT, _nrt=False)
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
        if not angle_in_box(beta[k], gamma[k], params[3, k], params[4, k], params[5, k], params[6, k]):
            return False
    return True


@njit(**_INLINE)
def angle_in_box(b, g, b_lo, b_hi, g_lo, g_hi):
    """beta = ``b`` and gamma = ``g`` inside the box [b_lo, b_hi] x [g_lo, g_hi] with :data:`LIMIT_TOL` slack.

    Parameters
    ----------
    b, g : float
        The joint's angles, radians.
    b_lo, b_hi, g_lo, g_hi : float
        Its limits.

    Returns
    -------
    bool
        The test of :func:`within_box` (NaN is outside).
    """
    return (b >= b_lo - LIMIT_TOL) & (b <= b_hi + LIMIT_TOL) & (g >= g_lo - LIMIT_TOL) & (g <= g_hi + LIMIT_TOL)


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
    return tool_errors_of(t[0], t[4], t[8], t[2], t[6], t[10], t[3], t[7], t[11], rot[0, 0], rot[1, 0], rot[2, 0],
                          rot[0, 2], rot[1, 2], rot[2, 2], px, py, pz)


def _tool_errors_of(atan2):
    """:func:`tool_errors_of` calling the given atan2 (:func:`_with_atan2`)."""

    def tool_errors_of(ntx, nty, ntz, tax, tay, taz, tpx, tpy, tpz, nrx, nry, nrz, arx, ary, arz, px, py, pz):
        """:func:`tool_errors` from floats.

        Parameters
        ----------
        ntx, nty, ntz, tax, tay, taz, tpx, tpy, tpz : float
            The target's n, a (any positive length) and p.
        nrx, nry, nrz, arx, ary, arz, px, py, pz : float
            The reached tool's n, a and p.

        Returns
        -------
        tuple of float
            (roll_error, position_error, approach_error) as :func:`tool_errors`.
        """
        inv_a = 1.0 / np.sqrt(tax * tax + tay * tay + taz * taz)
        ax, ay, az = tax * inv_a, tay * inv_a, taz * inv_a
        cx, cy, cz = nry * ntz - nrz * nty, nrz * ntx - nrx * ntz, nrx * nty - nry * ntx
        roll = atan2(cx * ax + cy * ay + cz * az, nrx * ntx + nry * nty + nrz * ntz)
        pe = np.sqrt((px - tpx) ** 2 + (py - tpy) ** 2 + (pz - tpz) ** 2)
        ae = np.sqrt((arx - ax) ** 2 + (ary - ay) ** 2 + (arz - az) ** 2)
        return roll, pe, ae
    return tool_errors_of


tool_errors_of, _tool_errors_of_v = _with_atan2(_tool_errors_of)


@njit(**_JIT, _nrt=False)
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
    p[0, 0] = p[0, 1] = p[0, 2] = 0.0
    p[n, 0], p[n, 1], p[n, 2] = t[3], t[7], t[11]
    p[n - 1, 0], p[n - 1, 1], p[n - 1, 2] = last_joint(params[0, n - 1], t[3], t[7], t[11], t[2], t[6], t[10])


@njit(**_INLINE)
def last_joint(ln, px, py, pz, ax, ay, az):
    """O_{n-1} = p_n - l_n a_n (Eq. 4), a_n normalized (:func:`place_tip`'s step).

    Parameters
    ----------
    ln : float
        The last link's length l_n.
    px, py, pz, ax, ay, az : float
        The tool point p_n and approach a_n (any positive length) of the target.

    Returns
    -------
    tuple of float
        O_{n-1}.
    """
    inv_a = 1.0 / np.sqrt(ax * ax + ay * ay + az * az)
    return px - ln * ax * inv_a, py - ln * ay * inv_a, pz - ln * az * inv_a


@njit(**_INLINE)
def _section(params, i, p, dist, br):
    """Section i of :func:`solve_target` (Eq. 7-9) with its distances from the paper-order ``dist``."""
    k = p.shape[0] - 3 - i
    r0 = dist[2 * k + 1] if i > 1 else params[0, 0]
    return place_section(params, i, p, r0, dist[2 * k], br[k])


#: precedence of check_inputs' codes, as it returns them for a whole batch (non-finite pose first)
_CODE_RANK = (0, 4, 2, 3, 1)
#: targets per block of :func:`solve_batch` (each step of the equations is a loop over the block's lanes)
BLOCK = 64


@njit(**_JIT)
def solve_batch(params, tip, dist, br, fout, bout):
    """:func:`solve_target` for every row, in blocks of :data:`BLOCK` targets.

    Structure of arrays: each step of the equations (Eq. 4; each section's Eq. 7-9; each joint's
    Eq. 17-19, 6 and 2; the box; the tool errors) is a loop over the block's lanes calling the same
    inlined scalar functions as :func:`solve_target` (:func:`last_joint`, :func:`section_point`,
    :func:`joint_rotation`, :func:`angle_in_box`, :func:`tool_errors_of`) on per-lane arrays, without
    calls or branches that LLVM cannot turn into selects, so that it vectorizes across targets. The
    operations are solve_target's in the same order (no fused multiply-adds): the results are equal bit
    for bit.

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
        :func:`check_inputs` of ``tip`` and ``dist`` (run block by block, the codes combined in its
        order of precedence); the outputs are written in any case (the caller raises on a code other
        than ``INPUT_OK``, or on a bad rotation block).
    """
    n = params.shape[1]
    count = tip.shape[0]
    code, worst, det_min = INPUT_OK, 0.0, np.inf
    # per-lane rows (lane j: target b0 + j), split by role so that a lane loop needs few run-time alias
    # checks between arrays (LLVM allows 8); within an array its rows lie a constant distance apart
    pc = np.empty((3 * (n + 1), BLOCK))              # row 3i + c: coordinate c of O_i
    ang = np.empty((2 * n, BLOCK))                   # beta_k, then gamma_k
    acc = np.empty((17, BLOCK))                      # ^0R_k row-major, the tool point, a link vector, angles
    flag = np.empty((n + 1, BLOCK), np.bool_)        # alive, degenerate, within, section_feasible
    if pc.shape[1] != BLOCK or ang.shape[1] != BLOCK or acc.shape[1] != BLOCK or flag.shape[1] != BLOCK:
        raise AssertionError("solve_batch: lane arrays")  # never: tells LLVM the row stride (a constant)
    for b0 in range(0, count, BLOCK):
        b1 = min(b0 + BLOCK, count)
        c, w, d = check_inputs(tip[b0:b1], dist[b0:b1])    # the block's rows, read again while in cache
        code = c if _CODE_RANK[c] > _CODE_RANK[code] else code
        worst, det_min = max(worst, w), min(det_min, d)
        _solve_block(params, tip[b0:b1], dist[b0:b1], br[b0:b1], pc, ang, acc, flag)
        _write_block(fout[b0:b1], bout[b0:b1], pc, ang, acc, flag)
    return code, worst, det_min


@njit(**_INLINE)
def _solve_block(params, tip, dist, br, pc, ang, acc, flag):
    """The rows of ``tip`` (at most BLOCK) through the closed form into the lanes of pc, ang, acc and
    flag (:func:`solve_batch`'s layout); rows 9-11 of acc are left holding the roll, position and
    approach errors."""
    n = params.shape[1]
    nb = tip.shape[0]
    ln = params[0, n - 1]
    for j in range(nb):                               # Eq. (4)
        pc[0, j] = pc[1, j] = pc[2, j] = 0.0
        pc[3 * n, j], pc[3 * n + 1, j], pc[3 * n + 2, j] = tip[j, 3], tip[j, 7], tip[j, 11]
        pc[3 * n - 3, j], pc[3 * n - 2, j], pc[3 * n - 1, j] = last_joint(ln, tip[j, 3], tip[j, 7], tip[j, 11],
                                                                          tip[j, 2], tip[j, 6], tip[j, 10])
        flag[0, j], flag[1, j] = True, False
    for i in range(n - 2, 0, -1):                     # Eq. (7)-(9), section by section
        k = n - 2 - i
        r1 = params[0, i]
        c, e, first = 3 * i, 2 * k + 1 if i > 1 else 2 * k, i == 1
        l1 = params[0, 0]
        for j in range(nb):
            r0 = dist[j, e]                           # l_O,i; for section 1, l_1 (read unconditionally: a select)
            r0 = l1 if first else r0
            x, y, z, ok, degen = section_point(pc[c + 3, j], pc[c + 4, j], pc[c + 5, j], pc[c + 6, j], pc[c + 7, j],
                                               pc[c + 8, j], r0, r1, dist[j, 2 * k], br[j, k])
            pc[c, j], pc[c + 1, j], pc[c + 2, j] = x, y, z
            alive = flag[0, j] & ok                   # a failed section fails the rest
            flag[0, j] = alive
            flag[3 + k, j] = alive
            flag[1, j] = flag[1, j] | degen
    for r in range(3 * (n + 1)):                      # NaN centres where a section failed
        for j in range(nb):
            pc[r, j] = pc[r, j] if flag[0, j] else np.nan
    for r in range(12):
        v = 1.0 if r == 0 or r == 4 or r == 8 else 0.0
        for j in range(nb):
            acc[r, j] = v
    for k in range(n):                                # Eq. (17)-(19), (6), (2) and the tool point (Eq. 3)
        ca, sa, lk = params[1, k], params[2, k], params[0, k]
        c = 3 * k
        for j in range(nb):                           # the link vector O_{k+1} - O_k (Eq. 17) into rows 12-14
            acc[12, j] = pc[c + 3, j] - pc[c, j]
            acc[13, j] = pc[c + 4, j] - pc[c + 1, j]
            acc[14, j] = pc[c + 5, j] - pc[c + 2, j]
        for j in range(nb):
            bk, gk, r00, r01, r02, r10, r11, r12, r20, r21, r22 = _joint_rotation_v(
                acc[12, j], acc[13, j], acc[14, j], ca, sa, acc[0, j], acc[1, j], acc[2, j], acc[3, j], acc[4, j],
                acc[5, j], acc[6, j], acc[7, j], acc[8, j])
            acc[15, j], acc[16, j] = bk, gk
            acc[0, j], acc[1, j], acc[2, j], acc[3, j], acc[4, j], acc[5, j] = r00, r01, r02, r10, r11, r12
            acc[6, j], acc[7, j], acc[8, j] = r20, r21, r22
            acc[9, j], acc[10, j], acc[11, j] = acc[9, j] + lk * r02, acc[10, j] + lk * r12, acc[11, j] + lk * r22
        for j in range(nb):
            ang[k, j], ang[n + k, j] = acc[15, j], acc[16, j]
    for j in range(nb):
        flag[2, j] = flag[0, j]
    for k in range(n):                                # the joint box
        b_lo, b_hi, g_lo, g_hi = params[3, k], params[4, k], params[5, k], params[6, k]
        for j in range(nb):
            flag[2, j] = flag[2, j] & angle_in_box(ang[k, j], ang[n + k, j], b_lo, b_hi, g_lo, g_hi)
    for j in range(nb):                               # the tool errors against the target
        roll, pe, ae = _tool_errors_of_v(tip[j, 0], tip[j, 4], tip[j, 8], tip[j, 2], tip[j, 6], tip[j, 10], tip[j, 3],
                                      tip[j, 7], tip[j, 11], acc[0, j], acc[3, j], acc[6, j], acc[2, j], acc[5, j],
                                      acc[8, j], acc[9, j], acc[10, j], acc[11, j])
        acc[9, j], acc[10, j], acc[11, j] = roll, pe, ae


@njit(**_INLINE)
def _write_block(fout, bout, pc, ang, acc, flag):
    """The lanes of a block into their float and bool rows (the layout of FLOAT_FIELDS / BOOL_FIELDS:
    beta, gamma, joints, then the three errors; the flags), row by row (contiguous stores)."""
    n = bout.shape[1] - 1
    for j in range(fout.shape[0]):
        for r in range(2 * n):
            fout[j, r] = ang[r, j]
        for r in range(3 * (n + 1)):
            fout[j, 2 * n + r] = pc[r, j]
        for r in range(3):
            fout[j, 5 * n + 3 + r] = acc[9 + r, j]
        for r in range(n + 1):
            bout[j, r] = flag[r, j]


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
