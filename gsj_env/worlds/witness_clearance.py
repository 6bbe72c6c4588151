"""The witness test of world building, compiled: :func:`gsj_env.worlds.boxgeom.capsule_clearance`'s
numbers from the exact segment-box distance instead of its golden-section search.

A procedural world is kept only when its witness (and, for path worlds, every configuration of the
path) clears the walls by a design margin: the clearance of every link against every box near it, the
Eq. (12)-(16) distance with the walls as boxes. :func:`gsj_env.worlds.boxgeom.capsule_clearance` finds
each segment-box distance by a golden-section search in numpy (36 steps of a convex function: within
about 1e-7 of the exact distance, never below it), and that search was a third of an evaluation's time.
Here the same distance is exact (:func:`gsj_env.meshbvh.segment_box_distance`, the Sim's own kernel),
over the same boxes (``boxgeom.near_boxes``: inf when none is near).

**The same worlds.** A world generator compares the smallest clearance with a threshold. Where the exact
value lies within :data:`BAND` of it, :func:`clearances_against` returns the golden-section values
instead, so that every accept/reject decision is the one the golden-section search made and every
suite holds the same worlds (tests/env/test_witness_clearance.py checks the error bound and the suites).
A link whose axis enters a box gets the golden-section value too (a negative clearance: the point of
the link deepest inside, which only rejects the world).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..meshbvh import segment_box_distance as _exact_segment_box
from .boxgeom import capsule_clearance, near_boxes, quat_to_matrix

__all__ = ["BAND", "links_clearance", "clearances_against"]

#: how near a threshold the exact smallest clearance may lie before the golden-section values decide
#: (their error is below 1e-7: 0.618^36 of a link's length, tests/env/test_witness_clearance.py)
BAND = 1e-6

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT)
def _links_distance(joints, rot, centre, half, near):
    """Per link, the smallest exact distance of its axis to the boxes marked ``near`` (inf: none);
    NaN where the axis meets a box (distance 0: the caller measures that link's depth)."""
    n = joints.shape[0] - 1
    out = np.full(n, np.inf)
    box = np.empty(6)
    for k in range(n):
        px, py, pz = joints[k, 0], joints[k, 1], joints[k, 2]
        dx, dy, dz = joints[k + 1, 0] - px, joints[k + 1, 1] - py, joints[k + 1, 2] - pz
        best = np.inf
        for j in range(centre.shape[0]):
            if not near[k, j]:
                continue
            ax, ay, az = px - centre[j, 0], py - centre[j, 1], pz - centre[j, 2]
            r = rot[j]                                    # local -> world: the box frame is R^T (x - c)
            a0 = r[0, 0] * ax + r[1, 0] * ay + r[2, 0] * az
            a1 = r[0, 1] * ax + r[1, 1] * ay + r[2, 1] * az
            a2 = r[0, 2] * ax + r[1, 2] * ay + r[2, 2] * az
            d0 = r[0, 0] * dx + r[1, 0] * dy + r[2, 0] * dz
            d1 = r[0, 1] * dx + r[1, 1] * dy + r[2, 1] * dz
            d2 = r[0, 2] * dx + r[1, 2] * dy + r[2, 2] * dz
            for i in range(3):
                box[i] = -half[j, i]
                box[3 + i] = half[j, i]
            g = _exact_segment_box(a0, a1, a2, d0, d1, d2, box)
            if g <= 0.0:
                best = np.nan
                break
            if g < best:
                best = g
        out[k] = best
    return out


def links_clearance(joints, boxes, radius: float, rotations=None) -> np.ndarray:
    """Clearance of the links of a configuration against boxes: :func:`boxgeom.capsule_clearance`'s
    numbers, exact (module doc).

    Parameters
    ----------
    joints : array_like
        (n+1, 3) joint centres.
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).
    radius : float
        The capsule radius delta.
    rotations : numpy.ndarray, optional
        (K, 3, 3) the boxes' rotations (``boxgeom.quat_to_matrix`` of their quaternions), when the caller
        measures several configurations against the same boxes.

    Returns
    -------
    numpy.ndarray
        (n,): the smallest distance of each link's axis to the boxes near it, less ``radius`` (inf where
        no box is near); a link whose axis meets a box gets the golden-section value (negative).
    """
    j = np.ascontiguousarray(np.asarray(joints, float))
    b = np.asarray(boxes, float)
    if j.ndim != 2 or j.shape[1] != 3 or len(j) < 2:
        raise ValueError(f"joints: expected shape (n+1, 3), got {j.shape}")
    if b.ndim != 2 or b.shape[1] != 10:
        raise ValueError(f"boxes: expected shape (K, 10), got {b.shape}")
    if len(b) == 0:
        return np.full(len(j) - 1, np.inf)
    rot = np.ascontiguousarray(quat_to_matrix(b[:, 6:10]) if rotations is None else rotations)
    out = _links_distance(j, rot, np.ascontiguousarray(b[:, 3:6]), np.ascontiguousarray(b[:, 0:3]), near_boxes(j, b))
    deep = np.flatnonzero(np.isnan(out))
    out = out - radius
    for k in deep:                                    # the axis enters a box: the golden-section depth
        out[k] = capsule_clearance(j[k:k + 2], b, radius)[0]
    return out


def clearances_against(configs, boxes, radius: float, threshold: float) -> list:
    """The clearances of several configurations, for a decision ``min > threshold`` that is the
    golden-section search's own (module doc).

    Parameters
    ----------
    configs : sequence of array_like
        (n+1, 3) configurations.
    boxes : array_like
        (K, 10) boxes.
    radius : float
        The capsule radius.
    threshold : float
        The value the caller compares the smallest clearance with.

    Returns
    -------
    list of numpy.ndarray
        Per configuration, (n,) clearances: exact (:func:`links_clearance`), or all from
        :func:`boxgeom.capsule_clearance` when the exact smallest lies within :data:`BAND` of ``threshold``.
    """
    b = np.asarray(boxes, float)
    rot = quat_to_matrix(b[:, 6:10]) if len(b) else None
    out = [links_clearance(q, b, radius, rotations=rot) for q in configs]
    smallest = min(float(c.min()) for c in out) if out else np.inf
    if abs(smallest - threshold) <= BAND:
        out = [capsule_clearance(q, b, radius) for q in configs]
    return out
