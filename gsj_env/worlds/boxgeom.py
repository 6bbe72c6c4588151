"""Exact distances to oriented boxes in numpy (pybullet-free): for building worlds around a witness and
for independent checks of the Sim.

A box is a row of 10 numbers: half extents (hx, hy, hz), centre (3), quaternion (x, y, z, w) of its
axes in the base frame (pybullet's convention). The signed distance of a point to a box is negative
inside. The signed distance from a segment to a convex set is a convex function of the segment
parameter, so a golden-section search finds the segment-box distance to any tolerance.
"""

from __future__ import annotations

import numpy as np

__all__ = ["quat_to_matrix", "matrix_to_quat", "point_box_distance", "segment_box_distance",
           "capsule_clearance", "near_boxes", "NEAR", "box_corners", "box_triangles"]

_GOLD = (np.sqrt(5.0) - 1.0) / 2.0


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrices of quaternions.

    Parameters
    ----------
    q : array_like
        (..., 4) quaternions (x, y, z, w), normalised here.

    Returns
    -------
    numpy.ndarray
        (..., 3, 3), columns the box axes.
    """
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def matrix_to_quat(m) -> np.ndarray:
    """Quaternions of rotation matrices (Shepperd's method: the numerically robust branch per element,
    vectorised).

    Parameters
    ----------
    m : array_like
        (..., 3, 3) rotation matrices.

    Returns
    -------
    numpy.ndarray
        (..., 4) quaternions (x, y, z, w).
    """
    m = np.asarray(m, float)
    lead = m.shape[:-2]
    a = m.reshape(-1, 3, 3)
    m00, m11, m22 = a[:, 0, 0], a[:, 1, 1], a[:, 2, 2]
    tr = m00 + m11 + m22
    cand = np.stack([tr, m00, m11, m22], axis=1)
    k = np.argmax(cand, axis=1)
    out = np.empty((a.shape[0], 4))
    for case in range(4):
        sel = k == case
        if not np.any(sel):
            continue
        b = a[sel]
        if case == 0:
            s = np.sqrt(tr[sel] + 1.0) * 2
            q = [(b[:, 2, 1] - b[:, 1, 2]) / s, (b[:, 0, 2] - b[:, 2, 0]) / s, (b[:, 1, 0] - b[:, 0, 1]) / s, 0.25 * s]
        elif case == 1:
            s = np.sqrt(1.0 + b[:, 0, 0] - b[:, 1, 1] - b[:, 2, 2]) * 2
            q = [0.25 * s, (b[:, 0, 1] + b[:, 1, 0]) / s, (b[:, 0, 2] + b[:, 2, 0]) / s, (b[:, 2, 1] - b[:, 1, 2]) / s]
        elif case == 2:
            s = np.sqrt(1.0 + b[:, 1, 1] - b[:, 0, 0] - b[:, 2, 2]) * 2
            q = [(b[:, 0, 1] + b[:, 1, 0]) / s, 0.25 * s, (b[:, 1, 2] + b[:, 2, 1]) / s, (b[:, 0, 2] - b[:, 2, 0]) / s]
        else:
            s = np.sqrt(1.0 + b[:, 2, 2] - b[:, 0, 0] - b[:, 1, 1]) * 2
            q = [(b[:, 0, 2] + b[:, 2, 0]) / s, (b[:, 1, 2] + b[:, 2, 1]) / s, 0.25 * s, (b[:, 1, 0] - b[:, 0, 1]) / s]
        out[sel] = np.stack(q, axis=1)
    return out.reshape(lead + (4,))


def _local(points, boxes):
    """points (..., P, 3), boxes (K, 10) -> local coordinates (..., P, K, 3) and half extents (K, 3)."""
    boxes = np.asarray(boxes, float)
    rot = quat_to_matrix(boxes[:, 6:10])                       # (K, 3, 3)
    rel = np.asarray(points, float)[..., :, None, :] - boxes[:, 3:6]
    loc = np.einsum("...pki,kij->...pkj", rel, rot)
    return loc, boxes[:, 0:3]


def point_box_distance(points, boxes) -> np.ndarray:
    """Signed distance from each point to each box (negative inside).

    Parameters
    ----------
    points : array_like
        (P, 3).
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).

    Returns
    -------
    numpy.ndarray
        (P, K).
    """
    loc, half = _local(points, boxes)
    q = np.abs(loc) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(q.max(axis=-1), 0.0)
    return outside + inside


def segment_box_distance(a, b, boxes, iters: int = 36) -> np.ndarray:
    """Signed distance from each segment a[s] -> b[s] to each box (golden-section search along it).

    Parameters
    ----------
    a, b : array_like
        (S, 3) each.
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).
    iters : int
        Golden-section iterations.

    Returns
    -------
    numpy.ndarray
        (S, K).
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    boxes = np.asarray(boxes, float)
    S, K = a.shape[0], boxes.shape[0]
    lo = np.zeros((S, K))
    hi = np.ones((S, K))
    rot = quat_to_matrix(boxes[:, 6:10])
    half = boxes[:, 0:3]
    la = np.einsum("ski,kij->skj", a[:, None, :] - boxes[:, 3:6], rot)
    lb = np.einsum("ski,kij->skj", b[:, None, :] - boxes[:, 3:6], rot)
    d = lb - la

    def f(t):
        q = np.abs(la + t[..., None] * d) - half
        return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)

    x1 = hi - _GOLD * (hi - lo)
    x2 = lo + _GOLD * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iters):
        left = f1 < f2                      # the minimum lies in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        t_new = np.where(left, hi - _GOLD * (hi - lo), lo + _GOLD * (hi - lo))
        f_new = f(t_new)
        x1, x2 = np.where(left, t_new, x2), np.where(left, x1, t_new)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
    return np.minimum(np.minimum(f(np.zeros((S, K))), f(np.ones((S, K)))), np.minimum(f1, f2))


#: boxes whose bounding sphere is this far from a link's bounding sphere or farther are not measured
NEAR = 0.5


def near_boxes(joints, boxes) -> np.ndarray:
    """The boxes :func:`capsule_clearance` measures for each link: those whose bounding sphere comes within
    :data:`NEAR` of the link's.

    Parameters
    ----------
    joints : numpy.ndarray
        (n+1, 3) float.
    boxes : numpy.ndarray
        (K, 10) float.

    Returns
    -------
    numpy.ndarray
        (n, K) bool.
    """
    mid = 0.5 * (joints[1:] + joints[:-1])
    seg_r = 0.5 * np.linalg.norm(joints[1:] - joints[:-1], axis=1)
    box_r = np.linalg.norm(boxes[:, 0:3], axis=1)
    return np.stack([np.linalg.norm(boxes[:, 3:6] - mid[k], axis=1) - box_r - seg_r[k] < NEAR
                     for k in range(len(mid))]).reshape(len(mid), len(boxes))


def capsule_clearance(joints, boxes, radius: float, chunk: int = 512) -> np.ndarray:
    """Clearance of the links of a configuration against boxes (numpy, exact: no margin).

    The min over boxes of the segment-box distance, minus the capsule radius. Boxes whose bounding sphere
    is :data:`NEAR` or farther from the segment's are skipped (:func:`near_boxes`; inf when none is nearer).

    Parameters
    ----------
    joints : array_like
        (n+1, 3).
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).
    radius : float
        The capsule radius delta.
    chunk : int
        Boxes per vectorised batch.

    Returns
    -------
    numpy.ndarray
        (n,).
    """
    j = np.asarray(joints, float)
    boxes = np.asarray(boxes, float)
    out = np.full(len(j) - 1, np.inf)
    mask = near_boxes(j, boxes)
    for k in range(len(j) - 1):
        near = np.flatnonzero(mask[k])
        if near.size == 0:
            continue
        best = np.inf
        for s in range(0, near.size, chunk):
            sel = boxes[near[s:s + chunk]]
            best = min(best, float(segment_box_distance(j[k:k + 1], j[k + 1:k + 2], sel).min()))
        out[k] = best
    return out - radius


def box_corners(boxes) -> np.ndarray:
    """The corners of boxes.

    Parameters
    ----------
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).

    Returns
    -------
    numpy.ndarray
        (K, 8, 3).
    """
    boxes = np.asarray(boxes, float)
    rot = quat_to_matrix(boxes[:, 6:10])
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    local = signs[None, :, :] * boxes[:, None, 0:3]
    return boxes[:, None, 3:6] + np.einsum("kij,kpj->kpi", rot, local)


#: the 12 triangles of a box over the corner order of :func:`box_corners` (outward normals)
_BOX_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                       [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def box_triangles(boxes) -> tuple:
    """Boxes as a triangle soup.

    Parameters
    ----------
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).

    Returns
    -------
    tuple of numpy.ndarray
        Vertices (8K, 3) and faces (12K, 3) int.
    """
    corners = box_corners(boxes).reshape(-1, 3)
    k = np.asarray(boxes).shape[0]
    faces = (_BOX_FACES[None, :, :] + 8 * np.arange(k)[:, None, None]).reshape(-1, 3)
    return corners, faces
