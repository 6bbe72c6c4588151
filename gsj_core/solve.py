"""The whole closed form: tip pose + distances + branches -> joint centres -> joint angles.

Eq. (4): O_{n-1} = p_n - l_n a_n; Eq. (7)-(9): O_i for i = n-2 .. 1 from three spheres (robust form,
gsj_core.spheres); Eq. (17)-(19): ^{i-1}a_i = R_{i-1}^T (p_i - p_{i-1}) / l_i; Eq. (6): beta_i, gamma_i.
Batched over the leading axes of ``tip_pose``, ``distances`` and ``branches`` (broadcast together).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import POSE_TOL, bool_array, finite_array, rotation_error_soa, trailing_shape
from ._vec import cross, dot, norm
from .chain import Chain
from .distances import check_joints, distance_index
from .gsj import approach_angles
from .rotations import gsj_rotation
from .spheres import _intersect

__all__ = ["Solution", "solve", "angles_from_joints", "roll_angle"]


@dataclass(frozen=True)
class Solution:
    """Result of :func:`solve` (leading shape ``...`` of the broadcast inputs).

    beta, gamma : (..., n) joint angles, radians (NaN where not feasible).
    joints : (..., n+1, 3) joint centres O_0..O_n (NaN rows where not feasible).
    feasible : (...) every sphere intersection exists (and is unique).
    degenerate : (...) some intersection had collinear centres and a whole circle of solutions
        (then ``feasible`` is False: the distances do not fix the configuration).
    within_limits : (...) feasible and every angle inside the joint box.
    roll_error : (...) signed angle (rad) about the tool axis from the reached n_n to the target's n_n:
        the closed form meets position and approach only (MATH.md); 6-DOF needs this to be 0.
    position_error, approach_error : (...) |p_n - p_target| and |a_n - a_target| of the forward
        kinematics of the solved angles (independent check of the solve).
    section_feasible : (..., n-2) which sections (order i = n-2 .. 1) found their intersection; once one
        fails, every later section is False too (its centres are unknown).
    """

    beta: np.ndarray
    gamma: np.ndarray
    joints: np.ndarray
    feasible: np.ndarray
    degenerate: np.ndarray
    within_limits: np.ndarray
    roll_error: np.ndarray
    position_error: np.ndarray
    approach_error: np.ndarray
    section_feasible: np.ndarray


def _angles_soa(chain: Chain, p):
    """Eq. (17)-(19) and (6) from centres ``p`` (a list of n+1 (x, y, z) tuples of arrays); also the
    forward kinematics of those angles.

    Structure-of-arrays: the rotation R_{i-1} is nine arrays. The local rotation of each GSJ (Eq. 2)
    needs cos/sin of beta and gamma, read straight off the local approach vector
    (s_beta c_gamma, -s_gamma, c_beta c_gamma) without trigonometry.
    Returns beta, gamma (lists of n arrays), the tool rotation r[row][col] (columns n and a; the unused s
    column is None) and the tool position (x, y, z).
    """
    n = chain.n
    r = None
    px = py = pz = 0.0
    beta, gamma = [], []
    ca_all, sa_all = np.cos(chain.twists), np.sin(chain.twists)
    for i in range(n):
        inv_l = 1.0 / chain.lengths[i]
        wx = (p[i + 1][0] - p[i][0]) * inv_l                                       # Eq. (17)
        wy = (p[i + 1][1] - p[i][1]) * inv_l
        wz = (p[i + 1][2] - p[i][2]) * inv_l
        if r is None:
            ax, ay, az = wx, wy, wz
        else:                                                                      # Eq. (19): R^T a
            ax = r[0][0] * wx + r[1][0] * wy + r[2][0] * wz
            ay = r[0][1] * wx + r[1][1] * wy + r[2][1] * wz
            az = r[0][2] * wx + r[1][2] * wy + r[2][2] * wz
        h2 = ax * ax + az * az
        cg = np.sqrt(h2)                   # not np.hypot: ~6x slower, and |a| = 1 cannot overflow
        beta.append(np.arctan2(ax, az))                                            # Eq. (6)
        gamma.append(np.arctan2(-ay, cg))
        with np.errstate(divide="ignore", invalid="ignore"):
            inv_a = 1.0 / np.sqrt(h2 + ay * ay)
            inv_cg = 1.0 / cg
        sb, cb = ax * inv_cg, az * inv_cg
        sg, cg = -ay * inv_a, cg * inv_a
        ca, sa = ca_all[i], sa_all[i]
        sgsb, sgcb = sg * sb, sg * cb
        m = ((ca * cb + sa * sgsb, ca * sgsb - sa * cb, cg * sb),                 # Eq. (2)
             (sa * cg, ca * cg, -sg),
             (sa * sgcb - ca * sb, sa * sb + ca * sgcb, cg * cb))
        if r is None:
            r = [list(row) for row in m]
        else:          # the tool frame's s column (b = 1) is never used: skipped at the last joint
            cols = (0, 1, 2) if i < n - 1 else (0, 2)
            r = [[r[a][0] * m[0][b] + r[a][1] * m[1][b] + r[a][2] * m[2][b] if b in cols else None
                  for b in range(3)] for a in range(3)]
        li = chain.lengths[i]
        px, py, pz = px + li * r[0][2], py + li * r[1][2], pz + li * r[2][2]
    return beta, gamma, r, (px, py, pz)


def angles_from_joints(chain: Chain, joints) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles beta, gamma (..., n) of the configuration whose centres are ``joints`` (..., n+1, 3)
    (Eq. 17-19 and 6). Raises ValueError unless the centres are the chain's link lengths apart."""
    p = check_joints(chain, joints)
    pl = [(p[..., i, 0], p[..., i, 1], p[..., i, 2]) for i in range(chain.n + 1)]
    beta, gamma, _, _ = _angles_soa(chain, pl)
    return np.stack(beta, axis=-1), np.stack(gamma, axis=-1)


def roll_angle(rotation, target_rotation) -> np.ndarray:
    """Signed angle about the target's approach axis from rotation's n to the target's n (rad)."""
    n_r = rotation[..., :, 0]
    n_t = target_rotation[..., :, 0]
    a_t = target_rotation[..., :, 2]
    return np.arctan2(dot(cross(n_r, n_t), a_t), dot(n_r, n_t))


def _broadcast(chain, tip_pose, distances, branches):
    tip = finite_array("tip_pose", tip_pose)
    trailing_shape("tip_pose", tip, (4, 4), "homogeneous 4x4 transforms")
    if tip.size and np.any(np.abs(tip[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])) > POSE_TOL):
        raise ValueError("tip_pose: expected the last row of each transform to be [0, 0, 0, 1]")
    dist = finite_array("distances", distances)
    trailing_shape("distances", dist, (chain.n_distances,),
                   f"2n-5 = {chain.n_distances} distances in the paper's order")
    br = bool_array("branches", branches)
    trailing_shape("branches", br, (chain.n_sections,), f"n-2 = {chain.n_sections} booleans")
    if np.any(dist <= 0):
        raise ValueError("distances: expected every distance > 0")
    try:
        lead = np.broadcast_shapes(tip.shape[:-2], dist.shape[:-1], br.shape[:-1])
    except ValueError:
        raise ValueError(f"tip_pose, distances, branches: leading shapes {tip.shape[:-2]}, {dist.shape[:-1]}, "
                         f"{br.shape[:-1]} do not broadcast") from None
    tip = np.broadcast_to(tip, lead + (4, 4))
    dist = np.broadcast_to(dist, lead + dist.shape[-1:])
    br = np.broadcast_to(br, lead + br.shape[-1:])
    return lead, tip, dist, br


#: batch elements processed at once (keeps the temporaries of the SoA kernels in cache)
CHUNK = 16384


def _solve_chunk(chain: Chain, tip, dist, br, out):
    """solve() on a flat chunk in structure-of-arrays layout: tip (12, B) (the first three rows of the
    4x4 transforms, row-major), dist (2n-5, B), br (n-2, B). Eq. (4), (7)-(9) per section, then (17)-(19),
    (6). Writes the results into ``out`` (views of solve's SoA buffers, batch last); returns the pose
    check (max |R^T R - I|, det R).

    A single target may come as 1-D inputs (tip (12,), dist (2n-5,), br (n-2,)): the same code then runs
    on numpy float64 scalars, whose operators cost ~0.1 us against ~0.5 us for a 1-element array (a
    single ``solve`` call 2.3x faster for n = 5, 3.4x for n = 12). Same arithmetic: the tangent and
    exists tests decide alike, sqrt is exact in both, arctan2 could differ in the last bit (the tests
    compare every field with the batched result)."""
    n = chain.n
    B = tip.shape[1] if tip.ndim == 2 else None
    fill = (lambda v: np.full(B, v)) if B is not None else np.float64      # noqa: E731  (a constant per target)
    t = lambda a, b: tip[4 * a + b]                                               # noqa: E731
    err, det = rotation_error_soa([[t(a, b) for b in range(3)] for a in range(3)])
    ax, ay, az = t(0, 2), t(1, 2), t(2, 2)
    inv_a = 1.0 / np.sqrt(ax * ax + ay * ay + az * az)
    ax, ay, az = ax * inv_a, ay * inv_a, az * inv_a
    tx, ty, tz = t(0, 3), t(1, 3), t(2, 3)
    ln = chain.lengths[n - 1]
    zero = fill(0.0)
    p = [None] * (n + 1)
    p[0] = (zero, zero, zero)
    p[n] = (tx, ty, tz)
    p[n - 1] = (tx - ln * ax, ty - ln * ay, tz - ln * az)                            # Eq. (4)
    sec_ok = out["section_feasible"]
    degenerate = out["degenerate"]
    degenerate[:] = False
    sign = br * 2.0 - 1.0                            # +1 / -1: the branch's root (cheaper than np.where)
    for i in range(n - 2, 0, -1):
        iv, io = distance_index(chain, i)
        r0 = dist[io] if io is not None else fill(chain.lengths[0])
        c1, c2 = p[i + 1], p[i + 2]
        base, ez, z, exists, _, degen = _intersect(c1[0], c1[1], c1[2], c2[0], c2[1], c2[2], r0,
                                                   chain.lengths[i], dist[iv])
        sz = z * sign[n - 2 - i]
        p[i] = (base[0] + sz * ez[0], base[1] + sz * ez[1], base[2] + sz * ez[2])
        ok = exists & ~degen
        alive = ok if i == n - 2 else alive & ok                                 # a failed section fails the rest
        sec_ok[n - 2 - i] = alive
        degenerate |= degen
    feasible = alive
    out["feasible"][:] = feasible
    if not feasible.all():
        p = [tuple(np.where(feasible, c, np.nan) for c in q) for q in p]
    P = out["joints"]
    for k, q in enumerate(p):
        P[k, 0], P[k, 1], P[k, 2] = q
    with np.errstate(invalid="ignore"):
        beta, gamma, r, (px, py, pz) = _angles_soa(chain, p)
        ob, og = out["beta"], out["gamma"]
        for k in range(n):
            ob[k], og[k] = beta[k], gamma[k]
        out["within_limits"][:] = feasible & chain.within_limits(ob.T, og.T)
        # roll: signed angle about a_target from the reached n to the target's n
        nrx, nry, nrz = r[0][0], r[1][0], r[2][0]
        ntx, nty, ntz = t(0, 0), t(1, 0), t(2, 0)
        cx, cy, cz = nry * ntz - nrz * nty, nrz * ntx - nrx * ntz, nrx * nty - nry * ntx
        np.arctan2(cx * ax + cy * ay + cz * az, nrx * ntx + nry * nty + nrz * ntz, out=out["roll_error"])
        np.sqrt((px - tx) ** 2 + (py - ty) ** 2 + (pz - tz) ** 2, out=out["position_error"])
        np.sqrt((r[0][2] - ax) ** 2 + (r[1][2] - ay) ** 2 + (r[2][2] - az) ** 2, out=out["approach_error"])
    return err, det


def solve(chain: Chain, tip_pose, distances, branches) -> Solution:
    """Closed-form IK of the 2n-DOF arm (Eq. 4, 7-9, 17-19, 6), batched.

    tip_pose : (..., 4, 4) target ^0T_n (only p_n and a_n are met; see ``roll_error``).
    distances : (..., 2n-5) in the paper's order l_v,n-1, l_O,n-2, ..., l_O,2, l_v,2.
    branches : (..., n-2) booleans, sections i = n-2 .. 1; True = positive side of the plane
        (O_0, O_{i+1}, O_{i+2}) (see gsj_core.spheres).
    Distances for which the spheres miss are not an error: ``feasible`` is False there.

    The arrays of the result are views of buffers with the batch axis last (the kernels' layout:
    no transposing copy on the way out), so ``beta``, ``gamma``, ``joints`` and ``section_feasible``
    are not C-contiguous; ``np.ascontiguousarray`` makes them so where that matters.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    lead, tip, dist, br = _broadcast(chain, tip_pose, distances, branches)
    n = chain.n
    flat = int(np.prod(lead, dtype=int))
    tip = tip.reshape(flat, 16)
    dist = dist.reshape(flat, chain.n_distances)
    br = br.reshape(flat, chain.n_sections)
    e = np.empty
    buf = {"beta": e((n, flat)), "gamma": e((n, flat)), "joints": e((n + 1, 3, flat)),
           "feasible": e(flat, bool), "degenerate": e(flat, bool), "within_limits": e(flat, bool),
           "roll_error": e(flat), "position_error": e(flat), "approach_error": e(flat),
           "section_feasible": e((n - 2, flat), bool)}
    for k in range(0, flat, CHUNK):
        sl = slice(k, k + CHUNK)
        out = {key: v[..., sl] for key, v in buf.items()}
        if flat == 1:            # one target: scalar inputs (see _solve_chunk)
            err, det = _solve_chunk(chain, tip[0, :12].copy(), dist[0].copy(), br[0].copy(), out)
        else:
            err, det = _solve_chunk(chain, np.ascontiguousarray(tip[sl, :12].T), np.ascontiguousarray(dist[sl].T),
                                    np.ascontiguousarray(br[sl].T), out)
        if np.any(err > POSE_TOL):
            raise ValueError(f"tip_pose: expected an orthonormal rotation block (R^T R = I to {POSE_TOL:g}), "
                             f"worst deviation {float(np.max(err)):.3g}")
        if np.any(det < 0):
            raise ValueError("tip_pose: expected a proper rotation (det +1), found a reflection")
    last = lambda a: np.moveaxis(a, -1, 0).reshape(lead + a.shape[:-1])          # noqa: E731
    return Solution(last(buf["beta"]), last(buf["gamma"]), last(buf["joints"]), buf["feasible"].reshape(lead),
                    buf["degenerate"].reshape(lead), buf["within_limits"].reshape(lead),
                    buf["roll_error"].reshape(lead), buf["position_error"].reshape(lead),
                    buf["approach_error"].reshape(lead), last(buf["section_feasible"]))
