"""Capsule clearance against a world's boxes, in numba: pybullet's answer, without pybullet.

The paper's Eq. (12)-(16) clearance of a link, with the walls given as boxes: a procedural world is a
hundred or two oriented boxes (half extents, centre, quaternion: ``World.boxes``). pybullet's
closest-point query of a link's capsule against them (``getClosestPoints``) cost 30-50 us a call, most
of the searches' time; here the same number costs ~5 us (benchmarks/README.md, "Box clearance in numba"):

* **Outside.** Bullet keeps a box as the box shrunk by its collision margin (:data:`BOX_MARGIN`, 0.001)
  swept by a sphere of that radius, and a capsule as its axis segment swept by the link radius; its
  distance between two such shapes is the distance between their cores less both radii. So the clearance
  is ``segment_box_distance(axis, shrunk box) - BOX_MARGIN - radius``
  (:func:`gsj_env.meshbvh.segment_box_distance`, exact): equal to pybullet's to ~1e-15 wherever the axis
  stays outside the shrunk box (tests/env/test_boxes.py), including pybullet's rounding of the box's
  edges and corners (gsj_env.sim's module doc: what :data:`gsj_env.sim.COLLISION_TOL` covers).
* **Inside.** Where the axis enters the shrunk box, the clearance is minus (the penetration depth of the
  axis into the shrunk box + ``BOX_MARGIN`` + radius): the depth is the least translation that separates
  the segment from the box, the least overlap over the separating axes of a segment and a box (the box's
  three face normals and the segment's direction crossed with each of them: the face normals of their
  Minkowski difference), exact (:func:`segment_box_depth`). pybullet's EPA solver returns the same to
  1e-9 on 5,999 of 6,000 random such configurations and a smaller depth on the other
  (benchmarks/bench_boxes.py). Either way the link collides.

Culling: a box whose bounding sphere (radius: its half diagonal) is farther from the axis than the best
clearance so far plus the radius is skipped; the bound ``cap`` (the query margin) starts the best, so
the cost falls with the margin, as pybullet's did. Every kernel is compiled with ``cache=True``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .meshbvh import segment_box_distance
from .worlds.boxgeom import quat_to_matrix

__all__ = ["BOX_MARGIN", "pack_boxes", "boxes_clearance", "segment_box_depth"]

#: pybullet's collision margin of a box: its edges and corners are rounded by it (reproduced here)
BOX_MARGIN = 0.001

#: columns of a packed box: its rotation (9, row-major: local -> world), centre (3), the shrunk box's lo (3)
#: and hi (3) in its own frame, the radius of its bounding sphere (1)
_COLUMNS = 19

_JIT = dict(cache=True, nogil=True, error_model="numpy")


def pack_boxes(boxes) -> np.ndarray:
    """Boxes as :func:`boxes_clearance` reads them.

    Parameters
    ----------
    boxes : array_like
        (K, 10) half extents (3), centre (3), quaternion (x, y, z, w; normalised here), as ``World.boxes``.

    Returns
    -------
    numpy.ndarray
        (K, 19) float64, C-contiguous: rotation (9), centre (3), lo (3) and hi (3) of the box shrunk by
        :data:`BOX_MARGIN` in its own frame, bounding-sphere radius (1).
    """
    b = np.asarray(boxes, float)
    if b.ndim != 2 or b.shape[1] != 10:
        raise ValueError(f"boxes: expected shape (K, 10), got {b.shape}")
    half = b[:, 0:3]
    if np.any(half < BOX_MARGIN):
        raise ValueError(f"boxes: every half extent must be >= {BOX_MARGIN} (pybullet's box margin), "
                         f"got {half.min():.6g}")
    out = np.empty((len(b), _COLUMNS))
    out[:, 0:9] = quat_to_matrix(b[:, 6:10]).reshape(len(b), 9)
    out[:, 9:12] = b[:, 3:6]
    out[:, 12:15] = -(half - BOX_MARGIN)
    out[:, 15:18] = half - BOX_MARGIN
    out[:, 18] = np.linalg.norm(half, axis=1)
    return np.ascontiguousarray(out)


@njit(**_JIT)
def segment_box_depth(a0, a1, a2, d0, d1, d2, h0, h1, h2):
    """The penetration depth of the segment a + t d (t in [0, 1]) into the box [-h, h]: the least
    translation that separates them (for a segment that meets the box; 0 on its surface).

    The least overlap over the separating axes: the box's face normals e_k (overlap
    min(max_t s_k + h_k, h_k - min_t s_k) of the segment's coordinate s_k) and n_k = d x e_k / |d x e_k|
    (the segment projects to one point s there, the box to [-R, R] with R = sum_j h_j |n_j|:
    min(s + R, R - s)).

    Parameters
    ----------
    a0, a1, a2 : float
        The segment's start a (box frame).
    d0, d1, d2 : float
        Its direction d (the end is a + d).
    h0, h1, h2 : float
        The box's half extents.

    Returns
    -------
    float
    """
    best = np.inf
    a = (a0, a1, a2)
    d = (d0, d1, d2)
    h = (h0, h1, h2)
    for k in range(3):
        lo = min(a[k], a[k] + d[k])
        hi = max(a[k], a[k] + d[k])
        best = min(best, min(hi + h[k], h[k] - lo))
    for k in range(3):
        if k == 0:
            n0, n1, n2 = 0.0, d2, -d1
        elif k == 1:
            n0, n1, n2 = -d2, 0.0, d0
        else:
            n0, n1, n2 = d1, -d0, 0.0
        nn = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if nn < 1e-12:                             # d along e_k: no such axis
            continue
        n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn
        s = a0 * n0 + a1 * n1 + a2 * n2
        r = h0 * abs(n0) + h1 * abs(n1) + h2 * abs(n2)
        best = min(best, min(s + r, r - s))
    return best


@njit(**_JIT)
def boxes_clearance(boxes, px, py, pz, qx, qy, qz, radius, cap):
    """Clearance of the capsule of ``radius`` around the axis p -> q against ``boxes`` (module doc),
    capped at ``cap``.

    Parameters
    ----------
    boxes : numpy.ndarray
        (K, 19) from :func:`pack_boxes`.
    px, py, pz, qx, qy, qz : float
        The capsule's axis, from p to q (world frame).
    radius : float
        The capsule's radius.
    cap : float
        Clearances above it are reported as it (and boxes beyond it are not measured).

    Returns
    -------
    float
        <= 0 where the capsule touches or penetrates a box.
    """
    dx, dy, dz = qx - px, qy - py, qz - pz
    dd = dx * dx + dy * dy + dz * dz
    best = cap
    for k in range(boxes.shape[0]):
        b = boxes[k]
        cx, cy, cz = b[9], b[10], b[11]
        t = 0.0
        if dd > 0.0:
            t = min(max(((cx - px) * dx + (cy - py) * dy + (cz - pz) * dz) / dd, 0.0), 1.0)
        ex, ey, ez = px + t * dx - cx, py + t * dy - cy, pz + t * dz - cz
        if math.sqrt(ex * ex + ey * ey + ez * ez) - b[18] - radius >= best:
            continue
        ax, ay, az = px - cx, py - cy, pz - cz
        a0 = b[0] * ax + b[3] * ay + b[6] * az          # R^T (p - c), R^T d: the box's frame
        a1 = b[1] * ax + b[4] * ay + b[7] * az
        a2 = b[2] * ax + b[5] * ay + b[8] * az
        d0 = b[0] * dx + b[3] * dy + b[6] * dz
        d1 = b[1] * dx + b[4] * dy + b[7] * dz
        d2 = b[2] * dx + b[5] * dy + b[8] * dz
        g = segment_box_distance(a0, a1, a2, d0, d1, d2, b[12:18])
        if g > 0.0:
            g = g - BOX_MARGIN - radius
        else:
            g = -segment_box_depth(a0, a1, a2, d0, d1, d2, b[15], b[16], b[17]) - BOX_MARGIN - radius
        if g < best:
            best = g
    return best
