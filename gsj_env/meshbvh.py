"""Capsule clearance against dense triangle meshes: a tree of oriented boxes over the triangles, in numba.

Bullet's closest-point query against one concave triangle mesh tests every triangle whose box meets the
capsule's axis-aligned box widened by the query margin, so its cost grows linearly with the triangle
density (benchmarks/README.md). Here the clearance of a link against a user's mesh (the paper's Eq. 12-16
with the walls given as triangles: the signed distance from the link's capsule to the walls) is computed
without pybullet:

* **the tree** (:func:`build_bvh`): the triangles are split recursively at the median of their centroids
  along the longest axis of the centroids' box, down to leaves of at most ``LEAF_TRIANGLES`` triangles;
  every node keeps an oriented box holding its triangles (:func:`_fit_box`: along their mean normal and
  their principal axes in the plane normal to it), so that a node of a gently curved wall is a box about
  as thin as the wall's sag across it, not an axis-aligned box as deep as the node is wide;
* **the query** (:func:`bvh_clearance`): depth first, nearer child first, with the best clearance so far
  as the bound (the query margin to begin with). A node's bound (:func:`node_bound`) is the exact
  distance from the capsule's axis segment to its box (:func:`segment_box_distance`) less the capsule's
  radius: no triangle of the node is nearer. A node whose bound is within ``tol`` of the best is
  skipped; each triangle of a leaf that is reached is measured exactly
  (:func:`segment_triangle_distance`). The answer is the least of the best found and the bounds of the
  skipped nodes.

So the answer c satisfies exact - tol <= c <= exact, where exact is the least over all triangles of (the
axis segment's distance to the triangle) - radius, capped at the margin: never above the true
clearance (conservative), and equal to it when no node was skipped below the best. The tolerance is
what keeps the cost bounded where many triangles are about equally near (a link along a tube: its
whole wall within the link's length is at nearly the same distance): only nodes whose box is thicker
than ``tol`` are opened there, and how many those are depends on the wall's curvature, not on how finely
it is triangulated. Where the capsule overlaps the mesh the clearance is negative, down to -radius when
the axis crosses a triangle (pybullet's penetration depth is a different number there; both are <= 0, a
collision either way).

Rays through the same tree: gsj_env.meshrays. Every kernel is compiled with ``cache=True`` (once per
machine, then loaded from ``__pycache__``; docs/env.md gives the first-call cost).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["LEAF_TRIANGLES", "MESH_TOL", "MeshBVH", "build_bvh", "bvh_clearance", "segment_box_distance", "node_bound",
           "segment_triangle_distance", "point_triangle_distance", "segment_segment_distance", "merge_meshes"]

#: triangles per leaf of the tree at most
LEAF_TRIANGLES = 4
#: the Sim's clearance against meshes is within MESH_TOL below the exact value, never above it
MESH_TOL = 5e-4

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@dataclass(frozen=True)
class MeshBVH:
    """A triangle mesh as a tree of oriented boxes (:func:`build_bvh`).

    tri : (T, 9) float, the triangles in tree order (x, y, z of their three vertices).
    order : (T,) int, the index of each of them in the mesh's faces.
    box : (N, 15) float, each node's oriented box: its axes e0, e1, e2 (orthonormal), then lo (3,) and
    hi (3,), lo_k <= e_k . x <= hi_k for every vertex x of its triangles; node 0 is the root.
    node : (N, 3) int, each node's first child (the second is next to it; -1 for a leaf), first triangle
    and number of triangles (into ``tri``).
    """

    tri: np.ndarray
    order: np.ndarray
    box: np.ndarray
    node: np.ndarray

    def __len__(self) -> int:
        return len(self.tri)


# ---------------------------------------------------------------------------------------------- build
@njit(**_JIT)
def _select(idx, key, lo, hi, k):
    """Reorder idx[lo:hi + 1] so that idx[k] holds the element of rank k by key (Wirth's selection)."""
    while lo < hi:
        x = key[idx[k]]
        i, j = lo, hi
        while i <= j:
            while key[idx[i]] < x:
                i += 1
            while x < key[idx[j]]:
                j -= 1
            if i <= j:
                t = idx[i]
                idx[i] = idx[j]
                idx[j] = t
                i += 1
                j -= 1
        if j < k:
            lo = i
        if k < i:
            hi = j


@njit(**_JIT)
def _fit_box(tri, s0, m, out):
    """The oriented box of the triangles tri[s0:s0 + m] into ``out`` (15,): its axes e0 (the triangles'
    area-weighted normal, each turned to the first one's side), e1, e2 (the principal axes of the
    vertices in the plane normal to e0), then lo (3,), hi (3,): lo_k <= e_k . x <= hi_k for every vertex x
    (so for every point of the triangles), widened by 1e-12 relative against rounding."""
    nx = ny = nz = 0.0
    rx = ry = rz = 0.0
    for q in range(s0, s0 + m):
        ux, uy, uz = tri[q, 3] - tri[q, 0], tri[q, 4] - tri[q, 1], tri[q, 5] - tri[q, 2]
        wx, wy, wz = tri[q, 6] - tri[q, 0], tri[q, 7] - tri[q, 1], tri[q, 8] - tri[q, 2]
        cx, cy, cz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
        if q == s0:
            rx, ry, rz = cx, cy, cz
        if cx * rx + cy * ry + cz * rz < 0.0:
            cx, cy, cz = -cx, -cy, -cz
        nx += cx
        ny += cy
        nz += cz
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    if norm > 0.0:
        nx, ny, nz = nx / norm, ny / norm, nz / norm
    else:
        nx, ny, nz = 0.0, 0.0, 1.0
    # a tangent basis (t1, t2) of the plane normal to e0
    if abs(nx) < 0.9:
        ax, ay, az = 1.0, 0.0, 0.0
    else:
        ax, ay, az = 0.0, 1.0, 0.0
    h = ax * nx + ay * ny + az * nz
    t1x, t1y, t1z = ax - h * nx, ay - h * ny, az - h * nz
    h = np.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x, t1y, t1z = t1x / h, t1y / h, t1z / h
    t2x, t2y, t2z = ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x
    su = sv = suu = svv = suv = 0.0
    for q in range(s0, s0 + m):
        for v in range(3):
            x, y, z = tri[q, 3 * v], tri[q, 3 * v + 1], tri[q, 3 * v + 2]
            u = t1x * x + t1y * y + t1z * z
            w = t2x * x + t2y * y + t2z * z
            su += u
            sv += w
            suu += u * u
            svv += w * w
            suv += u * w
    k = 3.0 * m
    cuu, cvv, cuv = suu / k - (su / k) ** 2, svv / k - (sv / k) ** 2, suv / k - (su / k) * (sv / k)
    th = 0.5 * np.arctan2(2.0 * cuv, cuu - cvv)
    c, s = np.cos(th), np.sin(th)
    e1x, e1y, e1z = c * t1x + s * t2x, c * t1y + s * t2y, c * t1z + s * t2z
    e2x, e2y, e2z = ny * e1z - nz * e1y, nz * e1x - nx * e1z, nx * e1y - ny * e1x
    out[0], out[1], out[2] = nx, ny, nz
    out[3], out[4], out[5] = e1x, e1y, e1z
    out[6], out[7], out[8] = e2x, e2y, e2z
    for a in range(3):
        out[9 + a] = np.inf
        out[12 + a] = -np.inf
    for q in range(s0, s0 + m):
        for v in range(3):
            x, y, z = tri[q, 3 * v], tri[q, 3 * v + 1], tri[q, 3 * v + 2]
            for a in range(3):
                g = out[3 * a] * x + out[3 * a + 1] * y + out[3 * a + 2] * z
                out[9 + a] = min(out[9 + a], g)
                out[12 + a] = max(out[12 + a], g)
    for a in range(3):                             # outward by far more than the projections' rounding
        out[9 + a] -= 1e-12 * (1.0 + abs(out[9 + a]))
        out[12 + a] += 1e-12 * (1.0 + abs(out[12 + a]))


@njit(**_JIT)
def _build(tv, leaf):
    T = tv.shape[0]
    cen = np.empty((T, 3))
    for t in range(T):
        for k in range(3):
            cen[t, k] = (tv[t, k] + tv[t, 3 + k] + tv[t, 6 + k]) / 3.0
    idx = np.arange(T)
    cap = 4 * (T // leaf + 1) + 1                  # leaves hold > leaf / 2 triangles: < 2 T / leaf + 1 leaves
    node = np.full((cap, 3), -1, np.int64)
    key = np.empty(T)
    node[0, 1], node[0, 2] = 0, T
    n_nodes = 1
    stack = np.empty(128, np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        i = stack[top]
        s, m = node[i, 1], node[i, 2]
        if m <= leaf:
            continue
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for q in range(s, s + m):
            for k in range(3):
                c = cen[idx[q], k]
                lo[k] = min(lo[k], c)
                hi[k] = max(hi[k], c)
        axis = 0
        for k in range(1, 3):
            if hi[k] - lo[k] > hi[axis] - lo[axis]:
                axis = k
        for q in range(s, s + m):
            key[idx[q]] = cen[idx[q], axis]
        half = m // 2
        _select(idx, key, s, s + m - 1, s + half)
        c0 = n_nodes
        n_nodes += 2
        node[i, 0] = c0
        node[c0, 1], node[c0, 2] = s, half
        node[c0 + 1, 1], node[c0 + 1, 2] = s + half, m - half
        stack[top] = c0 + 1
        stack[top + 1] = c0
        top += 2
    node = node[:n_nodes].copy()
    tri = tv[idx]
    box = np.empty((n_nodes, 15))
    for i in range(n_nodes):
        _fit_box(tri, node[i, 1], node[i, 2], box[i])
    return tri, idx, box, node


def build_bvh(verts, faces, leaf: int = LEAF_TRIANGLES) -> MeshBVH:
    """The bounding-box tree of a triangle mesh (module doc).

    Parameters
    ----------
    verts : array_like
        (V, 3) finite.
    faces : array_like
        (F, 3) int, F >= 1, indices into ``verts``.
    leaf : int
        Triangles per leaf at most (>= 1).

    Returns
    -------
    MeshBVH
        Deterministic in its inputs.
    """
    v = np.asarray(verts, float)
    f = np.asarray(faces, np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"verts: expected a (V, 3) array of finite coordinates, got shape {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise ValueError(f"faces: expected a (F, 3) int array with F >= 1, got shape {f.shape}")
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError(f"faces: expected indices in [0, {len(v) - 1}]")
    if not (isinstance(leaf, (int, np.integer)) and leaf >= 1):
        raise ValueError(f"leaf: expected an int >= 1, got {leaf!r}")
    tv = np.ascontiguousarray(v[f].reshape(-1, 9))
    tri, order, box, node = _build(tv, int(leaf))
    return MeshBVH(tri, order, box, node)


def merge_meshes(meshes) -> tuple:
    """Several triangle meshes as one (vertices stacked, faces renumbered).

    Parameters
    ----------
    meshes : sequence of (vertices (V, 3), faces (F, 3))

    Returns
    -------
    tuple of numpy.ndarray
        Vertices (sum V, 3), faces (sum F, 3).
    """
    vs, fs, base = [], [], 0
    for v, f in meshes:
        v = np.asarray(v, float)
        vs.append(v)
        fs.append(np.asarray(f, np.int64) + base)
        base += len(v)
    return np.concatenate(vs), np.concatenate(fs)


# ---------------------------------------------------------------------------------------------- distances
@njit(**_JIT)
def segment_box_distance(a0, a1, a2, d0, d1, d2, box):
    """Exact distance from the segment a + t d (t in [0, 1]) to the axis-aligned box ``box`` (6,)
    (lo, hi; 0 when they meet).

    The squared distance is a convex piecewise quadratic in t, with breaks where a coordinate of the
    segment enters or leaves the box's slab; each piece is minimised in closed form and the residuals
    are summed at the minimiser (no cancellation).

    Parameters
    ----------
    a0, a1, a2 : float
        The segment's start a.
    d0, d1, d2 : float
        Its direction d (the end is a + d).
    box : numpy.ndarray
        (6,) lo (3,), hi (3,).

    Returns
    -------
    float
    """
    a = (a0, a1, a2)
    d = (d0, d1, d2)
    ts = np.empty(8)
    ts[0] = 0.0
    n = 1
    for k in range(3):
        if d[k] != 0.0:
            for bound in (box[k], box[3 + k]):
                t = (bound - a[k]) / d[k]
                if 0.0 < t < 1.0:
                    ts[n] = t
                    n += 1
    ts[n] = 1.0
    n += 1
    for i in range(1, n):                          # insertion sort of <= 8 breaks
        x = ts[i]
        j = i - 1
        while j >= 0 and ts[j] > x:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = x
    best = np.inf
    for p in range(n - 1):
        t0, t1 = ts[p], ts[p + 1]
        tm = 0.5 * (t0 + t1)
        A = 0.0
        B = 0.0
        C = 0.0
        for k in range(3):
            x = a[k] + tm * d[k]
            if x < box[k]:
                c = box[k] - a[k]
            elif x > box[3 + k]:
                c = box[3 + k] - a[k]
            else:
                continue
            A += d[k] * d[k]
            B -= 2.0 * c * d[k]
            C += c * c
        t = t0
        if A > 0.0:
            t = min(max(-B / (2.0 * A), t0), t1)
        g = 0.0                                    # the residuals at t, summed (no cancellation in A t^2 + B t + C)
        for k in range(3):
            x = a[k] + tm * d[k]
            if x < box[k]:
                e = box[k] - (a[k] + t * d[k])
            elif x > box[3 + k]:
                e = (a[k] + t * d[k]) - box[3 + k]
            else:
                continue
            g += e * e
        if g < best:
            best = g
        if n == 2:
            break
    return np.sqrt(max(best, 0.0))


@njit(**_JIT)
def node_bound(px, py, pz, dx, dy, dz, box, radius, skip):
    """A lower bound of the distance from the capsule (axis p + t d, t in [0, 1], ``radius``) to the
    triangles of a node: the axis's exact distance to the node's oriented box (which holds every
    triangle), minus ``radius``; only its distance to the box's slab along e0 (cheaper, never larger)
    when that is at least ``skip`` already.

    Parameters
    ----------
    px, py, pz, dx, dy, dz : float
        The axis's start p and direction d.
    box : numpy.ndarray
        (15,) a :class:`MeshBVH` node's box.
    radius : float
    skip : float
        The bound above which the node will be skipped anyway.

    Returns
    -------
    float
    """
    s0 = box[0] * px + box[1] * py + box[2] * pz
    e = box[0] * dx + box[1] * dy + box[2] * dz
    s1 = s0 + e
    g = max(box[9] - max(s0, s1), min(s0, s1) - box[12], 0.0) - radius
    if g >= skip:
        return g
    u0 = box[3] * px + box[4] * py + box[5] * pz
    u = box[3] * dx + box[4] * dy + box[5] * dz
    w0 = box[6] * px + box[7] * py + box[8] * pz
    w = box[6] * dx + box[7] * dy + box[8] * dz
    return segment_box_distance(s0, u0, w0, e, u, w, box[9:15]) - radius


@njit(**_JIT)
def point_triangle_distance(p, t, o):
    """Squared distance from the point p (3,) to the triangle t[o:o + 9] (its three vertices), by the
    Voronoi regions of its vertices, edges and face (Ericson, Real-Time Collision Detection, 5.1.5).

    Parameters
    ----------
    p : numpy.ndarray
        (3,).
    t : numpy.ndarray
        Flat float array holding the triangle's vertices at t[o:o + 9].
    o : int

    Returns
    -------
    float
    """
    ax, ay, az = t[o], t[o + 1], t[o + 2]
    abx, aby, abz = t[o + 3] - ax, t[o + 4] - ay, t[o + 5] - az
    acx, acy, acz = t[o + 6] - ax, t[o + 7] - ay, t[o + 8] - az
    apx, apy, apz = p[0] - ax, p[1] - ay, p[2] - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        qx, qy, qz = ax, ay, az
    else:
        bpx, bpy, bpz = p[0] - t[o + 3], p[1] - t[o + 4], p[2] - t[o + 5]
        d3 = abx * bpx + aby * bpy + abz * bpz
        d4 = acx * bpx + acy * bpy + acz * bpz
        cpx, cpy, cpz = p[0] - t[o + 6], p[1] - t[o + 7], p[2] - t[o + 8]
        d5 = abx * cpx + aby * cpy + abz * cpz
        d6 = acx * cpx + acy * cpy + acz * cpz
        vc = d1 * d4 - d3 * d2
        vb = d5 * d2 - d1 * d6
        va = d3 * d6 - d5 * d4
        if d3 >= 0.0 and d4 <= d3:
            qx, qy, qz = t[o + 3], t[o + 4], t[o + 5]
        elif d6 >= 0.0 and d5 <= d6:
            qx, qy, qz = t[o + 6], t[o + 7], t[o + 8]
        elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
            v = d1 / (d1 - d3)
            qx, qy, qz = ax + v * abx, ay + v * aby, az + v * abz
        elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
            w = d2 / (d2 - d6)
            qx, qy, qz = ax + w * acx, ay + w * acy, az + w * acz
        elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
            w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
            qx = t[o + 3] + w * (t[o + 6] - t[o + 3])
            qy = t[o + 4] + w * (t[o + 7] - t[o + 4])
            qz = t[o + 5] + w * (t[o + 8] - t[o + 5])
        else:
            den = 1.0 / (va + vb + vc)
            v = vb * den
            w = vc * den
            qx = ax + abx * v + acx * w
            qy = ay + aby * v + acy * w
            qz = az + abz * v + acz * w
    ex, ey, ez = p[0] - qx, p[1] - qy, p[2] - qz
    return ex * ex + ey * ey + ez * ez


@njit(**_JIT)
def _seg_seg(p1x, p1y, p1z, d1x, d1y, d1z, p2x, p2y, p2z, d2x, d2y, d2z):
    """Squared distance between the segments p1 + s d1 and p2 + t d2 (s, t in [0, 1]): Ericson's
    closest points of two segments (Real-Time Collision Detection 5.1.9), parallel and degenerate
    segments included."""
    rx, ry, rz = p1x - p2x, p1y - p2y, p1z - p2z
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    eps = 1e-300
    if a <= eps and e <= eps:
        s = 0.0
        t = 0.0
    elif a <= eps:
        s = 0.0
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= eps:
            t = 0.0
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            den = a * e - b * b
            s = min(max((b * f - c * e) / den, 0.0), 1.0) if den > 1e-14 * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    x = rx + s * d1x - t * d2x
    y = ry + s * d1y - t * d2y
    z = rz + s * d1z - t * d2z
    return x * x + y * y + z * z


@njit(**_JIT)
def segment_segment_distance(p1, q1, p2, q2):
    """Squared distance between the segments p1 q1 and p2 q2 (Ericson 5.1.9, parallel and degenerate
    segments included).

    Parameters
    ----------
    p1, q1, p2, q2 : numpy.ndarray
        (3,) each.

    Returns
    -------
    float
    """
    return _seg_seg(p1[0], p1[1], p1[2], q1[0] - p1[0], q1[1] - p1[1], q1[2] - p1[2],
                    p2[0], p2[1], p2[2], q2[0] - p2[0], q2[1] - p2[1], q2[2] - p2[2])


@njit(**_JIT)
def _crosses(p, q, t, o):
    """Whether the segment p q meets the triangle t[o:o + 9] at a point not parallel to it (Moller and
    Trumbore's test with the segment's parameter in [0, 1]); a segment in the triangle's plane is left
    to the edge and end distances, which are 0 then."""
    ax, ay, az = t[o], t[o + 1], t[o + 2]
    e1x, e1y, e1z = t[o + 3] - ax, t[o + 4] - ay, t[o + 5] - az
    e2x, e2y, e2z = t[o + 6] - ax, t[o + 7] - ay, t[o + 8] - az
    dx, dy, dz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    hx, hy, hz = dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x
    det = e1x * hx + e1y * hy + e1z * hz
    if det == 0.0:
        return False
    inv = 1.0 / det
    sx, sy, sz = p[0] - ax, p[1] - ay, p[2] - az
    u = (sx * hx + sy * hy + sz * hz) * inv
    if u < 0.0 or u > 1.0:
        return False
    qx, qy, qz = sy * e1z - sz * e1y, sz * e1x - sx * e1z, sx * e1y - sy * e1x
    v = (dx * qx + dy * qy + dz * qz) * inv
    if v < 0.0 or u + v > 1.0:
        return False
    s = (e2x * qx + e2y * qy + e2z * qz) * inv
    return 0.0 <= s <= 1.0


@njit(**_JIT)
def segment_triangle_distance(p, q, t, o):
    """Squared distance from the segment p q (3,) each to the triangle t[o:o + 9]: 0 when it crosses the
    triangle, else the least of its ends' distances to the triangle and its distances to the three edges
    (two disjoint convex sets: the closest pair has a point on an end of the segment or on an edge of
    the triangle, or the segment is parallel to the triangle and then both are).

    Parameters
    ----------
    p, q : numpy.ndarray
        (3,) the segment's ends.
    t : numpy.ndarray
        Flat float array holding the triangle's vertices at t[o:o + 9].
    o : int

    Returns
    -------
    float
    """
    if _crosses(p, q, t, o):
        return 0.0
    best = min(point_triangle_distance(p, t, o), point_triangle_distance(q, t, o))
    px, py, pz = p[0], p[1], p[2]
    dx, dy, dz = q[0] - px, q[1] - py, q[2] - pz
    for e in range(3):
        i = o + 3 * e
        j = o + 3 * ((e + 1) % 3)
        best = min(best, _seg_seg(px, py, pz, dx, dy, dz, t[i], t[i + 1], t[i + 2],
                                  t[j] - t[i], t[j + 1] - t[i + 1], t[j + 2] - t[i + 2]))
    return best


@njit(**_JIT)
def bvh_clearance(tri, box, node, px, py, pz, qx, qy, qz, radius, cap, tol):
    """The least over the mesh's triangles of (distance from the segment p q to the triangle) - ``radius``,
    or ``cap`` when that is larger, to within ``tol`` below and never above it (module doc: branch and
    bound over the tree).

    A node is skipped once its bound is within ``tol`` of the best so far; the answer is the least of the
    best found and the bounds of the nodes skipped, so it is at most the exact value (each skipped node's
    triangles are at least its bound away) and at least the exact value - ``tol``; it is the exact value
    when no node was skipped below the best.

    Parameters
    ----------
    tri, box, node : numpy.ndarray
        A :class:`MeshBVH`'s arrays.
    px, py, pz, qx, qy, qz : float
        The capsule's axis ends p and q.
    radius : float
        The capsule's radius.
    cap : float
        The query margin.
    tol : float
        >= 0.

    Returns
    -------
    float
    """
    best = cap
    low = np.inf                                   # the least bound of a node skipped within tol of the best
    flat = tri.reshape(-1)
    p = np.array((px, py, pz))
    q = np.array((qx, qy, qz))
    d0, d1, d2 = qx - px, qy - py, qz - pz
    stack = np.empty(256, np.int64)
    bound = np.empty(256)
    stack[0] = 0
    bound[0] = node_bound(px, py, pz, d0, d1, d2, box[0], radius, best - tol)
    top = 1
    while top > 0:
        top -= 1
        b = bound[top]
        if b >= best - tol:
            low = min(low, b)
            continue
        i = stack[top]
        c0 = node[i, 0]
        if c0 < 0:
            for k in range(node[i, 1], node[i, 1] + node[i, 2]):
                g = np.sqrt(segment_triangle_distance(p, q, flat, 9 * k)) - radius
                if g < best:
                    best = g
            continue
        b0 = node_bound(px, py, pz, d0, d1, d2, box[c0], radius, best - tol)
        b1 = node_bound(px, py, pz, d0, d1, d2, box[c0 + 1], radius, best - tol)
        if b0 <= b1:                               # the nearer child on top (visited first)
            near, far, bn, bf = c0, c0 + 1, b0, b1
        else:
            near, far, bn, bf = c0 + 1, c0, b1, b0
        if bf < best - tol:
            stack[top] = far
            bound[top] = bf
            top += 1
        else:
            low = min(low, bf)
        if bn < best - tol:
            stack[top] = near
            bound[top] = bn
            top += 1
        else:
            low = min(low, bn)
    return min(best, low)

