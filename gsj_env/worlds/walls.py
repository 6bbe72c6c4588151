"""Where a point lies among a user mesh's walls: inside a closed part, on a wall, or outside every wall.

The test is independent of how the walls are triangulated:

* vertices are welded (equal coordinates to 1e-9 of the mesh's size are one vertex), so that a file
  that repeats vertices per face (STL) has the same topology as one that shares them;
* the parts are the connected components of the welded mesh (faces sharing a vertex);
* a part is *closed* when every one of its edges is shared by an even number of its faces (its boundary
  mod 2 is empty: a watertight surface, possibly non-manifold). Only closed parts have an inside; an open
  part (a single quad, a tube without caps) never contains a point;
* a point lies inside a closed part iff a ray from it crosses that part an odd number of times. The ray's
  direction is drawn from a fixed seed and drawn again while the ray passes within a tolerance of an
  edge or a vertex of the mesh, or runs along a face: a crossing is then always an interior point of
  exactly one triangle, so no crossing is counted twice (or missed) on a shared edge, whatever the
  triangulation; the parity of a generic ray with a closed surface is its winding number mod 2, a
  property of the surface, not of its faces;
* a point within ``tol`` of a triangle (exact point-triangle distance) is *on a wall*.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MeshParts", "mesh_parts", "point_triangle_distance", "ray_parity", "locate_point",
           "INSIDE", "ON_WALL", "OUTSIDE"]

INSIDE = "inside a closed part"
ON_WALL = "on a wall"
OUTSIDE = "outside every wall"


@dataclass(frozen=True)
class MeshParts:
    """A welded mesh split into connected parts.

    verts : (V, 3) welded vertices.
    faces : (F, 3) int, into ``verts``.
    part : (F,) int, the part of each face (0..n_parts-1).
    closed : (n_parts,) bool, every edge of the part shared by an even number of its faces.
    """

    verts: np.ndarray
    faces: np.ndarray
    part: np.ndarray
    closed: np.ndarray

    @property
    def n_parts(self) -> int:
        """The number of connected parts."""
        return int(self.closed.shape[0])


def _weld(verts, faces):
    v = np.asarray(verts, float)
    f = np.asarray(faces, np.int64)
    scale = float(np.abs(v).max()) if v.size else 1.0
    q = np.round(v / (max(scale, 1e-300) * 1e-9)).astype(np.int64)
    _, first, inverse = np.unique(q, axis=0, return_index=True, return_inverse=True)
    return v[first], inverse.reshape(-1)[f]


def _components(n_verts, faces):
    """Connected components of the vertex graph (hooking and pointer jumping, all numpy)."""
    label = np.arange(n_verts, dtype=np.int64)
    u = np.concatenate([faces[:, 0], faces[:, 1]])
    w = np.concatenate([faces[:, 1], faces[:, 2]])
    while True:
        lu, lw = label[u], label[w]
        differ = lu != lw
        if not differ.any():
            break
        lo, hi = np.minimum(lu[differ], lw[differ]), np.maximum(lu[differ], lw[differ])
        np.minimum.at(label, hi, lo)
        while True:
            nxt = label[label]
            if np.array_equal(nxt, label):
                break
            label = nxt
    _, comp = np.unique(label[faces[:, 0]], return_inverse=True)
    return comp.reshape(-1)


def mesh_parts(verts, faces) -> MeshParts:
    """Weld a triangle mesh, split it into connected parts and find the closed ones (module doc).

    Parameters
    ----------
    verts : array_like
        (V, 3) float.
    faces : array_like
        (F, 3) int, non-degenerate triangles.

    Returns
    -------
    MeshParts
    """
    v, f = _weld(verts, faces)
    part = _components(len(v), f)
    n_parts = int(part.max()) + 1 if part.size else 0
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    edge_part = np.tile(part, 3)
    _, inv, counts = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    odd = (counts % 2 == 1)[inv.reshape(-1)]
    open_part = np.zeros(n_parts, bool)
    open_part[edge_part[odd]] = True
    return MeshParts(v, f, part, ~open_part)


def point_triangle_distance(point, verts, faces) -> np.ndarray:
    """The exact distance from a point to each triangle (closest point in the face, on an edge or a vertex).

    Parameters
    ----------
    point : array_like
        (3,).
    verts : numpy.ndarray
        (V, 3).
    faces : numpy.ndarray
        (F, 3) int.

    Returns
    -------
    numpy.ndarray
        (F,) distances.
    """
    p = np.asarray(point, float)
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    n = np.cross(b - a, c - a)
    nn = np.einsum("ij,ij->i", n, n)
    h = np.einsum("ij,ij->i", p - a, n) / nn                     # signed height / |n|^2
    q = p - h[:, None] * n                                      # projection on the plane
    inside = np.ones(len(faces), bool)
    for x, y in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(y - x, q - x), n) >= 0
    d = np.where(inside, np.abs(h) * np.sqrt(nn), np.inf)
    for x, y in ((a, b), (b, c), (c, a)):
        e = y - x
        t = np.clip(np.einsum("ij,ij->i", p - x, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(p - (x + t[:, None] * e), axis=1))
    return d


def ray_parity(point, parts: MeshParts, seed: int = 0, tries: int = 32) -> np.ndarray:
    """Per part, whether a generic ray from ``point`` crosses it an odd number of times (module doc).

    Parameters
    ----------
    point : array_like
        (3,), not on a wall (:func:`locate_point` checks that first).
    parts : MeshParts
    seed : int
        Seed of the ray directions (deterministic).
    tries : int
        Directions drawn at most before giving up.

    Returns
    -------
    numpy.ndarray
        (n_parts,) bool.

    Raises
    ------
    RuntimeError
        When every one of ``tries`` directions passes an edge or runs along a face (not seen for a point
        off the walls).
    """
    p = np.asarray(point, float)
    v, f = parts.verts, parts.faces
    v0 = v[f[:, 0]]
    e1 = v[f[:, 1]] - v0
    e2 = v[f[:, 2]] - v0
    s = p - v0
    q = np.cross(s, e1)
    normal = np.linalg.norm(np.cross(e1, e2), axis=1)
    plane = np.abs(np.einsum("ij,ij->i", s, np.cross(e1, e2)))      # |n| times the point's height
    size = float(np.ptp(v, axis=0).max()) or 1.0
    eps = 1e-9
    rng = np.random.default_rng(seed)
    for _ in range(tries):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        flat = np.abs(det) <= 1e-12 * scale                     # the ray runs parallel to the face
        inv = np.where(flat, 0.0, 1.0 / np.where(flat, 1.0, det))
        u = np.einsum("ij,ij->i", s, pv) * inv
        w = (q @ d) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        ahead = t > 0
        near = ahead & ~flat & (u > -eps) & (w > -eps) & (u + w < 1 + eps)
        edge = near & ((u < eps) | (w < eps) | (u + w > 1 - eps))
        # a face nearly along the ray that the ray might graze: redraw too
        graze = flat & (plane <= 1e-9 * size * normal)
        if edge.any() or graze.any():
            continue
        hits = np.bincount(parts.part[near], minlength=parts.n_parts)
        return hits % 2 == 1
    raise RuntimeError(f"ray_parity: {tries} ray directions all passed an edge of the mesh")


def locate_point(point, parts: MeshParts, tol: float = 1e-6) -> tuple:
    """Where ``point`` lies: inside a closed part, on a wall (within ``tol``), or outside every wall.

    Parameters
    ----------
    point : array_like
        (3,).
    parts : MeshParts
        From :func:`mesh_parts`.
    tol : float
        Distance to a triangle at or below which the point is on a wall.

    Returns
    -------
    tuple
        (where, inside) with ``where`` one of INSIDE, ON_WALL, OUTSIDE and ``inside`` the (n_parts,) bool
        mask of the closed parts containing the point (all False unless INSIDE).
    """
    none = np.zeros(parts.n_parts, bool)
    if point_triangle_distance(point, parts.verts, parts.faces).min() <= tol:
        return ON_WALL, none
    inside = ray_parity(point, parts) & parts.closed
    return (INSIDE if inside.any() else OUTSIDE), inside
