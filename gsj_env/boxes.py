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
from typing import NamedTuple

import numpy as np
from numba import njit

from .meshbvh import segment_box_distance
from .worlds.boxgeom import quat_to_matrix

__all__ = ["BOX_MARGIN", "pack_boxes", "boxes_clearance", "segments_clearance", "length_windows", "link_length",
           "capsule_axis", "segment_box_depth", "boxes_rays", "BoxWalls"]


class BoxWalls(NamedTuple):
    """A world whose walls are boxes only, as compiled code queries it (``gsj_env.sim.Sim.box_walls``): the
    arguments of :func:`segments_clearance` (but the segments and the cap) and of :func:`boxes_rays`."""

    boxes: np.ndarray            #: (K, 22) the walls for the capsule queries (:func:`pack_boxes`)
    windows: np.ndarray          #: the chain's :func:`length_windows`
    lengths: np.ndarray
    radius: float                #: the link capsules' radius delta
    margin: float                #: the Sim's query margin (the cap of a query without a bound)
    ray_boxes: np.ndarray        #: the boxes the rays are tested against

#: pybullet's collision margin of a box: its edges and corners are rounded by it (reproduced here)
BOX_MARGIN = 0.001

#: columns of a packed box: its rotation (9, row-major: local -> world), centre (3), the shrunk box's lo (3)
#: and hi (3) in its own frame, the radius of its bounding sphere (1), the box's own half extents (3: the
#: rays' box, :func:`boxes_rays`)
_COLUMNS = 22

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
        (K, 22) float64, C-contiguous: rotation (9), centre (3), lo (3) and hi (3) of the box shrunk by
        :data:`BOX_MARGIN` in its own frame, bounding-sphere radius (1), half extents (3).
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
    out[:, 19:22] = half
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
        (K, 22) from :func:`pack_boxes`.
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


def length_windows(lengths) -> tuple:
    """The chain's rule for a segment as long as a link (``gsj_env.sim``): a segment whose length d rounds
    to a link length l at 12 decimals (round(d, 12) == round(l, 12)) gets the capsule of length l. Rounding
    is monotone, so the doubles d that select l form an interval, found here by bisection on the doubles;
    lengths that round alike select the first of them.

    Parameters
    ----------
    lengths : array_like
        (n,) link lengths, in the chain's order.

    Returns
    -------
    windows : numpy.ndarray
        (L, 2) the smallest and largest d that select each distinct length (:func:`link_length`).
    selected : numpy.ndarray
        (L,) those lengths.
    """
    firsts = {}
    for length in np.asarray(lengths, float).reshape(-1).tolist():
        firsts.setdefault(round(length, 12), length)
    out = []
    for key, length in firsts.items():
        ends = []
        for far in (length - 1e-11, length + 1e-11):      # 1e-11 away always rounds to another key
            inside, outside = length, far
            while True:
                mid = 0.5 * (inside + outside)
                if mid == inside or mid == outside:
                    break
                if round(mid, 12) == key:
                    inside = mid
                else:
                    outside = mid
            ends.append(inside)
        out.append(ends)
    return np.array(out, float).reshape(-1, 2), np.array(list(firsts.values()), float)


@njit(**_JIT)
def link_length(d, windows, lengths):
    """The length of the capsule a segment of length ``d`` is queried with: the link length whose window
    (:func:`length_windows`) holds ``d``, else ``d`` itself."""
    for j in range(windows.shape[0]):
        if windows[j, 0] <= d <= windows[j, 1]:
            return lengths[j]
    return d


@njit(**_JIT)
def capsule_axis(ax, ay, az, dx, dy, dz, d, length):
    """The axis of the capsule queried for the segment a -> a + (dx, dy, dz) of length ``d``: ``length``
    centred on the segment's midpoint, along it (along z if d = 0). Returns its ends (px, py, pz, qx, qy, qz)."""
    if d > 0.0:
        h = 0.5 * length / d
        ux, uy, uz = h * dx, h * dy, h * dz
    else:
        ux, uy, uz = 0.0, 0.0, 0.5 * length
    mx, my, mz = ax + 0.5 * dx, ay + 0.5 * dy, az + 0.5 * dz
    return mx - ux, my - uy, mz - uz, mx + ux, my + uy, mz + uz


@njit(**_JIT)
def segments_clearance(boxes, A, B, windows, lengths, radius, cap):
    """:func:`boxes_clearance` of K segments A[k] -> B[k], each as the Sim queries one
    (``gsj_env.sim.Sim.segment_clearance`` without a length): the capsule of :func:`link_length`, along
    :func:`capsule_axis`.

    Parameters
    ----------
    boxes : numpy.ndarray
        (K, 22) from :func:`pack_boxes`.
    A, B : numpy.ndarray
        (K, 3) each.
    windows, lengths : numpy.ndarray
        From :func:`length_windows` of the chain's lengths.
    radius, cap : float
        As :func:`boxes_clearance`.

    Returns
    -------
    numpy.ndarray
        (K,).
    """
    K = A.shape[0]
    out = np.empty(K)
    for k in range(K):
        ax, ay, az = A[k, 0], A[k, 1], A[k, 2]
        dx, dy, dz = B[k, 0] - ax, B[k, 1] - ay, B[k, 2] - az
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        px, py, pz, qx, qy, qz = capsule_axis(ax, ay, az, dx, dy, dz, d, link_length(d, windows, lengths))
        out[k] = boxes_clearance(boxes, px, py, pz, qx, qy, qz, radius, cap)
    return out


@njit(**_JIT)
def boxes_rays(boxes, origins, ends):
    """The first hit of each ray origin -> end with the boxes (their own extents, no margin: the faces
    that :meth:`gsj_env.worlds.World.triangles` gives), as a fraction of its length.

    Each box is tested by its slabs in its own frame (the ray enters at the largest entry fraction of the
    three slabs and leaves at the smallest exit): a ray that starts outside the box hits it where it enters,
    one that starts inside where it leaves (as a ray meets the box's triangles). A box whose bounding
    sphere misses the bounding box of all the rays, or the ray's own bounding sphere, is skipped.

    Parameters
    ----------
    boxes : numpy.ndarray
        (K, 22) from :func:`pack_boxes`.
    origins, ends : numpy.ndarray
        (R, 3) each.

    Returns
    -------
    numpy.ndarray
        (R,) hit fractions in [0, 1], 1.0 where a ray meets no box.
    """
    R = origins.shape[0]
    out = np.ones(R)
    if R == 0:
        return out
    lo0, lo1, lo2 = np.inf, np.inf, np.inf
    hi0, hi1, hi2 = -np.inf, -np.inf, -np.inf
    for r in range(R):
        for p in (origins[r], ends[r]):
            lo0, lo1, lo2 = min(lo0, p[0]), min(lo1, p[1]), min(lo2, p[2])
            hi0, hi1, hi2 = max(hi0, p[0]), max(hi1, p[1]), max(hi2, p[2])
    for k in range(boxes.shape[0]):
        b = boxes[k]
        cx, cy, cz = b[9], b[10], b[11]
        gx = max(lo0 - cx, 0.0, cx - hi0)              # the box's centre to the rays' bounding box
        gy = max(lo1 - cy, 0.0, cy - hi1)
        gz = max(lo2 - cz, 0.0, cz - hi2)
        if gx * gx + gy * gy + gz * gz > b[18] * b[18]:
            continue
        for r in range(R):
            ox, oy, oz = origins[r, 0], origins[r, 1], origins[r, 2]
            dx, dy, dz = ends[r, 0] - ox, ends[r, 1] - oy, ends[r, 2] - oz
            mx, my, mz = ox + 0.5 * dx - cx, oy + 0.5 * dy - cy, oz + 0.5 * dz - cz
            half_len = 0.5 * math.sqrt(dx * dx + dy * dy + dz * dz)
            reach = b[18] + half_len
            if mx * mx + my * my + mz * mz > reach * reach:
                continue
            ax, ay, az = ox - cx, oy - cy, oz - cz
            t_in, t_out = -np.inf, np.inf
            miss = False
            for a in range(3):
                o = b[a] * ax + b[3 + a] * ay + b[6 + a] * az      # R^T (o - c), R^T d: the box's frame
                d = b[a] * dx + b[3 + a] * dy + b[6 + a] * dz
                h = b[19 + a]
                if d == 0.0:
                    if o < -h or o > h:
                        miss = True
                        break
                    continue
                ta = (-h - o) / d
                tb = (h - o) / d
                if ta > tb:
                    ta, tb = tb, ta
                t_in = max(t_in, ta)
                t_out = min(t_out, tb)
            if miss or t_in > t_out:
                continue
            t = t_in if t_in >= 0.0 else t_out          # from inside: where the ray leaves the box
            if 0.0 <= t <= 1.0 and t < out[r]:
                out[r] = t
    return out
