"""User worlds: a static mesh or a URDF of a narrow space, in the arm's base frame, plus a target.

The mesh is used as a concave triangle mesh (exact, slower than the box worlds: see gsj_env.sim). The
checks on loading (each a ValueError naming the argument):

* the file: exists, is a mesh (.obj here; .stl, .ply, .glb, .gltf through gsj_env.worlds.meshio) or a
  .urdf, parses, has at least one triangle (.obj faces may be polygons, which are fanned; ``v/vt/vn``
  and negative indices are accepted), finite coordinates, indices in range;
* the target: a 4x4 homogeneous transform with an orthonormal rotation (det +1);
* out of reach, only by a proof: the last joint O_{n-1} = p_n - l_n a_n (Eq. 4) farther from the base
  than the other links can reach, or a_n turned from the base's z axis by more than the joints' bend
  cones add up to, or no admissible placement of the first section under bounds every
  configuration meets (Eq. 10-11 intervals empty); any other target is loaded, and a planner that finds
  nothing says "no solution found";
* walls: the target or the base on a wall, or inside a closed part of the mesh that does not hold the
  other (gsj_env.worlds.walls: independent of the triangulation, open parts have no inside); the last
  link (fixed by the target) or the base touching the walls.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["read_obj", "pose_from_approach", "validate_pose", "resolve_path"]


def read_obj(path: str) -> tuple:
    """The vertices and triangles of a Wavefront .obj file (ValueError when malformed or empty).

    Parameters
    ----------
    path : str

    Returns
    -------
    tuple of numpy.ndarray
        Vertices (V, 3) float and triangles (F, 3) int (polygons fanned into triangles).
    """
    verts, faces = [], []
    try:
        fh = open(path, "r", encoding="utf-8", errors="strict")
    except UnicodeDecodeError:
        raise ValueError(f"world: {path!r} is not a text .obj file") from None
    with fh:
        try:
            for lineno, line in enumerate(fh, 1):
                parts = line.split()
                if not parts or parts[0].startswith("#"):
                    continue
                tag = parts[0]
                if tag == "v":
                    if len(parts) < 4:
                        raise ValueError(f"world: {path}:{lineno}: a vertex needs 3 coordinates")
                    try:
                        xyz = [float(x) for x in parts[1:4]]
                    except ValueError:
                        raise ValueError(f"world: {path}:{lineno}: vertex coordinates are not numbers") from None
                    if not all(np.isfinite(xyz)):
                        raise ValueError(f"world: {path}:{lineno}: vertex coordinates must be finite")
                    verts.append(xyz)
                elif tag == "f":
                    if len(parts) < 4:
                        raise ValueError(f"world: {path}:{lineno}: a face needs at least 3 vertices")
                    idx = []
                    for tok in parts[1:]:
                        head = tok.split("/")[0]
                        try:
                            k = int(head)
                        except ValueError:
                            raise ValueError(f"world: {path}:{lineno}: bad face index {tok!r}") from None
                        if k == 0:
                            raise ValueError(f"world: {path}:{lineno}: face indices start at 1")
                        k = k - 1 if k > 0 else len(verts) + k
                        if not 0 <= k < len(verts):
                            raise ValueError(f"world: {path}:{lineno}: face index {tok!r} refers to no vertex")
                        idx.append(k)
                    for a, b in zip(idx[1:-1], idx[2:]):
                        faces.append([idx[0], a, b])
        except UnicodeDecodeError:
            raise ValueError(f"world: {path!r} is not a text .obj file") from None
    if not faces:
        raise ValueError(f"world: {path!r} holds no faces (an empty or non-mesh .obj)")
    v = np.asarray(verts, float)
    f = np.asarray(faces, np.int64)
    area = 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    f = f[area > 1e-14]
    if not len(f):
        raise ValueError(f"world: {path!r} holds only degenerate (zero-area) faces")
    return v, f


def validate_pose(name: str, value) -> np.ndarray:
    """``value`` as a 4x4 homogeneous transform, or ValueError naming ``name``.

    Parameters
    ----------
    name : str
        The argument's name as the user typed it (for the error message).
    value : array_like
        Expected: finite, the rotation block orthonormal to 1e-3 with det +1, the last row 0 0 0 1.

    Returns
    -------
    numpy.ndarray
        (4, 4) float.
    """
    try:
        t = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a 4x4 numeric array (a tip pose)") from None
    if t.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4x4 homogeneous transform, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name}: expected finite values, found NaN or inf")
    r = t[:3, :3]
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-3:
        raise ValueError(f"{name}: expected an orthonormal rotation block")
    if np.linalg.det(r) < 0:
        raise ValueError(f"{name}: expected a proper rotation (det +1), found a reflection")
    if np.abs(t[3] - [0, 0, 0, 1]).max() > 1e-9:
        raise ValueError(f"{name}: expected the last row [0, 0, 0, 1]")
    return t


def pose_from_approach(position, approach) -> np.ndarray:
    """A tip pose with the given position and approach vector a_n (the tool's z axis).

    The roll is fixed deterministically: n_n along the part of base x (or y, when a_n is near x)
    orthogonal to a_n.

    Parameters
    ----------
    position : array_like
        (3,) p_n.
    approach : array_like
        (3,) a_n, not zero (normalised here).

    Returns
    -------
    numpy.ndarray
        (4, 4).
    """
    p = np.asarray(position, float).reshape(-1)
    a = np.asarray(approach, float).reshape(-1)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"position: expected 3 finite numbers, got {position!r}")
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
        raise ValueError(f"approach: expected 3 finite numbers, not all zero, got {approach!r}")
    a = a / np.linalg.norm(a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    nn = ref - np.dot(ref, a) * a
    nn /= np.linalg.norm(nn)
    s = np.cross(a, nn)
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = nn, s, a, p
    return t


def resolve_path(path) -> str:
    """``path`` as an absolute path to an existing file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    str

    Raises
    ------
    FileNotFoundError
        No such file. ValueError: not a regular file.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"world: no such file: {path!r}")
    if not os.path.isfile(path):
        raise ValueError(f"world: {path!r} is not a file")
    return os.path.abspath(path)
