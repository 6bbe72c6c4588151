"""Dense user meshes split into spatially local leaves, for exact clearance queries with branch and bound.

Bullet's closest-point query against one concave triangle mesh tests every triangle whose box meets the
capsule's axis-aligned box widened by the query margin, so its cost grows linearly with the triangle
density (benchmarks/README.md). Here the mesh is cut into leaves of at most ``LEAF_TRIANGLES`` triangles
(a k-d split of the triangle centroids at the median of the longest axis), each its own exact concave
mesh in pybullet, with a bounding ball (the centre of its vertices' box, the farthest vertex from it) and
a bounding slab.
A query (gsj_env.sim.Sim.segment_clearance) then:

1. bounds every leaf from below by the larger of the distances from the capsule's axis segment to the
   leaf's ball and to its slab (two parallel planes along its least principal axis), minus the capsule's
   radius (a leaf's triangles lie in both convex sets, so the bound never exceeds the leaf's true
   distance);
2. visits the leaves in increasing order of that bound, asking pybullet for the exact distance with the
   best distance so far as the margin, and stops at the first leaf whose bound is at least the best.

Every triangle is in exactly one leaf and the distance to a union is the least of the distances, so the
answer is the whole mesh's (exact below the margin, the margin above it); only the leaves near the
closest point are ever queried, with a margin that has shrunk to about the answer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LEAF_TRIANGLES", "Leaves", "split_leaves", "segment_ball_bounds", "segment_leaf_bounds"]

#: triangles per leaf at most
LEAF_TRIANGLES = 32


@dataclass(frozen=True)
class Leaves:
    """A mesh cut into leaves.

    faces : list of (F_k, 3) int arrays, the triangles of each leaf (into the mesh's vertices).
    centre : (K, 3) ball centres; radius : (K,) ball radii (every vertex of leaf k within radius[k]).
    normal : (K, 3) unit normals of each leaf's slab; lo, hi : (K,) the slab, lo <= normal . x <= hi for
    every vertex x of the leaf (the normal is the vertices' least principal axis: thin slabs on walls).
    """

    faces: list
    centre: np.ndarray
    radius: np.ndarray
    normal: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    def __len__(self) -> int:
        return len(self.faces)


def split_leaves(verts, faces, leaf: int = LEAF_TRIANGLES) -> Leaves:
    """Cut a triangle mesh into leaves of at most ``leaf`` triangles (module doc).

    Parameters
    ----------
    verts : array_like
        (V, 3).
    faces : array_like
        (F, 3) int.
    leaf : int
        Triangles per leaf at most (>= 1).

    Returns
    -------
    Leaves
        Deterministic in its inputs.
    """
    v = np.asarray(verts, float)
    f = np.asarray(faces, np.int64)
    cen = v[f].mean(axis=1)
    stack = [np.arange(len(f))]
    out = []
    while stack:
        idx = stack.pop()
        if len(idx) <= leaf:
            out.append(idx)
            continue
        c = cen[idx]
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        half = len(idx) // 2
        part = np.argpartition(c[:, axis], half)
        stack.append(idx[part[half:]])
        stack.append(idx[part[:half]])
    leaf_faces = [f[i] for i in out]
    K = len(out)
    centre, radius, normal = np.empty((K, 3)), np.empty(K), np.empty((K, 3))
    lo, hi = np.empty(K), np.empty(K)
    for k, lf in enumerate(leaf_faces):
        p = v[np.unique(lf)]
        centre[k] = 0.5 * (p.min(axis=0) + p.max(axis=0))
        radius[k] = np.sqrt(((p - centre[k]) ** 2).sum(axis=1).max())
        q = p - p.mean(axis=0)
        normal[k] = np.linalg.eigh(q.T @ q)[1][:, 0]
        h = p @ normal[k]
        lo[k], hi[k] = h.min(), h.max()
    return Leaves(leaf_faces, centre, radius, normal, lo, hi)


def segment_ball_bounds(a, b, centre, radius, capsule_radius: float) -> np.ndarray:
    """Lower bounds of the distance from the capsule (axis a -> b, ``capsule_radius``) to each ball's content.

    Parameters
    ----------
    a, b : array_like
        (3,) the capsule's axis ends.
    centre : numpy.ndarray
        (K, 3) ball centres.
    radius : numpy.ndarray
        (K,) ball radii.
    capsule_radius : float

    Returns
    -------
    numpy.ndarray
        (K,) |closest point of the segment to the centre - centre| - radius - capsule_radius.
    """
    a = np.asarray(a, float)
    d = np.asarray(b, float) - a
    dd = float(d @ d)
    w = centre - a
    t = np.clip((w @ d) / dd, 0.0, 1.0) if dd > 0 else np.zeros(len(centre))
    gap = w - t[:, None] * d[None, :]
    return np.sqrt(np.einsum("ij,ij->i", gap, gap)) - radius - capsule_radius


def segment_leaf_bounds(a, b, leaves: Leaves, capsule_radius: float) -> np.ndarray:
    """Lower bounds of the distance from the capsule (axis a -> b) to each leaf's triangles: the larger of
    the ball bound (:func:`segment_ball_bounds`) and the slab bound (the segment's distance to the slab
    lo <= normal . x <= hi, which holds every triangle of the leaf: a slab is convex and contains the
    vertices), minus ``capsule_radius``.

    Parameters
    ----------
    a, b : array_like
        (3,).
    leaves : Leaves
    capsule_radius : float

    Returns
    -------
    numpy.ndarray
        (K,).
    """
    ball = segment_ball_bounds(a, b, leaves.centre, leaves.radius, capsule_radius)
    s0 = leaves.normal @ np.asarray(a, float)
    s1 = leaves.normal @ np.asarray(b, float)
    smin, smax = np.minimum(s0, s1), np.maximum(s0, s1)
    slab = np.maximum(np.maximum(smin - leaves.hi, leaves.lo - smax), 0.0) - capsule_radius
    return np.maximum(ball, slab)
