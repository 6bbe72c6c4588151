"""The damped-least-squares iteration of :func:`gsj_core.dls_ik`, compiled (numba): one seed at a time.

The same iteration as :mod:`gsj_core.numerical` (its module doc: forward kinematics Eq. 1-3 of the
angles, the residual of position and approach, the analytic Jacobian from the joint axes, the step
dq = J^T (J J^T + lambda^2 I)^-1 e by the 6 x 6 LDL^T solve of :func:`gsj_core.ik_joint.ldl_solve6`, scaled to ``max_step``, the joint box by
clamping), written per seed for the small batches of the planners (a start configuration from a few
hundred seeds, one predictor per path waypoint), where the numpy version's cost is its per-iteration
overhead. :func:`gsj_core.dls_ik` calls :func:`dls_batch` with ``compiled=True``; the two agree to
rounding (tests/core/test_dls_kernel.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .ik_joint import gram6, ldl_solve6

__all__ = ["dls_batch"]

#: gram6's mask, unused here (every column counts)
_NONE_HELD = np.zeros(0, np.bool_)


@njit(cache=True, error_model="numpy")
def _errors_and_step(lengths, ca, sa, q, tp, ta, lam2, jac, res, step):
    """Position and approach errors of angles q (2n,) against targets tp, ta (3,); when ``step``, the
    DLS step into res[6:6+2n] (jac (6, 2n) and res scratch)."""
    n = lengths.shape[0]
    c0x, c0y, c0z = 1.0, 0.0, 0.0
    c1x, c1y, c1z = 0.0, 1.0, 0.0
    c2x, c2y, c2z = 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    piv = np.empty((n, 3))
    ax = np.empty((2 * n, 3))
    for i in range(n):
        piv[i, 0], piv[i, 1], piv[i, 2] = px, py, pz
        ax[i, 0], ax[i, 1], ax[i, 2] = c1x, c1y, c1z                     # R_{i-1} y
        cb, sb = math.cos(q[i]), math.sin(q[i])
        cg, sg = math.cos(q[n + i]), math.sin(q[n + i])
        c0x, c2x = c0x * cb - c2x * sb, c0x * sb + c2x * cb               # R R_y(beta)
        c0y, c2y = c0y * cb - c2y * sb, c0y * sb + c2y * cb
        c0z, c2z = c0z * cb - c2z * sb, c0z * sb + c2z * cb
        ax[n + i, 0], ax[n + i, 1], ax[n + i, 2] = c0x, c0y, c0z          # R_{i-1} R_y(beta_i) x
        c1x, c2x = c1x * cg + c2x * sg, c2x * cg - c1x * sg               # R R_x(gamma)
        c1y, c2y = c1y * cg + c2y * sg, c2y * cg - c1y * sg
        c1z, c2z = c1z * cg + c2z * sg, c2z * cg - c1z * sg
        c0x, c1x = c0x * ca[i] + c1x * sa[i], c1x * ca[i] - c0x * sa[i]   # R R_z(alpha)
        c0y, c1y = c0y * ca[i] + c1y * sa[i], c1y * ca[i] - c0y * sa[i]
        c0z, c1z = c0z * ca[i] + c1z * sa[i], c1z * ca[i] - c0z * sa[i]
        px, py, pz = px + lengths[i] * c2x, py + lengths[i] * c2y, pz + lengths[i] * c2z   # T_z(l)
    e = res
    e[0], e[1], e[2] = tp[0] - px, tp[1] - py, tp[2] - pz
    e[3], e[4], e[5] = ta[0] - c2x, ta[1] - c2y, ta[2] - c2z
    ep = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    ea = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
    if not step:
        return ep, ea
    for j in range(2 * n):
        k = j % n
        lx, ly, lz = px - piv[k, 0], py - piv[k, 1], pz - piv[k, 2]
        wx, wy, wz = ax[j, 0], ax[j, 1], ax[j, 2]
        jac[0, j], jac[1, j], jac[2, j] = wy * lz - wz * ly, wz * lx - wx * lz, wx * ly - wy * lx
        jac[3, j], jac[4, j], jac[5, j] = wy * c2z - wz * c2y, wz * c2x - wx * c2z, wx * c2y - wy * c2x
    a = np.empty((6, 6))
    gram6(jac, _NONE_HELD, False, lam2, a)                                # J J^T + lambda^2 I, lower triangle
    x = res[:6].copy()                                                    # e, solved in place
    ldl_solve6(a, x)                      # (J J^T + lambda^2 I) x = e; positive definite: damping > 0
    for k in range(2 * n):                                                # dq = J^T x
        s = 0.0
        for i in range(6):
            s += jac[i, k] * x[i]
        res[6 + k] = s
    return ep, ea


@njit(cache=True, error_model="numpy")
def dls_batch(lengths, twists, lo, hi, target_p, target_a, q0, iters, damping, tol, max_step):
    """The DLS iteration of :func:`gsj_core.dls_ik` for every seed (compiled, one seed at a time).

    Parameters
    ----------
    lengths, twists : numpy.ndarray
        (n,) the chain's link lengths and twists.
    lo, hi : numpy.ndarray
        (2n,) the joint box, beta_1..beta_n then gamma_1..gamma_n (rad).
    target_p, target_a : numpy.ndarray
        (B, 3) target positions and unit approach vectors.
    q0 : numpy.ndarray
        (B, 2n) seeds (clamped into the box first).
    iters : int
        DLS steps at most.
    damping, tol : float
    max_step : float
        Largest change of an angle per step (rad); <= 0: no limit.

    Returns
    -------
    tuple of numpy.ndarray
        q (B, 2n) final angles, success (B,) bool, iterations (B,) int (``iters`` where it failed),
        position and approach errors (B,).
    """
    B, m = q0.shape
    n = m // 2
    ca, sa = np.cos(twists), np.sin(twists)
    lam2 = damping * damping
    out = np.empty((B, m))
    success = np.zeros(B, np.bool_)
    iterations = np.full(B, iters, np.int64)
    pos_err = np.empty(B)
    app_err = np.empty(B)
    jac = np.empty((6, m))
    res = np.empty(6 + m)
    q = np.empty(m)
    for b in range(B):
        for k in range(m):
            q[k] = min(max(q0[b, k], lo[k]), hi[k])
        for it in range(iters + 1):
            step = it < iters
            ep, ea = _errors_and_step(lengths, ca, sa, q, target_p[b], target_a[b], lam2, jac, res, step)
            if ep <= tol and ea <= tol:
                success[b] = True
                iterations[b] = it
                break
            if not step:
                break
            scale = 1.0
            if max_step > 0.0:
                big = 0.0
                for k in range(m):
                    big = max(big, abs(res[6 + k]))
                scale = max_step / max(big, max_step)
            for k in range(m):
                q[k] = min(max(q[k] + res[6 + k] * scale, lo[k]), hi[k])
        out[b] = q
        pos_err[b], app_err[b] = ep, ea
    return out, success, iterations, pos_err, app_err
