"""The whole closed form: tip pose + distances + branches -> joint centres -> joint angles.

Eq. (4): O_{n-1} = p_n - l_n a_n; Eq. (7)-(9): O_i for i = n-2 .. 1 from three spheres (robust form,
gsj_core.spheres); Eq. (17)-(19): ^{i-1}a_i = R_{i-1}^T (p_i - p_{i-1}) / l_i; Eq. (6): beta_i, gamma_i.
Batched over the leading axes of ``tip_pose``, ``distances`` and ``branches`` (broadcast together).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._validate import POSE_TOL, bool_array, float_array, trailing_shape
from ._vec import cross, dot
from .chain import Chain
from .distances import check_joints
from .kernels import (INPUT_LAST_ROW, INPUT_NONFINITE_DISTANCES, INPUT_NONFINITE_POSE, INPUT_NONPOSITIVE_DISTANCES,
                      INPUT_OK, angles_batch, chain_params, solve_batch)

__all__ = ["Solution", "solve", "angles_from_joints", "roll_angle", "solution_from_buffers", "buffer_column",
           "buffer_scalar"]


@dataclass(frozen=True)
class Solution:
    """Result of :func:`solve` (leading shape ``...`` of the broadcast inputs).

    Attributes
    ----------
    beta, gamma : numpy.ndarray
        (..., n) joint angles, radians (NaN where not feasible).
    joints : numpy.ndarray
        (..., n+1, 3) joint centres O_0..O_n (NaN rows where not feasible).
    feasible : numpy.ndarray
        (...) bool: every sphere intersection exists (and is unique).
    degenerate : numpy.ndarray
        (...) bool: some intersection had collinear centres and a whole circle of solutions (then
        ``feasible`` is False: the distances do not fix the configuration).
    within_limits : numpy.ndarray
        (...) bool: feasible and every angle inside the joint box.
    roll_error : numpy.ndarray
        (...) signed angle (rad) about the tool axis from the reached n_n to the target's n_n: the
        closed form meets position and approach only (MATH.md); 6-DOF needs this to be 0.
    position_error, approach_error : numpy.ndarray
        (...) |p_n - p_target| and |a_n - a_target| of the forward kinematics of the solved angles
        (Eq. 1-3 on the angles found: an independent check of the solve).
    section_feasible : numpy.ndarray
        (..., n-2) bool: which sections (order i = n-2 .. 1) found their intersection; once one fails,
        every later section is False too (its centres are unknown).

    The fields are views of the two buffers the compiled kernel wrote (a row per target), each made on
    its first access (a one-target call that reads two fields pays for two views, not ten).
    """

    beta: np.ndarray = field(init=False)
    gamma: np.ndarray = field(init=False)
    joints: np.ndarray = field(init=False)
    feasible: np.ndarray = field(init=False)
    degenerate: np.ndarray = field(init=False)
    within_limits: np.ndarray = field(init=False)
    roll_error: np.ndarray = field(init=False)
    position_error: np.ndarray = field(init=False)
    approach_error: np.ndarray = field(init=False)
    section_feasible: np.ndarray = field(init=False)

    def __getattr__(self, name: str):
        """The view ``name`` of the buffers, made on first access and kept (only the fields above)."""
        make = self.VIEWS.get(name)
        if make is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        n, lead, fout, bout, iout = self.__dict__["_buffers"]
        value = make(n, lead, fout, bout, iout)
        object.__setattr__(self, name, value)
        return value


def buffer_column(buf: str, lo, hi, shape):
    """A maker of the view of columns lo(n):hi(n) of buffer ``buf`` ("f", "b" or "i": float, bool, int),
    shaped lead + shape(n) (:class:`Solution`'s lazily built fields).

    Parameters
    ----------
    buf : str
        "f", "b" or "i".
    lo, hi : callable
        n -> first and end column.
    shape : callable
        n -> the trailing shape of the field.

    Returns
    -------
    callable
        (n, lead, fout, bout, iout) -> numpy.ndarray.
    """
    def make(n, lead, fout, bout, iout):
        b = fout if buf == "f" else bout if buf == "b" else iout
        a, z = lo(n), hi(n)
        if lead == ():                    # one target: views of the row
            return b[0, a:z].reshape(shape(n))
        return b[:, a:z].reshape(lead + shape(n))
    return make


def buffer_scalar(buf: str, at):
    """A maker of the view of column at(n) of buffer ``buf``, shaped lead (0-d for one target).

    Parameters
    ----------
    buf : str
        "f", "b" or "i".
    at : callable
        n -> the column.

    Returns
    -------
    callable
        (n, lead, fout, bout, iout) -> numpy.ndarray.
    """
    def make(n, lead, fout, bout, iout):
        b = fout if buf == "f" else bout if buf == "b" else iout
        k = at(n)
        return b[0, k, ...] if lead == () else b[:, k].reshape(lead)
    return make


def _views() -> dict:
    """name -> maker of the field's view, in the order of kernels.FLOAT_FIELDS / BOOL_FIELDS (float
    row: beta, gamma, joints, roll, position, approach errors; bool row: feasible, degenerate,
    within_limits, section_feasible)."""
    col, scalar = buffer_column, buffer_scalar

    j = lambda n: 2 * n + 3 * (n + 1)                               # noqa: E731
    return {"beta": col("f", lambda n: 0, lambda n: n, lambda n: (n,)),
            "gamma": col("f", lambda n: n, lambda n: 2 * n, lambda n: (n,)),
            "joints": col("f", lambda n: 2 * n, j, lambda n: (n + 1, 3)),
            "roll_error": scalar("f", j),
            "position_error": scalar("f", lambda n: j(n) + 1),
            "approach_error": scalar("f", lambda n: j(n) + 2),
            "feasible": scalar("b", lambda n: 0),
            "degenerate": scalar("b", lambda n: 1),
            "within_limits": scalar("b", lambda n: 2),
            "section_feasible": col("b", lambda n: 3, lambda n: n + 1, lambda n: (n - 2,))}


_VIEWS = _views()
Solution.VIEWS = _VIEWS


def angles_from_joints(chain: Chain, joints) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles of the configuration whose centres are ``joints`` (Eq. 17-19 and 6).

    Parameters
    ----------
    chain : Chain
        The arm.
    joints : array_like
        (..., n+1, 3) joint centres O_0 .. O_n, O_0 at the origin, consecutive centres the chain's link
        lengths apart.

    Returns
    -------
    beta, gamma : numpy.ndarray
        (..., n) joint angles, radians.

    Raises
    ------
    ValueError
        Unless the centres are finite, O_0 is the origin and the link lengths match.
    """
    p = check_joints(chain, joints)
    lead = p.shape[:-2]
    flat = np.ascontiguousarray(p.reshape((-1, chain.n + 1, 3)))
    beta = np.empty((flat.shape[0], chain.n))
    gamma = np.empty((flat.shape[0], chain.n))
    angles_batch(chain_params(chain), flat, beta, gamma)
    return beta.reshape(lead + (chain.n,)), gamma.reshape(lead + (chain.n,))


def roll_angle(rotation, target_rotation) -> np.ndarray:
    """Signed angle about the target's approach axis from ``rotation``'s n to the target's n.

    Parameters
    ----------
    rotation, target_rotation : array_like
        (..., 3, 3) rotations (columns n, s, a), broadcast together.

    Returns
    -------
    numpy.ndarray
        (...) radians, in (-pi, pi].
    """
    n_r = rotation[..., :, 0]
    n_t = target_rotation[..., :, 0]
    a_t = target_rotation[..., :, 2]
    return np.arctan2(dot(cross(n_r, n_t), a_t), dot(n_r, n_t))


def _broadcast(chain: Chain, tip_pose, distances, branches):
    """Shape checks and broadcasting; the value checks run compiled (kernels.check_inputs).

    One target given as numpy arrays of the exact dtypes and shapes skips the conversions (the
    one-target-per-call path); anything else goes through them."""
    if (type(tip_pose) is np.ndarray and type(distances) is np.ndarray and type(branches) is np.ndarray
            and tip_pose.shape == (4, 4) and distances.shape == (chain.n_distances,)
            and branches.shape == (chain.n_sections,) and tip_pose.dtype == np.float64
            and distances.dtype == np.float64 and branches.dtype == np.bool_):
        return (), tip_pose, distances, branches
    tip = float_array("tip_pose", tip_pose)
    trailing_shape("tip_pose", tip, (4, 4), "homogeneous 4x4 transforms")
    dist = float_array("distances", distances)
    trailing_shape("distances", dist, (chain.n_distances,),
                   f"2n-5 = {chain.n_distances} distances in the paper's order")
    br = np.asarray(branches)
    if br.dtype != bool:
        br = bool_array("branches", br)
    trailing_shape("branches", br, (chain.n_sections,), f"n-2 = {chain.n_sections} booleans")
    lead = tip.shape[:-2]
    if dist.shape[:-1] != lead or br.shape[:-1] != lead:
        try:
            lead = np.broadcast_shapes(tip.shape[:-2], dist.shape[:-1], br.shape[:-1])
        except ValueError:
            raise ValueError(f"tip_pose, distances, branches: leading shapes {tip.shape[:-2]}, "
                             f"{dist.shape[:-1]}, {br.shape[:-1]} do not broadcast") from None
        tip = np.broadcast_to(tip, lead + (4, 4))
        dist = np.broadcast_to(dist, lead + dist.shape[-1:])
        br = np.broadcast_to(br, lead + br.shape[-1:])
    return lead, tip, dist, br


#: batch rows per call of the compiled kernel (bounds the time between two checks for Ctrl-C)
CHUNK = 65536

_INPUT_ERRORS = {
    INPUT_NONFINITE_POSE: "tip_pose: expected finite values, found NaN or inf",
    INPUT_LAST_ROW: "tip_pose: expected the last row of each transform to be [0, 0, 0, 1]",
    INPUT_NONFINITE_DISTANCES: "distances: expected finite values, found NaN or inf",
    INPUT_NONPOSITIVE_DISTANCES: "distances: expected every distance > 0",
}


def solve(chain: Chain, tip_pose, distances, branches) -> Solution:
    """Closed-form IK of the 2n-DOF arm (Eq. 4, 7-9, 17-19, 6), batched over leading axes.

    Parameters
    ----------
    chain : Chain
        The arm.
    tip_pose : array_like
        (..., 4, 4) target ^0T_n; only p_n and a_n are met (see ``Solution.roll_error``). The rotation
        block must be orthonormal to 1e-3 with det +1, the last row [0, 0, 0, 1].
    distances : array_like
        (..., 2n-5) in the paper's order l_v,n-1, l_O,n-2, ..., l_O,2, l_v,2 (all > 0).
    branches : array_like
        (..., n-2) booleans (or 0/1), sections i = n-2 .. 1; True = the positive side of the plane
        (O_0, O_{i+1}, O_{i+2}) (gsj_core.spheres).

    Returns
    -------
    Solution
        Leading shape: the three inputs' leading shapes broadcast together. Distances for which the
        spheres miss are not an error: ``feasible`` is False there.

    Raises
    ------
    ValueError
        Naming the argument: wrong shape, non-numeric, NaN/inf, a rotation block that is not a proper
        rotation, a wrong last row, a distance <= 0, leading shapes that do not broadcast.

    Notes
    -----
    The equations run compiled (:func:`gsj_core.kernels.solve_batch`: blocks of targets, each step
    vectorized across them, through the scalar functions of :func:`gsj_core.kernels.solve_target`); a
    single target and a batch take the same code. The arrays of the result are views of two buffers per call
    (one float, one bool, a row per target).
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    lead, tip, dist, br = _broadcast(chain, tip_pose, distances, branches)
    n = chain.n
    flat = 1
    for s in lead:
        flat *= s
    tip = np.ascontiguousarray(tip.reshape(flat, 16))
    dist = np.ascontiguousarray(dist.reshape(flat, chain.n_distances))
    br = np.ascontiguousarray(br.reshape(flat, chain.n_sections))
    fout = np.empty((flat, 5 * n + 6))
    bout = np.empty((flat, n + 1), bool)
    params = chain_params(chain)
    for k in range(0, max(flat, 1), CHUNK):
        code, worst, det_min = solve_batch(params, tip[k:k + CHUNK], dist[k:k + CHUNK], br[k:k + CHUNK],
                                           fout[k:k + CHUNK], bout[k:k + CHUNK])
        if code != INPUT_OK:
            raise ValueError(_INPUT_ERRORS[code])
        if worst > POSE_TOL:
            raise ValueError(f"tip_pose: expected an orthonormal rotation block (R^T R = I to {POSE_TOL:g}), "
                             f"worst deviation {worst:.3g}")
        if det_min < 0:
            raise ValueError("tip_pose: expected a proper rotation (det +1), found a reflection")
    return solution_from_buffers(n, lead, fout, bout)


def solution_from_buffers(n: int, lead: tuple, fout: np.ndarray, bout: np.ndarray, cls: type = Solution,
                          iout: np.ndarray | None = None) -> Solution:
    """The :class:`Solution` viewing the buffers written by :func:`gsj_core.kernels.solve_batch`.

    Parameters
    ----------
    n : int
        Number of joints.
    lead : tuple
        The leading shape of the result (product = number of rows).
    fout, bout : numpy.ndarray
        (B, 5n+6) float and (B, n+1) bool, in the order of ``kernels.FLOAT_FIELDS`` / ``BOOL_FIELDS``
        (a subclass may read further columns).
    cls : type, optional
        :class:`Solution` or a subclass whose ``VIEWS`` name its further fields.
    iout : numpy.ndarray or None, optional
        (B, k) int buffer of a subclass.

    Returns
    -------
    Solution
        An instance of ``cls``; its fields are made from the buffers on first access.
    """
    out = object.__new__(cls)
    object.__setattr__(out, "_buffers", (n, lead, fout, bout, iout))
    return out
