"""The roll closed in joint space: damped Gauss-Newton on the full 6-D pose from a closed-form start (compiled).

The closed form (Eq. 4, 7-9, 17-19, 6) meets p_n and a_n exactly for any feasible distances; the roll
about the tool axis is what is left (MATH.md). :func:`close_pose` starts from the angles of such a
configuration and moves all 2n angles at once: Gauss-Newton steps on the 6-D error of the forward
kinematics (Eq. 1-3) with the geometric Jacobian, the steps damped (Levenberg-Marquardt in the 6-D
task space), every iterate clamped into the joint box and the joints that meet a bound held there
(an active set). The answer is then turned back into distances and branches (the inverse map of
Eq. 7-9, as :func:`gsj_core.distances_from_joints`), so that :func:`gsj_core.kernels.solve_target`
on them gives the verdict: the closed form, not this iteration, decides a success.

* :func:`tool_frame` : the orthonormal goal frame of a target (its approach, its n projected
  perpendicular to it), the one whose zero error means roll, approach and position errors all zero.
* :func:`pose_jacobian` : forward kinematics (Eq. 1-3) of the angles, the 6-D error and the 6 x 2n
  geometric Jacobian.
* :func:`gram6` : the damped 6 x 6 Gram matrix J J^T + mu I of the free joints' columns.
* :func:`ldl_solve6` : its 6 x 6 damped normal equations, L D L^T.
* :func:`close_pose`, :func:`close_pose_in` : the iteration (the latter with its scratch given).
* :func:`distances_of_centres` : joint centres -> distances and branches (paper order).

Compiled with ``cache=True`` like gsj_core.kernels; the chain enters as
:func:`gsj_core.kernels.chain_params`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .elementary import sin_cos

__all__ = ["tool_frame", "pose_jacobian", "gram6", "ldl_solve6", "close_pose", "close_pose_in", "distances_of_centres"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT, _nrt=False)
def tool_frame(t, goal):
    """The goal frame of target ``t``: a = its normalized approach, n = its n made perpendicular to a.

    The roll error of :func:`gsj_core.kernels.tool_errors` is the angle about a from the reached n to
    the target's n, which is the angle to this frame's n; so a reached rotation equal to this frame
    has zero roll and approach errors even where the target's rotation block is orthonormal only to
    its tolerance.

    Parameters
    ----------
    t : numpy.ndarray
        (16,) the target, row-major.
    goal : numpy.ndarray
        (12,) output: the columns n, s, a of the goal rotation, then the tool point.
    """
    inv_a = 1.0 / np.sqrt(t[2] * t[2] + t[6] * t[6] + t[10] * t[10])
    ax, ay, az = t[2] * inv_a, t[6] * inv_a, t[10] * inv_a
    d = t[0] * ax + t[4] * ay + t[8] * az
    nx, ny, nz = t[0] - d * ax, t[4] - d * ay, t[8] - d * az
    inv_n = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx * inv_n, ny * inv_n, nz * inv_n
    goal[0], goal[1], goal[2] = nx, ny, nz
    goal[3], goal[4], goal[5] = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    goal[6], goal[7], goal[8] = ax, ay, az
    goal[9], goal[10], goal[11] = t[3], t[7], t[11]


@njit(**_JIT, inline="always")
def pose_jacobian(params, beta, gamma, goal, free_roll, p, err, jac):
    """Forward kinematics (Eq. 1-3) of the angles, the 6-D error to ``goal`` and the geometric Jacobian.

    A_k = Ry(beta_k) Rx(gamma_k) Rz(alpha_k) Tz(l_k): joint beta_k turns about the y axis of frame
    k-1, joint gamma_k about the x axis of frame k-1 turned by beta_k, both through O_{k-1}.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`gsj_core.kernels.chain_params`.
    beta, gamma : numpy.ndarray
        (n,) the angles, radians.
    goal : numpy.ndarray
        (12,) from :func:`tool_frame`.
    free_roll : bool
        Meet position and approach only: the last three rows are then a_goal - a_n and d a_n / dq.
    p : numpy.ndarray
        (n+1, 3) output: the joint centres O_0 .. O_n.
    err : numpy.ndarray
        (6,) output: the position error p_goal - p_n, then the rotation error
        (n x n_goal + s x s_goal + a x a_goal) / 2 (zero exactly when the rotations agree), or with
        ``free_roll`` the approach error a_goal - a_n.
    jac : numpy.ndarray
        (6, 2n) output, or (6, 0) to skip it: the geometric Jacobian, column 2k for beta_k, 2k+1 for
        gamma_k: (axis x (p_n - O_{k-1}), axis), the velocity of the tool point and the angular
        velocity of the tool frame per unit joint rate (the Gauss-Newton step is J^+ err).

    Returns
    -------
    float
        The squared norm of ``err``.
    """
    n = beta.shape[0]
    c0x, c0y, c0z = 1.0, 0.0, 0.0                     # the columns of R_{k-1}
    c1x, c1y, c1z = 0.0, 1.0, 0.0
    c2x, c2y, c2z = 0.0, 0.0, 1.0
    px = py = pz = 0.0
    p[0, 0] = p[0, 1] = p[0, 2] = 0.0
    full = jac.shape[1] > 0
    for k in range(n):
        sb, cb = sin_cos(beta[k])
        sg, cg = sin_cos(gamma[k])
        ca, sa = params[1, k], params[2, k]
        if full:                                      # axis of beta_k: y of frame k-1
            jac[3, 2 * k], jac[4, 2 * k], jac[5, 2 * k] = c1x, c1y, c1z
        d0x, d0y, d0z = cb * c0x - sb * c2x, cb * c0y - sb * c2y, cb * c0z - sb * c2z     # R Ry(beta)
        d2x, d2y, d2z = sb * c0x + cb * c2x, sb * c0y + cb * c2y, sb * c0z + cb * c2z
        if full:                                      # axis of gamma_k: x after Ry(beta_k)
            jac[3, 2 * k + 1], jac[4, 2 * k + 1], jac[5, 2 * k + 1] = d0x, d0y, d0z
        e1x, e1y, e1z = cg * c1x + sg * d2x, cg * c1y + sg * d2y, cg * c1z + sg * d2z     # Rx(gamma)
        e2x, e2y, e2z = cg * d2x - sg * c1x, cg * d2y - sg * c1y, cg * d2z - sg * c1z
        c0x, c0y, c0z = ca * d0x + sa * e1x, ca * d0y + sa * e1y, ca * d0z + sa * e1z     # Rz(alpha)
        c1x, c1y, c1z = ca * e1x - sa * d0x, ca * e1y - sa * d0y, ca * e1z - sa * d0z
        c2x, c2y, c2z = e2x, e2y, e2z
        li = params[0, k]
        px, py, pz = px + li * c2x, py + li * c2y, pz + li * c2z                           # Eq. (3)
        p[k + 1, 0], p[k + 1, 1], p[k + 1, 2] = px, py, pz
    err[0], err[1], err[2] = goal[9] - px, goal[10] - py, goal[11] - pz
    g = goal
    if free_roll:
        err[3], err[4], err[5] = g[6] - c2x, g[7] - c2y, g[8] - c2z
    else:
        err[3] = 0.5 * ((c0y * g[2] - c0z * g[1]) + (c1y * g[5] - c1z * g[4]) + (c2y * g[8] - c2z * g[7]))
        err[4] = 0.5 * ((c0z * g[0] - c0x * g[2]) + (c1z * g[3] - c1x * g[5]) + (c2z * g[6] - c2x * g[8]))
        err[5] = 0.5 * ((c0x * g[1] - c0y * g[0]) + (c1x * g[4] - c1y * g[3]) + (c2x * g[7] - c2y * g[6]))
    if full:
        for j in range(2 * n):                        # linear part: axis x (p_n - O_{k-1})
            k = j // 2
            wx, wy, wz = jac[3, j], jac[4, j], jac[5, j]
            rx, ry, rz = px - p[k, 0], py - p[k, 1], pz - p[k, 2]
            jac[0, j], jac[1, j], jac[2, j] = wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx
            if free_roll:                             # d a_n / dq = axis x a_n
                jac[3, j], jac[4, j], jac[5, j] = wy * c2z - wz * c2y, wz * c2x - wx * c2z, wx * c2y - wy * c2x
    s = 0.0
    for e in range(6):
        s += err[e] * err[e]
    return s


@njit(**_JIT, inline="always")
def gram6(jac, held, masked, mu, a):
    """The damped Gram matrix J J^T + mu I of a 6 x q Jacobian, over the columns not held (lower triangle).

    The 21 sums are kept in registers and advanced column by column: 21 independent chains of
    additions instead of 21 chains one after another (each sum is still added in the order of the
    columns, so the result is that of the sums written out entry by entry, bit for bit).

    Parameters
    ----------
    jac : numpy.ndarray
        (6, q) float.
    held : numpy.ndarray
        (q,) bool: the columns left out when ``masked``.
    masked : bool
        Leave out the columns where ``held`` is True (else every column counts).
    mu : float
        Added to the diagonal.
    a : numpy.ndarray
        (6, 6) float output; its lower triangle is written (the upper one is not).
    """
    a00 = a10 = a11 = a20 = a21 = a22 = a30 = a31 = a32 = a33 = 0.0
    a40 = a41 = a42 = a43 = a44 = a50 = a51 = a52 = a53 = a54 = a55 = 0.0
    for j in range(jac.shape[1]):
        if masked and held[j]:
            continue
        j0, j1, j2, j3, j4, j5 = jac[0, j], jac[1, j], jac[2, j], jac[3, j], jac[4, j], jac[5, j]
        a00 += j0 * j0
        a10 += j1 * j0
        a11 += j1 * j1
        a20 += j2 * j0
        a21 += j2 * j1
        a22 += j2 * j2
        a30 += j3 * j0
        a31 += j3 * j1
        a32 += j3 * j2
        a33 += j3 * j3
        a40 += j4 * j0
        a41 += j4 * j1
        a42 += j4 * j2
        a43 += j4 * j3
        a44 += j4 * j4
        a50 += j5 * j0
        a51 += j5 * j1
        a52 += j5 * j2
        a53 += j5 * j3
        a54 += j5 * j4
        a55 += j5 * j5
    a[0, 0] = a00 + mu
    a[1, 0], a[1, 1] = a10, a11 + mu
    a[2, 0], a[2, 1], a[2, 2] = a20, a21, a22 + mu
    a[3, 0], a[3, 1], a[3, 2], a[3, 3] = a30, a31, a32, a33 + mu
    a[4, 0], a[4, 1], a[4, 2], a[4, 3], a[4, 4] = a40, a41, a42, a43, a44 + mu
    a[5, 0], a[5, 1], a[5, 2], a[5, 3], a[5, 4], a[5, 5] = a50, a51, a52, a53, a54, a55 + mu


@njit(**_JIT, inline="always")
def ldl_solve6(a, y):
    """a x = y for a symmetric positive definite 6 x 6 ``a`` given by its lower triangle: a = L D L^T in
    place (unit L below the diagonal, D on it; the upper triangle holds the products L_jk D_k), then
    two substitutions and one scaling; x overwrites y. False if not positive definite (some D_j <= 0,
    the test of a Cholesky factorization). One division per column and six independent ones for the
    scaling, no square root: a shorter chain of dependent long-latency operations than Cholesky's.

    Parameters
    ----------
    a : numpy.ndarray
        (6, 6) float; its lower triangle is the matrix (the upper one is not read); overwritten.
    y : numpy.ndarray
        (6,) float, the right-hand side; overwritten with the solution.

    Returns
    -------
    bool
        False (``y`` then undefined) when the matrix is not positive definite.
    """
    for j in range(6):
        s = a[j, j]
        for k in range(j):
            w = a[j, k] * a[k, k]                     # L_jk D_k
            a[k, j] = w
            s -= a[j, k] * w
        if not s > 0.0:
            return False
        a[j, j] = s
        inv = 1.0 / s
        for i in range(j + 1, 6):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[k, j]
            a[i, j] = t * inv
    for i in range(6):                                # L z = y
        s = y[i]
        for k in range(i):
            s -= a[i, k] * y[k]
        y[i] = s
    for i in range(6):                                # D w = z
        y[i] = y[i] / a[i, i]
    for i in range(5, -1, -1):                        # L^T x = w
        s = y[i]
        for k in range(i + 1, 6):
            s -= a[k, i] * y[k]
        y[i] = s
    return True


#: :func:`close_pose` gives up when |err|^2 is still above SLOW_COST after SLOW_ITERS steps (a start that
#: converges at all converges quadratically from a closed-form start)
SLOW_ITERS = 5
SLOW_COST = 1e-8


@njit(**_JIT)
def close_pose(params, goal, free_roll, beta, gamma, p, jac, a, vec, trial, held, iters, tol, ctr):
    """Damped Gauss-Newton on the 6-D error from the angles ``beta``, ``gamma`` (module doc), in place.

    Each step: dq = J^T (J J^T + mu I)^-1 err over the joints not held at a bound, the new angles
    clamped into the joint box; a joint the start or a step takes out of the box is clamped and held
    at its bound (an active set), and released when the step with every joint free would move it back
    into the box. A step that does not lower |err| is retried, with the
    new held set if it grew, else with mu x 10 (up to 8 times); an accepted one divides mu by 10.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`gsj_core.kernels.chain_params`.
    goal : numpy.ndarray
        (12,) from :func:`tool_frame`.
    free_roll : bool
        Meet position and approach only (:func:`pose_jacobian`).
    beta, gamma : numpy.ndarray
        (n,) the start, clamped into the box first; updated in place to the last accepted iterate.
    p : numpy.ndarray
        (n+1, 3) output: the joint centres of the angles returned when |err| <= tol (else scratch).
    jac, a, vec, trial, held : numpy.ndarray
        Scratch: (6, 2n) or (12, 2n), (6, 6), (3, 6), (2, n) floats and (2n,) bool. Each trial step's
        forward kinematics computes its Jacobian too, so that an accepted step needs no second one: with
        (12, 2n) the trial's goes into rows 6-11, with (6, 2n) into a (12, 2n) array allocated per call.
    iters : int
        Largest number of Jacobians computed.
    tol : float
        Stop once |err| <= tol.
    ctr : numpy.ndarray
        (1,) int64, incremented per forward kinematics (the count of configurations built).

    Returns
    -------
    float
        |err| of the angles left in ``beta``, ``gamma``.
    """
    q = 2 * beta.shape[0]
    if jac.shape[0] < 12:
        return close_pose_in(params, goal, free_roll, beta, gamma, p, np.empty((12, q)), a, vec, trial, held, iters, tol,
                           ctr)
    return close_pose_in(params, goal, free_roll, beta, gamma, p, jac, a, vec, trial, held, iters, tol, ctr)


@njit(**_JIT, _nrt=False)
def close_pose_in(params, goal, free_roll, beta, gamma, p, buf, a, vec, trial, held, iters, tol, ctr):
    """:func:`close_pose` with a (12, 2n) Jacobian scratch ``buf`` (the iterate's rows 0-5, the trial's 6-11).

    Compiled without numba's reference counting (``_nrt=False``: it allocates nothing and keeps no array
    beyond the call), so that a call does not pay an atomic increment and decrement per array argument.

    Parameters
    ----------
    params, goal, free_roll, beta, gamma, p, a, vec, trial, held, iters, tol, ctr
        As :func:`close_pose`.
    buf : numpy.ndarray
        (12, 2n) float scratch.

    Returns
    -------
    float
        As :func:`close_pose`.
    """
    n = beta.shape[0]
    q = 2 * n
    err, terr, y = vec[0], vec[1], vec[2]
    tb, tg = trial[0], trial[1]
    jac, jt = buf[0:6], buf[6:12]                     # the iterate's Jacobian and the trial's
    for k in range(n):                                # the start clamped into the box; what was outside is held
        lo, hi = params[3, k], params[4, k]
        held[2 * k] = not lo < beta[k] < hi
        beta[k] = min(max(beta[k], lo), hi)
        lo, hi = params[5, k], params[6, k]
        held[2 * k + 1] = not lo < gamma[k] < hi
        gamma[k] = min(max(gamma[k], lo), hi)
    ctr[0] += 1
    cost = pose_jacobian(params, beta, gamma, goal, free_roll, p, err, jac)
    tol2 = tol * tol
    mu = 1e-10
    for it in range(iters):
        if not cost > tol2:
            break
        free = 0
        for j in range(q):
            free += not held[j]
        if it >= SLOW_ITERS and cost > SLOW_COST:    # hopeless: a start that converges does so fast
            break
        if free < q:                                  # release the held joints that the step with every
            gram6(jac, held, False, mu, a)            # joint free moves back into the box
            for e in range(6):
                y[e] = err[e]
            if ldl_solve6(a, y):
                for j in range(q):
                    if held[j]:
                        d = 0.0
                        for e in range(6):
                            d += jac[e, j] * y[e]
                        qj = beta[j // 2] if j % 2 == 0 else gamma[j // 2]
                        lo, hi = params[3 + 2 * (j % 2), j // 2], params[4 + 2 * (j % 2), j // 2]
                        if (qj <= lo and d > 0.0) or (qj >= hi and d < 0.0):
                            held[j] = False
                            free += 1
        if free < 6:                                  # too few joints left for the 6-D error
            break
        accepted = False
        tc = cost
        tries = 0
        while tries < 8:
            gram6(jac, held, True, mu, a)             # J J^T + mu I over the free joints, lower triangle
            for e in range(6):
                y[e] = err[e]
            if not ldl_solve6(a, y):
                mu *= 10.0
                tries += 1
                continue
            newly = False
            for j in range(q):
                k = j // 2
                qj = beta[k] if j % 2 == 0 else gamma[k]
                lo, hi = params[3 + 2 * (j % 2), k], params[4 + 2 * (j % 2), k]
                if held[j]:
                    v = qj
                else:
                    d = 0.0
                    for e in range(6):
                        d += jac[e, j] * y[e]
                    v = qj + d
                    if not lo < v < hi:               # a bound met: held there from now on
                        held[j] = True
                        newly = True
                        v = min(max(v, lo), hi)
                if j % 2 == 0:
                    tb[k] = v
                else:
                    tg[k] = v
            ctr[0] += 1
            tc = pose_jacobian(params, tb, tg, goal, free_roll, p, terr, jt)
            if tc < cost:
                accepted = True
                break
            if not newly:                             # the same free set again: damp more
                mu *= 10.0
                tries += 1
        if not accepted:
            break
        for k in range(n):
            beta[k], gamma[k] = tb[k], tg[k]
        mu = max(mu * 0.1, 1e-14)
        cost = tc                                     # the trial's error, centres and Jacobian are the iterate's
        err, terr = terr, err
        jac, jt = jt, jac
    return np.sqrt(cost)


@njit(**_JIT, _nrt=False)
def distances_of_centres(p, dist, br):
    """The inverse map of Eq. (7)-(9): joint centres -> distances (paper order) and branches.

    As :func:`gsj_core.distances_from_joints`: l_{v,i+1} = |O_{i+2} - O_i|, l_{O,i} = |O_i| (i >= 2),
    branch of section i: O_i . (O_{i+1} x O_{i+2}) >= 0.

    Parameters
    ----------
    p : numpy.ndarray
        (n+1, 3) joint centres, O_0 = 0.
    dist : numpy.ndarray
        (2n-5,) output.
    br : numpy.ndarray
        (n-2,) bool output, sections i = n-2 .. 1.
    """
    n = p.shape[0] - 1
    for i in range(n - 2, 0, -1):
        k = n - 2 - i
        dist[2 * k] = np.sqrt((p[i + 2, 0] - p[i, 0]) ** 2 + (p[i + 2, 1] - p[i, 1]) ** 2
                              + (p[i + 2, 2] - p[i, 2]) ** 2)
        if i > 1:
            dist[2 * k + 1] = np.sqrt(p[i, 0] ** 2 + p[i, 1] ** 2 + p[i, 2] ** 2)
        cx = p[i + 1, 1] * p[i + 2, 2] - p[i + 1, 2] * p[i + 2, 1]
        cy = p[i + 1, 2] * p[i + 2, 0] - p[i + 1, 0] * p[i + 2, 2]
        cz = p[i + 1, 0] * p[i + 2, 1] - p[i + 1, 1] * p[i + 2, 0]
        br[k] = p[i, 0] * cx + p[i, 1] * cy + p[i, 2] * cz >= 0.0
