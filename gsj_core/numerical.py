"""A numerical IK baseline: damped least squares (DLS) on the 2n joint angles. Not in the paper.

This is a yardstick for the closed form (``benchmarks/bench_solve.py``), not part of the method of
Lou et al. 2021. It is the textbook damped-least-squares iteration (Levenberg-Marquardt without
adaptive damping; Wampler, IEEE SMC 1986; Nakamura & Hanafusa, J. Dyn. Sys. Meas. Control 1986;
Buss, "Introduction to inverse kinematics with Jacobian transpose, pseudoinverse and damped least
squares methods", 2004) on the same task the closed form solves: tip position p_n (3) and approach
vector a_n (3), the roll about the tool axis left free.

One iteration, for every unconverged element of the batch at once:

* forward kinematics (Eq. 1-3) of the current angles q = (beta_1..beta_n, gamma_1..gamma_n);
* residual e = (p_target - p_n, a_target - a_n), 6 values;
* analytic Jacobian J (6 x 2n) from the joint axes: UJ i turns by beta_i about w = R_{i-1} y and by
  gamma_i about w = R_{i-1} R_y(beta_i) x, both through O_{i-1}, so its columns are
  (w x (p_n - O_{i-1}), w x a_n);
* step dq = J^T (J J^T + lambda^2 I)^-1 e (a batched 6 x 6 solve), scaled down so that
  max |dq_k| <= ``max_step`` (a common safeguard far from the target);
* joint limits by clamping: q <- clip(q + dq, lo, hi) after every step (projection onto the box).

Converged means |p_n - p_target| <= ``tol`` and |a_n - a_target| <= ``tol``; converged elements leave
the active set (the loop is over iterations only; the batch is vectorized). Because of the clamping
every returned configuration is within the limits, so ``success`` = converged within ``iters``
iterations. A target out of reach, or reachable only outside the box, simply never converges:
``success`` is False and the residuals are reported.

The fixed seed configuration (``q0=None``, :func:`dls_seed`): every joint at the centre of its box,
which for the symmetric boxes of ``Chain.uniform`` is the straight arm (all angles zero). The straight
arm is a singular configuration (no joint moves the tip along the arm to first order), but the damping
keeps the step defined and the first step bends the arm; on random targets of the paper's arm it
converged more often than a seed with a fixed bend (benchmarks/README.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array, pose_array, trailing_shape
from .chain import Chain

__all__ = ["DLSResult", "dls_ik", "dls_seed"]

#: batch columns processed at once inside an iteration
CHUNK = 2048


@dataclass(frozen=True)
class DLSResult:
    """Result of :func:`dls_ik` (leading shape ``...`` of the broadcast inputs).

    Attributes
    ----------
    beta, gamma : numpy.ndarray
        (..., n) final joint angles, radians (always within the joint box).
    success : numpy.ndarray
        (...) bool: position and approach errors both <= tol within ``iters`` iterations.
    iterations : numpy.ndarray
        (...) int: DLS steps taken (the count at convergence, ``iters`` where it failed).
    position_error : numpy.ndarray
        (...) |p_n - p_target| at the returned angles.
    approach_error : numpy.ndarray
        (...) |a_n - a_target| at the returned angles (a_target normalized).
    """

    beta: np.ndarray
    gamma: np.ndarray
    success: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray
    approach_error: np.ndarray


def dls_seed(chain: Chain) -> np.ndarray:
    """The fixed seed configuration of :func:`dls_ik`: the centre of the joint box (all zeros for a
    symmetric box: the straight arm).

    Parameters
    ----------
    chain : Chain
        The arm.

    Returns
    -------
    numpy.ndarray
        (2n,) ordered beta_1..beta_n, gamma_1..gamma_n.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    return 0.5 * np.concatenate([chain.beta_lo + chain.beta_hi, chain.gamma_lo + chain.gamma_hi])


def _positive(name: str, value, allow_none: bool = False):
    if value is None and allow_none:
        return None
    arr = finite_array(name, value)
    if arr.ndim != 0 or not float(arr) > 0:
        raise ValueError(f"{name}: expected a positive finite scalar, got {value!r}")
    return float(arr)


def _kinematics(chain: Chain, q: np.ndarray):
    """Tip position p (3, B), approach a (3, B) and Jacobian J (6, 2n, B) of angles q (2n, B).

    Structure-of-arrays (the batch on the last axis, like gsj_core.solve). The frame rotation is kept
    as its three columns and turned by R_y(beta), R_x(gamma), R_z(alpha) in turn (Eq. 1), each of which
    mixes two columns; the gamma axis R_{i-1} R_y(beta_i) x is the first column after the R_y turn.
    """
    n = chain.n
    B = q.shape[1]
    cq, sq = np.cos(q), np.sin(q)
    ca, sa = np.cos(chain.twists), np.sin(chain.twists)
    axes = np.empty((3, 2 * n, B))         # world joint axes: beta_i at i, gamma_i at n + i
    pivots = np.empty((3, n, B))           # O_{i-1}, the centre of UJ i
    eye = np.eye(3)
    c0, c1, c2 = (np.repeat(eye[:, k:k + 1], B, axis=1) for k in range(3))     # columns of R_0 = I
    pos = np.zeros((3, B))
    for i in range(n):
        pivots[:, i] = pos
        axes[:, i] = c1                                                        # R_{i-1} y
        cb, sb, cg, sg = cq[i], sq[i], cq[n + i], sq[n + i]
        c0, c2 = c0 * cb - c2 * sb, c0 * sb + c2 * cb                          # R R_y(beta)
        axes[:, n + i] = c0                                                    # R_{i-1} R_y(beta_i) x
        c1, c2 = c1 * cg + c2 * sg, c2 * cg - c1 * sg                          # R R_x(gamma)
        c0, c1 = c0 * ca[i] + c1 * sa[i], c1 * ca[i] - c0 * sa[i]              # R R_z(alpha)
        pos = pos + chain.lengths[i] * c2                                      # T_z(l)
    lever = pos[:, None, :] - np.concatenate([pivots, pivots], axis=1)         # (3, 2n, B)
    jac = np.empty((6, 2 * n, B))
    wx, wy, wz = axes
    lx, ly, lz = lever
    jac[0], jac[1], jac[2] = wy * lz - wz * ly, wz * lx - wx * lz, wx * ly - wy * lx
    ax, ay, az = c2[0], c2[1], c2[2]
    jac[3], jac[4], jac[5] = wy * az - wz * ay, wz * ax - wx * az, wx * ay - wy * ax
    return pos, c2, jac


def _dls_step(jac: np.ndarray, res: np.ndarray, damping: float) -> np.ndarray:
    """dq = J^T (J J^T + lambda^2 I)^-1 e for J (6, m, B), e (6, B): a batched 6 x 6 Cholesky solve
    written out over the batch axis (J J^T + lambda^2 I is symmetric positive definite for lambda > 0)."""
    lam2 = damping * damping
    a = [[None] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(i + 1):
            a[i][j] = np.einsum("kb,kb->b", jac[i], jac[j]) + (lam2 if i == j else 0.0)
    low = [[None] * 6 for _ in range(6)]
    inv = [None] * 6
    for j in range(6):                                                              # Cholesky
        s = a[j][j]
        for k in range(j):
            s = s - low[j][k] * low[j][k]
        inv[j] = 1.0 / np.sqrt(s)
        for i in range(j + 1, 6):
            s = a[i][j]
            for k in range(j):
                s = s - low[i][k] * low[j][k]
            low[i][j] = s * inv[j]
    y = [None] * 6
    for i in range(6):                                                              # L y = e
        s = res[i]
        for k in range(i):
            s = s - low[i][k] * y[k]
        y[i] = s * inv[i]
    x = [None] * 6
    for i in range(5, -1, -1):                                                      # L^T x = y
        s = y[i]
        for k in range(i + 1, 6):
            s = s - low[k][i] * x[k]
        x[i] = s * inv[i]
    return np.einsum("ikb,ib->kb", jac, np.stack(x))


def _iterate(chain: Chain, q, target_p, target_a, damping, max_step, lo, hi, step: bool = True):
    """Errors |p - p_target|, |a - a_target| at the columns of q (2n, B) and, if ``step``, the next
    iterate clip(q + dq, lo, hi) (else q itself)."""
    pos, app, jac = _kinematics(chain, q)
    res = np.concatenate([target_p - pos, target_a - app])                    # (6, B)
    ep = np.sqrt(res[0] * res[0] + res[1] * res[1] + res[2] * res[2])
    ea = np.sqrt(res[3] * res[3] + res[4] * res[4] + res[5] * res[5])
    if not step:
        return ep, ea, q
    dq = _dls_step(jac, res, damping)
    if max_step is not None:                                                  # uniform scaling
        big = np.max(np.abs(dq), axis=0)
        dq *= max_step / np.maximum(big, max_step)
    return ep, ea, np.clip(q + dq, lo, hi)                                    # joint limits: projection


def dls_ik(chain: Chain, tip_pose, q0=None, *, iters: int = 300, damping: float = 0.05, tol: float = 1e-6,
           max_step: float | None = 0.2, compiled: bool = False) -> DLSResult:
    """Damped-least-squares IK for tip position + approach within the joint box, batched (module doc).

    Parameters
    ----------
    chain : Chain
        The arm.
    tip_pose : array_like
        (..., 4, 4) target ^0T_n; only its position and approach (third column) are used.
    q0 : array_like, optional
        Seed angles (2n,) or (..., 2n), ordered beta_1..beta_n, gamma_1..gamma_n, within the joint
        limits; None (default) is the fixed seed of :func:`dls_seed`.
    iters : int, optional
        Maximum number of DLS steps (a positive integer).
    damping : float, optional
        lambda of the damped normal equations (> 0).
    tol : float, optional
        Convergence threshold on both the position error and the approach error (> 0).
    max_step : float or None, optional
        Largest change of any angle per step, radians (> 0), or None for no step limit.
    compiled : bool, optional
        Run the same iteration compiled, one seed at a time (:func:`gsj_core.dls_kernel.dls_batch`):
        faster for small batches (the planners' starts and predictors), equal to rounding; False (the
        default) is the numpy yardstick the benchmarks time.

    Returns
    -------
    DLSResult

    Raises
    ------
    ValueError
        Naming the argument: a bad pose, seed, or option.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if not isinstance(compiled, (bool, np.bool_)):
        raise ValueError(f"compiled: expected True or False, got {compiled!r}")
    if isinstance(iters, bool) or not isinstance(iters, (int, np.integer)) or iters < 1:
        raise ValueError(f"iters: expected a positive integer, got {iters!r}")
    iters = int(iters)
    damping = _positive("damping", damping)
    tol = _positive("tol", tol)
    max_step = _positive("max_step", max_step, allow_none=True)
    tip = pose_array("tip_pose", tip_pose)
    n = chain.n
    lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
    hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
    if q0 is None:
        q0 = dls_seed(chain)
    else:
        q0 = finite_array("q0", q0)
        trailing_shape("q0", q0, (2 * n,), f"2n = {2 * n} angles beta_1..beta_n, gamma_1..gamma_n")
        if np.any(q0 < lo - 1e-12) or np.any(q0 > hi + 1e-12):
            raise ValueError("q0: expected seed angles within the joint limits")
    try:
        lead = np.broadcast_shapes(tip.shape[:-2], q0.shape[:-1])
    except ValueError:
        raise ValueError(f"tip_pose, q0: leading shapes {tip.shape[:-2]} and {q0.shape[:-1]} "
                         "do not broadcast") from None
    flat = int(np.prod(lead, dtype=int))
    tip = np.broadcast_to(tip, lead + (4, 4)).reshape(flat, 4, 4)
    q0 = np.broadcast_to(q0, lead + (2 * n,)).reshape(flat, 2 * n)
    q = np.clip(q0, lo, hi).T.copy()                                          # (2n, flat), SoA
    target_p = np.ascontiguousarray(tip[:, :3, 3].T)                          # (3, flat)
    target_a = tip[:, :3, 2] / np.linalg.norm(tip[:, :3, 2], axis=-1, keepdims=True)
    target_a = np.ascontiguousarray(target_a.T)
    lo, hi = lo[:, None], hi[:, None]

    if compiled and flat:
        from .dls_kernel import dls_batch

        qc, ok, its, ep, ea = dls_batch(np.asarray(chain.lengths, float), np.asarray(chain.twists, float), lo[:, 0],
                                        hi[:, 0], np.ascontiguousarray(target_p.T), np.ascontiguousarray(target_a.T),
                                        np.ascontiguousarray(q0, float), iters, damping, tol,
                                        0.0 if max_step is None else max_step)
        return DLSResult(qc[:, :n].reshape(lead + (n,)), qc[:, n:].reshape(lead + (n,)), ok.reshape(lead),
                         its.reshape(lead), ep.reshape(lead), ea.reshape(lead))
    iterations = np.full(flat, iters, dtype=int)
    if flat == 0:
        empty = np.empty(lead + (n,))
        return DLSResult(empty, empty.copy(), np.zeros(lead, bool), iterations.reshape(lead), np.empty(lead),
                         np.empty(lead))
    success = np.zeros(flat, dtype=bool)
    pos_err = np.empty(flat)
    app_err = np.empty(flat)
    active = np.arange(flat)                     # columns still iterating
    qa, tp, ta = q.copy(), target_p, target_a
    for k in range(iters + 1):
        size = active.size
        ep, ea, q_next = np.empty(size), np.empty(size), np.empty_like(qa)
        for s in range(0, size, CHUNK):          # chunks keep the temporaries in cache
            sl = slice(s, s + CHUNK)
            ep[sl], ea[sl], q_next[:, sl] = _iterate(chain, qa[:, sl], tp[:, sl], ta[:, sl], damping, max_step,
                                                     lo, hi, step=k < iters)
        conv = (ep <= tol) & (ea <= tol)
        done = conv if k < iters else np.ones_like(conv)                      # out of steps: report as is
        if np.any(done):
            idx = active[done]
            q[:, idx] = qa[:, done]
            pos_err[idx], app_err[idx] = ep[done], ea[done]
            success[idx] = conv[done]
            iterations[idx[conv[done]]] = k
            keep = ~done
            if not np.any(keep):
                break
            active, q_next, tp, ta = active[keep], q_next[:, keep], tp[:, keep], ta[:, keep]
        qa = q_next
    q = q.T
    beta, gamma = q[:, :n].reshape(lead + (n,)), q[:, n:].reshape(lead + (n,))
    return DLSResult(beta, gamma, success.reshape(lead), iterations.reshape(lead), pos_err.reshape(lead),
                     app_err.reshape(lead))
