"""Free-space IK that chooses the distances and branches itself, and closes the roll (beyond the paper).

The closed form (:func:`gsj_core.solve`) meets p_n and a_n for any feasible distances and branches; the
choice is left to the caller. :func:`ik` makes it, per target, in compiled code (gsj_core.kernels),
trying each draw at once and stopping at the first success:

1. **Never-miss draws in the order of the sections.** The 2n-5 distances are coordinates
   u in [0, 1]^(2n-5): for section i >= 2, l_{v,i+1} = lo + u (hi - lo) on its Eq. (11) interval, then
   l_{O,i} on the admissible interval of Eq. (10)-(11) given the centres already placed (the distances
   from O_0 to the placing circle, intersected with the Eq. 11 bounds; ``distances.lO_interval``);
   for section 1, l_{v,2} on ``distances.lv2_interval``. Every sphere intersection then exists
   (Delta >= 0 in Eq. 9). Where an interval is empty because the placing circle comes no farther than
   the Eq. (11) lower bound, the farthest point is taken (the bound is only necessary: the joint box
   decides); where the circle lies beyond reach, the draw fails. The branches of sections n-2 .. 2 are
   drawn at random; that of section 1 is the side of the plane (O_0, O_2, O_3) towards the base axis,
   where joint 1 bends least. The first half of the draws of l_v use the cone inscribed in each
   joint's box (a bend inside it keeps |beta|, |gamma| within the box), the later ones the whole
   Eq. (11) interval. The odd draws (the first one included) follow a **reference curve**
   (:func:`gsj_core.ik_coords.reference_curve`): the cubic Hermite curve leaving O_0 along the base
   axis z and reaching O_{n-1} (Eq. 4) along the approach a, its two tangent lengths drawn in
   [0.5, 1.5] |O_{n-1}|, the reference centres spaced on it by arc length in proportion to the link
   lengths; :func:`gsj_core.ik_coords.coords_near` turns it into coordinates and branches, section by
   section (a shape that bends evenly, the one most likely inside the box). The second draw puts
   every distance at the top of its interval: the stretched arm, the only answer at full reach.
2. **The roll, in joint space.** With ``roll=True`` each draw that builds goes to
   :func:`gsj_core.ik_joint.close_pose`: from its angles (Eq. 17-19, 6), damped Gauss-Newton steps on
   the 6-D pose error of the forward kinematics (Eq. 1-3) with the geometric Jacobian, the joint box
   kept as an active set. The closed-form start meets position and approach exactly and leaves only
   the roll (a few degrees), so a start that converges does so in a handful of steps (quadratically);
   one that does not is dropped after ``ik_joint.SLOW_ITERS`` steps. The answer's centres are turned
   back into distances and branches (:func:`gsj_core.ik_joint.distances_of_centres`, the inverse map
   of Eq. 7-9). With ``roll=False`` a draw within the box is an answer as it stands; one outside goes
   to the same iteration on position and approach only.
3. **The verdict** is that of :func:`gsj_core.solve` on the distances and branches found (the same
   compiled code, :func:`gsj_core.kernels.solve_target`), checked against ``tol``: the closed form,
   not the iteration, decides a success.
4. **The fallback.** Draws come in rounds of ``ROUND`` (a round ends once ``KEEP`` have built); after
   ``FAST_ROUNDS`` rounds without success, the ``TRIES`` draws of smallest residual of each round (the
   roll error and how far the angles lie outside the box) also go to Levenberg-Marquardt over u in
   [0, 1]^(2n-5) (Broyden updates of a forward-difference Jacobian).

Each target has its own random stream (splitmix64 of the seed and the bits of the pose), so the answer
for a pose does not depend on the batch it was solved in, nor on its place there.

The kernels called per draw (here, in gsj_core.ik_coords, gsj_core.ik_joint and gsj_core.kernels) are
compiled with numba's ``_nrt=False``: they allocate nothing and keep no array, so a call does not
increment and decrement the reference count of each array argument (atomic operations), and
:func:`ik_batch` works on local scratch (no array view per target or draw).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ._validate import POSE_TOL, float_array, trailing_shape
from .chain import Chain
from .distances import distance_bounds
from .ik_joint import close_pose_in, distances_of_centres, tool_frame
from .ik_coords import CURVE_SAMPLES, build, coords_near, reference_curve_in, splitmix_uniform
from .kernels import (INPUT_OK, angles_target, chain_params, check_inputs, place_tip, solve_target, tool_errors,
                      within_box)
from .solve import Solution, buffer_column, buffer_scalar, solution_from_buffers

__all__ = ["IKSolution", "ik", "ik_bounds"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")
#: the kernels called per draw, compiled without reference counting (module doc)
_BARE = dict(_JIT, _nrt=False)
#: draws per round of the search; the usable ones of a round are tried smallest roll error first
ROUND = 16
#: refinements tried per round (the draws of smallest residual)
TRIES = 2
#: rounds (with ``roll``) that try the secant fast path only, before Levenberg-Marquardt joins in
FAST_ROUNDS = 20
#: a round ends early once this many of its draws have built
KEEP = 8
#: Jacobians per joint-space closing of the pose (gsj_core.ik_joint.close_pose), and its tolerance on |err|
JOINT_ITERS = 20
JOINT_TOL = 1e-12


@dataclass(frozen=True)
class IKSolution(Solution):
    """Result of :func:`ik`: a :class:`Solution` of the chosen distances and branches, and the verdict.

    Attributes
    ----------
    distances : numpy.ndarray
        (..., 2n-5) the chosen distances, paper order (NaN where nothing was found).
    branches : numpy.ndarray
        (..., n-2) the chosen branches.
    success : numpy.ndarray
        (...) bool: feasible, within the joint limits, position and approach errors <= ``tol`` and, with
        ``roll=True``, |roll error| <= ``tol`` (the full orientation).
    attempts : numpy.ndarray
        (...) int: draws of distances and branches made for the target.
    evaluations : numpy.ndarray
        (...) int: configurations built for the target (draws, forward kinematics of the joint-space
        steps, derivatives of the fallback, the verdict; the machine-independent cost).
    """

    distances: np.ndarray = field(init=False)
    branches: np.ndarray = field(init=False)
    success: np.ndarray = field(init=False)
    attempts: np.ndarray = field(init=False)
    evaluations: np.ndarray = field(init=False)


#: the fields of IKSolution, views of the buffers of :func:`ik_batch`: the float row continues after the
#: Solution's 5n+6 columns with the 2n-5 distances, the bool row after its n+1 with the n-2 branches and
#: success; the int row is (attempts, evaluations)
IKSolution.VIEWS = {**Solution.VIEWS,
                    "distances": buffer_column("f", lambda n: 5 * n + 6, lambda n: 7 * n + 1, lambda n: (2 * n - 5,)),
                    "branches": buffer_column("b", lambda n: n + 1, lambda n: 2 * n - 1, lambda n: (n - 2,)),
                    "success": buffer_scalar("b", lambda n: 2 * n - 1),
                    "attempts": buffer_scalar("i", lambda n: 0),
                    "evaluations": buffer_scalar("i", lambda n: 1)}


_BOUNDS: "weakref.WeakKeyDictionary[Chain, np.ndarray]" = weakref.WeakKeyDictionary()


def ik_bounds(chain: Chain) -> np.ndarray:
    """The intervals the search of :func:`ik` draws from, per section (cached per chain object).

    Parameters
    ----------
    chain : Chain
        The arm.

    Returns
    -------
    numpy.ndarray
        (5, n-2), column k for section i = n-2-k: l_v lower bound of Eq. (11), l_v upper bound, l_O
        lower and upper bound (NaN for section 1), and the l_v of the cone inscribed in the box of
        joint i+2 (the upper bound where the box does not contain 0).
    """
    out = _BOUNDS.get(chain)
    if out is None:
        b = distance_bounds(chain)
        out = np.full((5, chain.n_sections), np.nan)
        for k in range(chain.n_sections):
            i = chain.n - 2 - k
            out[0, k], out[1, k] = b.lv_min[i], b.lv_max[i]
            if i > 1:
                out[2, k], out[3, k] = b.lO_min[i], b.lO_max[i]
            j = i + 1                                 # joint i+2 (0-based index i+1)
            cone = min(-chain.beta_lo[j], chain.beta_hi[j], -chain.gamma_lo[j], chain.gamma_hi[j])
            l1, l2 = chain.lengths[i], chain.lengths[i + 1]
            out[4, k] = np.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * np.cos(cone)) if cone > 0 else out[1, k]
        out.setflags(write=False)
        _BOUNDS[chain] = out
    return out


#: the refinement aims at the box shrunk by this much (radians) and stops once every angle is within
#: BOX_MARGIN / 10 of that aim: inside the true box by at least 0.9 BOX_MARGIN
BOX_MARGIN = 1e-6


@njit(**_BARE)
def _residual(params, bnd, t, u, br, p, dist, ctr, beta, gamma, rot, roll, res):
    """Residual of the coordinates u: res[0] the roll error (0 unless ``roll``), res[1 + k] and
    res[1 + n + k] how far beta_k, gamma_k lie outside the box shrunk by BOX_MARGIN. False if the
    coordinates do not build (an empty interval)."""
    if not build(params, bnd, t, u, br, p, dist, ctr):
        return False
    return _residual_of(params, t, p, beta, gamma, rot, roll, res)


@njit(**_BARE)
def _residual_of(params, t, p, beta, gamma, rot, roll, res):
    """:func:`_residual` of the configuration already built in ``p``."""
    n = params.shape[1]
    px, py, pz = angles_target(params, p, beta, gamma, rot)
    r, _, _ = tool_errors(t, rot, px, py, pz)
    res[0] = r if roll else 0.0
    for k in range(n):
        res[1 + k] = max(beta[k] - (params[4, k] - BOX_MARGIN), 0.0) + min(beta[k] - (params[3, k] + BOX_MARGIN), 0.0)
        res[1 + n + k] = (max(gamma[k] - (params[6, k] - BOX_MARGIN), 0.0)
                          + min(gamma[k] - (params[5, k] + BOX_MARGIN), 0.0))
    return np.isfinite(r)


@njit(**_BARE)
def _done(res, tol):
    """The roll within tol and every angle inside the box by at least 0.9 BOX_MARGIN."""
    if not abs(res[0]) <= tol:
        return False
    for k in range(1, res.shape[0]):
        if abs(res[k]) > 0.1 * BOX_MARGIN:
            return False
    return True


@njit(**_BARE)
def _sq(res):
    s = 0.0
    for k in range(res.shape[0]):
        s += res[k] * res[k]
    return s


@njit(**_JIT)
def _refine(params, bnd, t, u, br, p, dist, ctr, beta, gamma, rot, roll, tol, iters, work_res, work_jac):
    """Levenberg-Marquardt on the residual of :func:`_residual` over u in [0, 1]^(2n-5): a Cholesky
    solve of the damped normal equations; the Jacobian by forward differences, then kept up to date
    by Broyden's rank-one updates, renewed by differences when a step fails. u is updated in place.
    Returns True when the roll error is <= tol (or ``roll`` is False) and every angle lies in the box."""
    m = u.shape[0]
    q = work_res.shape[1]
    res = work_res[0]
    trial_res = work_res[1]
    jac = work_jac
    trial = np.empty(m)
    a = np.empty((m, m))
    rhs = np.empty(m)
    step = np.empty(m)
    if not _residual(params, bnd, t, u, br, p, dist, ctr, beta, gamma, rot, roll, res):
        return False
    cost = _sq(res)
    mu = 1e-6
    fresh = False
    for _ in range(iters):
        if _done(res, tol):
            return True
        if not fresh:
            for k in range(m):                           # Jacobian by forward differences
                for c in range(m):
                    trial[c] = u[c]
                h = 1e-7 if u[k] + 1e-7 <= 1.0 else -1e-7
                trial[k] = u[k] + h
                if _residual(params, bnd, t, trial, br, p, dist, ctr, beta, gamma, rot, roll, trial_res):
                    for e in range(q):
                        jac[e, k] = (trial_res[e] - res[e]) / h
                else:
                    for e in range(q):
                        jac[e, k] = 0.0
            fresh = True
            jac_is_new = True
        else:
            jac_is_new = False
        for k in range(m):
            s = 0.0
            for e in range(q):
                s += jac[e, k] * res[e]
            rhs[k] = -s
            for c in range(k + 1):
                s = 0.0
                for e in range(q):
                    s += jac[e, k] * jac[e, c]
                a[k, c] = s
        accepted = False
        for _ls in range(10):
            # Cholesky of J^T J + mu (diag + 1e-12) (lower triangle of a), into the upper part of trial work
            chol = np.empty((m, m))
            good = True
            for j in range(m):
                s = a[j, j] * (1.0 + mu) + mu * 1e-6
                for k in range(j):
                    s -= chol[j, k] * chol[j, k]
                if not s > 0:
                    good = False
                    break
                chol[j, j] = np.sqrt(s)
                for i2 in range(j + 1, m):
                    s = a[i2, j]
                    for k in range(j):
                        s -= chol[i2, k] * chol[j, k]
                    chol[i2, j] = s / chol[j, j]
            if not good:
                mu *= 10.0
                continue
            for i2 in range(m):
                s = rhs[i2]
                for k in range(i2):
                    s -= chol[i2, k] * step[k]
                step[i2] = s / chol[i2, i2]
            for i2 in range(m - 1, -1, -1):
                s = step[i2]
                for k in range(i2 + 1, m):
                    s -= chol[k, i2] * step[k]
                step[i2] = s / chol[i2, i2]
            for c in range(m):
                trial[c] = min(max(u[c] + step[c], 0.0), 1.0)
            if _residual(params, bnd, t, trial, br, p, dist, ctr, beta, gamma, rot, roll, trial_res):
                tc = _sq(trial_res)
                if tc < cost:
                    accepted = True
                    break
            mu *= 10.0
        if not accepted:
            if fresh and jac_is_new:
                return False
            fresh = False                                # a Broyden Jacobian failed: differences again
            continue
        dd = 0.0                                         # Broyden's rank-one update along the step
        for c in range(m):
            step[c] = trial[c] - u[c]
            dd += step[c] * step[c]
        if dd > 0.0:
            for e in range(q):
                s = trial_res[e] - res[e]
                for c in range(m):
                    s -= jac[e, c] * step[c]
                s /= dd
                for c in range(m):
                    jac[e, c] += s * step[c]
        for c in range(m):
            u[c] = trial[c]
        for e in range(q):
            res[e] = trial_res[e]
        cost = tc
        mu = max(mu * 0.1, 1e-12)
    return _done(res, tol)


@njit(**_BARE)
def _joint_try(params, t, goal, roll, beta, gamma, p, jw, a6, vec, trial, held, dist, br, rot, tol, ctr, op, ob, og,
               osec):
    """From the angles of a configuration built by the closed form: :func:`gsj_core.ik_joint.close_pose`,
    then the distances and branches of the centres reached and the verdict of
    :func:`gsj_core.kernels.solve_target` on them, written into ``op``, ``ob``, ``og``, ``osec`` (the
    Solution row's p, beta, gamma, section_feasible). Returns (success: errors <= 0.1 tol and within the box, then
    solve_target's tuple). ``dist`` and ``br`` hold the distances and branches; beta, gamma and p are
    overwritten."""
    if not close_pose_in(params, goal, not roll, beta, gamma, p, jw, a6, vec, trial, held, JOINT_ITERS, JOINT_TOL,
                         ctr) <= JOINT_TOL:
        return False, (False, False, False, np.nan, np.nan, np.nan)
    distances_of_centres(p, dist, br)                 # p: the centres of the angles returned
    ctr[0] += 1
    v = solve_target(params, t, dist, br, op, ob, og, rot, osec)
    feas, degen, within, rr, pe, ae = v
    return within and pe <= 0.1 * tol and ae <= 0.1 * tol and (abs(rr) <= 0.1 * tol or not roll), v


@njit(**_JIT)
def ik_batch(params, bnd, tip, seed, roll, samples, tol, fout, bout, iout):
    """:func:`ik` for every row of ``tip``.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`gsj_core.kernels.chain_params`.
    bnd : numpy.ndarray
        (5, n-2) from :func:`ik_bounds`.
    tip : numpy.ndarray
        (B, 16) targets, row-major.
    seed : int
        Seed of the per-pose streams.
    roll : bool
        Close the roll too.
    samples : int
        Largest number of draws per target.
    tol : float
        Tolerance of the verdict.
    fout, bout, iout : numpy.ndarray
        (B, 7n+1) float, (B, 2n) bool and (B, 2) int64 outputs: the Solution buffers of
        :func:`gsj_core.kernels.solve_batch` (written by :func:`gsj_core.kernels.solve_target` on the
        distances found) followed by the distances (NaN where none were found); the branches and
        success; the draws made and the configurations built (the layout of ``IKSolution.VIEWS``).
    """
    n = params.shape[1]
    m = 2 * n - 5
    u = np.empty(m)
    br = np.empty(n - 2, np.bool_)
    p = np.empty((n + 1, 3))
    dist = np.empty(m)
    beta = np.empty(n)
    gamma = np.empty(n)
    rot = np.empty((3, 3))
    state = np.empty(1, np.uint64)
    ctr = np.zeros(1, np.int64)
    cand_u = np.empty((ROUND, m))
    cand_br = np.empty((ROUND, n - 2), np.bool_)
    cand_r = np.empty(ROUND)
    cand_in = np.empty(ROUND, np.bool_)
    work_res = np.empty((2, 2 * n + 1))
    work_jac = np.empty((2 * n + 1, m))
    res = work_res[0]
    ref = np.empty((n + 1, 3))
    goal = np.empty(12)
    jw = np.empty((12, 2 * n))                         # close_pose's Jacobians: the iterate's, the trial's
    a6 = np.empty((6, 6))
    vec = np.empty((3, 6))
    trial = np.empty((2, n))
    held = np.empty(2 * n, np.bool_)
    jr = 2 * n + 3 * (n + 1)
    t = np.empty(16)                                  # the target and its Solution row, local (no views per
    bits = t.view(np.uint64)                          # target or draw: each costs reference counting)
    op = np.empty((n + 1, 3))
    ob = np.empty(n)
    og = np.empty(n)
    osec = np.empty(n - 2, np.bool_)
    du = np.empty(m)                                  # the draw being built
    arc = np.empty(CURVE_SAMPLES + 1)                 # reference_curve_in's scratch
    dbr = np.empty(n - 2, np.bool_)
    for b in range(tip.shape[0]):
        for k in range(16):
            t[k] = tip[b, k]
        verdict = (False, False, False, np.nan, np.nan, np.nan)
        ctr[0] = 0
        state[0] = np.uint64(seed)
        for k in range(12):                           # the stream: seed and the pose's own bits
            splitmix_uniform(state)
            state[0] ^= bits[k]
        splitmix_uniform(state)
        place_tip(params, t, ref)
        chord = np.sqrt(ref[n - 1, 0] ** 2 + ref[n - 1, 1] ** 2 + ref[n - 1, 2] ** 2)     # |O_{n-1}|
        found = False
        joint = False
        a = 0
        rounds = 0
        tool_frame(t, goal)
        while a < samples and not found:
            kept = 0
            inside = 0
            for _d in range(ROUND):                   # a round of draws; the usable ones are kept
                if a >= samples:
                    break
                a += 1
                inscribed = a <= samples // 2
                for k in range(n - 2):
                    dbr[k] = splitmix_uniform(state) < 0.5
                    lo = (bnd[4, k] - bnd[0, k]) / (bnd[1, k] - bnd[0, k]) if inscribed else 0.0
                    du[2 * k] = lo + (1.0 - lo) * splitmix_uniform(state)
                    if 2 * k + 1 < m:
                        du[2 * k + 1] = splitmix_uniform(state)
                if a == 4:                            # the fourth draw: every distance at its largest
                    for k in range(m):                # (the stretched arm, the only answer at full reach)
                        du[k] = 1.0
                if a % 2 == 1 or a == 2:              # around a reference curve (module doc)
                    s0 = chord * (0.5 + splitmix_uniform(state))
                    s1 = chord * (0.5 + splitmix_uniform(state))
                    reference_curve_in(params, t, s0, s1, ref, arc)
                    if not (coords_near(params, bnd, t, ref, du, dbr, p, dist, ctr)
                            and _residual_of(params, t, p, beta, gamma, rot, roll, res)):
                        continue
                elif not _residual(params, bnd, t, du, dbr, p, dist, ctr, beta, gamma, rot, roll, res):
                    continue
                for k in range(m):                    # kept for the fallback
                    cand_u[kept, k] = du[k]
                for k in range(n - 2):
                    cand_br[kept, k] = dbr[k]
                cand_r[kept] = _sq(res)
                cand_in[kept] = _done(res, np.inf)
                kept += 1
                if not roll and cand_in[kept - 1]:    # within the box: position and approach are met
                    for k in range(m):
                        u[k] = du[k]
                    for k in range(n - 2):
                        br[k] = dbr[k]
                    found = True
                    break
                ok, verdict = _joint_try(params, t, goal, roll, beta, gamma, p, jw, a6, vec, trial, held, dist, br, rot,
                                         tol, ctr, op, ob, og, osec)
                if ok:
                    found = True
                    joint = True
                    break
                inside += 1
                if inside >= KEEP:
                    break
            if found or (roll and rounds < FAST_ROUNDS):
                rounds += 1
                continue
            rounds += 1
            order = np.argsort(cand_r[:kept])
            for j in order[:TRIES]:                   # Levenberg-Marquardt, the smallest residual first
                for k in range(m):
                    u[k] = cand_u[j, k]
                for k in range(n - 2):
                    br[k] = cand_br[j, k]
                if _refine(params, bnd, t, u, br, p, dist, ctr, beta, gamma, rot, roll, 0.1 * tol, 30, work_res,
                           work_jac):
                    found = True
                    break
        iout[b, 0] = a
        iout[b, 1] = ctr[0]
        if found:
            if not joint:
                build(params, bnd, t, u, br, p, dist, ctr)
        else:
            for k in range(m):
                dist[k] = np.nan
        if not joint:                                 # (a joint-space answer was judged already)
            verdict = solve_target(params, t, dist, br, op, ob, og, rot, osec)
        feas, degen, within, rr, pe, ae = verdict
        for k in range(n):                            # the Solution row (layout of IKSolution.VIEWS)
            fout[b, k] = ob[k]
            fout[b, n + k] = og[k]
        for k in range(n + 1):
            for e in range(3):
                fout[b, 2 * n + 3 * k + e] = op[k, e]
        fout[b, jr], fout[b, jr + 1], fout[b, jr + 2] = rr, pe, ae
        for k in range(m):
            fout[b, 5 * n + 6 + k] = dist[k]
        bout[b, 0], bout[b, 1], bout[b, 2] = feas, degen, within
        for k in range(n - 2):
            bout[b, 3 + k] = osec[k]
            bout[b, n + 1 + k] = br[k]
        bout[b, 2 * n - 1] = within and pe <= tol and ae <= tol and (abs(rr) <= tol or not roll)


def ik(chain: Chain, pose, *, roll: bool = True, seed: int | None = None, samples: int = 400,
       tol: float = 1e-9) -> IKSolution:
    """Free-space inverse kinematics: the distances and branches chosen, the roll closed (module doc).

    Parameters
    ----------
    chain : Chain
        The arm (any n >= 3).
    pose : array_like
        (..., 4, 4) target ^0T_n (rotation block orthonormal to 1e-3, det +1, last row [0, 0, 0, 1]).
    roll : bool, optional
        True (default): meet the full pose (position, approach and roll about the tool axis); False:
        position and approach only (the roll is whatever the first draw within the box gives).
    seed : int or None, optional
        Seed of the per-target random streams (a non-negative integer); None draws one from the
        operating system's entropy (the answers then differ between calls).
    samples : int, optional
        Largest number of draws of distances and branches per target (a positive integer).
    tol : float, optional
        Tolerance (> 0) on the position error, the approach error and, with ``roll``, |roll error|
        (radians) for ``success``.

    Returns
    -------
    IKSolution
        Leading shape of ``pose``. Its Solution fields are those of ``gsj_core.solve(chain, pose,
        distances, branches)`` for the distances and branches chosen (the same compiled code).
        A target for which nothing was found has ``success`` False and NaN distances; an answer is
        never called a success unless the checks above hold.

    Raises
    ------
    ValueError
        Naming the argument: a pose of the wrong shape or not a proper rotation, a bad ``seed``,
        ``samples`` or ``tol``.

    Notes
    -----
    The limits of the search (``benchmarks/README.md`` has the rates): a nearly stretched arm is the
    costly case (the joint-space iteration is singular at the straight arm, where no bend of universal
    joints turns the tool about its axis to first order, and most draws meet an empty interval), and a
    pose may be reported unsolved though reachable when ``samples`` draws all fail; a success is never
    wrong. For n = 3 the one distance cannot close the roll in general.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if not isinstance(roll, (bool, np.bool_)):
        raise ValueError(f"roll: expected True or False, got {roll!r}")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2 ** 63))
    elif isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2 ** 63:
        raise ValueError(f"seed: expected a non-negative integer below 2**63 or None, got {seed!r}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples: expected a positive integer, got {samples!r}")
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)) or not 0 < tol < np.inf:
        raise ValueError(f"tol: expected a positive finite number, got {tol!r}")
    if type(pose) is np.ndarray and pose.dtype == np.float64 and pose.shape == (4, 4):
        lead, flat = (), 1                            # one target: no conversions (the per-call path)
        tip = np.ascontiguousarray(pose.reshape(1, 16))
    else:
        tip = float_array("pose", pose)
        trailing_shape("pose", tip, (4, 4), "homogeneous 4x4 transforms")
        lead = tip.shape[:-2]
        flat = 1
        for size in lead:
            flat *= size
        tip = np.ascontiguousarray(tip.reshape(flat, 16))
    code, worst, det_min = check_inputs(tip, _NO_DISTANCES)
    if code != INPUT_OK:
        raise ValueError("pose: expected finite values, found NaN or inf" if code == 1 else
                         "pose: expected the last row of each transform to be [0, 0, 0, 1]")
    if worst > POSE_TOL:
        raise ValueError(f"pose: expected an orthonormal rotation block (R^T R = I to {POSE_TOL:g}), "
                         f"worst deviation {worst:.3g}")
    if det_min < 0:
        raise ValueError("pose: expected a proper rotation (det +1), found a reflection")
    n = chain.n
    fout = np.empty((flat, 7 * n + 1))
    bout = np.empty((flat, 2 * n), bool)
    iout = np.empty((flat, 2), np.int64)
    ik_batch(chain_params(chain), ik_bounds(chain), tip, int(seed), bool(roll), int(samples), float(tol), fout, bout,
             iout)
    return solution_from_buffers(n, lead, fout, bout, IKSolution, iout)


_NO_DISTANCES = np.empty((0, 0))
