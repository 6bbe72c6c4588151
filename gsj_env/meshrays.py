"""Rays against dense triangle meshes through the tree of gsj_env.meshbvh, in numba.

The environments' sensing casts fans of rays (gsj_env.observation); against a user's mesh they go
through the same tree of oriented boxes as the clearance queries (and against a procedural world's boxes
through a tree of their triangles, gsj_env.sim): depth first, the child the ray enters
first on top, a node the ray misses or enters beyond the nearest hit so far skipped, each triangle of a
leaf reached tested exactly (Moller and Trumbore). The hit fractions are those of pybullet's
rayTestBatch on the same mesh to 1e-6 (tests/env/test_meshbvh.py). Compiled with ``cache=True``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["bvh_rays"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT)
def _ray_box(ox, oy, oz, dx, dy, dz, box, t_hi):
    """The entry fraction of the ray o + t d (t in [0, t_hi]) into a node's oriented box, or inf when it
    misses it (slabs along e0, e1, e2)."""
    t0 = 0.0
    t1 = t_hi
    for a in range(3):
        o = box[3 * a] * ox + box[3 * a + 1] * oy + box[3 * a + 2] * oz
        d = box[3 * a] * dx + box[3 * a + 1] * dy + box[3 * a + 2] * dz
        lo, hi = box[9 + a], box[12 + a]
        if d == 0.0:
            if o < lo or o > hi:
                return np.inf
            continue
        ta = (lo - o) / d
        tb = (hi - o) / d
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
        if t0 > t1:
            return np.inf
    return t0


@njit(**_JIT)
def _ray_triangle(ox, oy, oz, dx, dy, dz, t, o):
    """The fraction of the ray o + s d (s in [0, 1]) where it meets the triangle t[o:o + 9] (Moller and
    Trumbore), or inf (a ray parallel to the triangle's plane misses it)."""
    ax, ay, az = t[o], t[o + 1], t[o + 2]
    e1x, e1y, e1z = t[o + 3] - ax, t[o + 4] - ay, t[o + 5] - az
    e2x, e2y, e2z = t[o + 6] - ax, t[o + 7] - ay, t[o + 8] - az
    hx, hy, hz = dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x
    det = e1x * hx + e1y * hy + e1z * hz
    if det == 0.0:
        return np.inf
    inv = 1.0 / det
    sx, sy, sz = ox - ax, oy - ay, oz - az
    u = (sx * hx + sy * hy + sz * hz) * inv
    if u < 0.0 or u > 1.0:
        return np.inf
    qx, qy, qz = sy * e1z - sz * e1y, sz * e1x - sx * e1z, sx * e1y - sy * e1x
    v = (dx * qx + dy * qy + dz * qz) * inv
    if v < 0.0 or u + v > 1.0:
        return np.inf
    s = (e2x * qx + e2y * qy + e2z * qz) * inv
    if s < 0.0 or s > 1.0:
        return np.inf
    return s


@njit(**_JIT)
def bvh_rays(tri, box, node, origins, ends):
    """The first hit of each ray origin -> end with the mesh's triangles, as a fraction of its length.

    Depth first through the tree, the node the ray enters first on top; a node the ray enters beyond the
    nearest hit so far (or misses) is skipped: exact (each triangle the ray could meet first is tested).

    Parameters
    ----------
    tri, box, node : numpy.ndarray
        A :class:`gsj_env.meshbvh.MeshBVH`'s arrays.
    origins, ends : numpy.ndarray
        (R, 3) each.

    Returns
    -------
    numpy.ndarray
        (R,) hit fractions, 1.0 where a ray meets no triangle.
    """
    flat = tri.reshape(-1)
    R = origins.shape[0]
    out = np.ones(R)
    stack = np.empty(256, np.int64)
    entry = np.empty(256)
    for r in range(R):
        ox, oy, oz = origins[r, 0], origins[r, 1], origins[r, 2]
        dx, dy, dz = ends[r, 0] - ox, ends[r, 1] - oy, ends[r, 2] - oz
        best = np.inf
        t = _ray_box(ox, oy, oz, dx, dy, dz, box[0], 1.0)
        if t == np.inf:
            continue
        stack[0] = 0
        entry[0] = t
        top = 1
        while top > 0:
            top -= 1
            if entry[top] > best:
                continue
            i = stack[top]
            c0 = node[i, 0]
            if c0 < 0:
                for k in range(node[i, 1], node[i, 1] + node[i, 2]):
                    s = _ray_triangle(ox, oy, oz, dx, dy, dz, flat, 9 * k)
                    if s < best:
                        best = s
                continue
            hi = min(best, 1.0)
            t0 = _ray_box(ox, oy, oz, dx, dy, dz, box[c0], hi)
            t1 = _ray_box(ox, oy, oz, dx, dy, dz, box[c0 + 1], hi)
            if t0 <= t1:
                near, far, tn, tf = c0, c0 + 1, t0, t1
            else:
                near, far, tn, tf = c0 + 1, c0, t1, t0
            if tf != np.inf:
                stack[top] = far
                entry[top] = tf
                top += 1
            if tn != np.inf:
                stack[top] = near
                entry[top] = tn
                top += 1
        if best <= 1.0:
            out[r] = best
    return out
