"""Reading user meshes (.obj, .stl, .ply, .glb, .gltf) and checking a URDF's collision meshes.

* ``.obj``: gsj's own reader (:func:`gsj_env.worlds.user.read_obj`: line-numbered errors);
* ``.stl`` (ASCII or binary), ``.ply``, ``.glb`` / ``.gltf``: through trimesh; a scene (glTF) is
  flattened with its node transforms applied. Every format is checked alike: at least one triangle,
  finite coordinates, zero-area triangles dropped (an all-degenerate mesh is an error).

pybullet keeps the collision queries: the triangles read here are handed to :class:`gsj_env.sim.Sim`.

URDF: pybullet loads a ``<collision>`` mesh as its convex hull unless the collision (or its link)
says ``concave="yes"`` (and the body is static, as user worlds are). :func:`urdf_convex_hull_meshes`
finds the ones that differ from their hull (:func:`is_convex_solid`) without it, so that loading can
say so (:class:`ConcaveMeshWarning`).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import numpy as np

from .user import read_obj

__all__ = ["MESH_FORMATS", "read_mesh", "urdf_convex_hull_meshes", "ConcaveMeshWarning", "is_convex_solid"]

#: the mesh file extensions a user world may have (besides .urdf)
MESH_FORMATS = (".obj", ".stl", ".ply", ".glb", ".gltf")


class ConcaveMeshWarning(UserWarning):
    """A URDF collision mesh is concave but will be used as its convex hull by pybullet."""


def _clean(path, v, f):
    v = np.asarray(v, float).reshape(-1, 3)
    f = np.asarray(f, np.int64).reshape(-1, 3)
    if not len(f):
        raise ValueError(f"world: {path!r} holds no triangles (an empty or non-mesh file)")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"world: {path!r}: vertex coordinates must be finite (found NaN or inf)")
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError(f"world: {path!r}: a face refers to no vertex")
    area = 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    f = f[area > 1e-14]
    if not len(f):
        raise ValueError(f"world: {path!r} holds only degenerate (zero-area) faces")
    return v, f


def read_mesh(path: str) -> tuple:
    """The vertices and triangles of a mesh file (ValueError naming the file when unreadable or empty).

    Parameters
    ----------
    path : str
        A file with one of MESH_FORMATS' extensions.

    Returns
    -------
    tuple of numpy.ndarray
        Vertices (V, 3) float, triangles (F, 3) int.
    """
    ext = os.path.splitext(path)[1].lower()
    if ext == ".obj":
        return read_obj(path)
    if ext not in MESH_FORMATS:
        raise ValueError(f"world: expected a mesh ({', '.join(MESH_FORMATS)}) or a .urdf file, "
                         f"got {os.path.basename(path)!r}")
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:     # trimesh raises many kinds on a corrupt file; all mean "cannot read"
        raise ValueError(f"world: cannot read the {ext} mesh {path!r} ({type(exc).__name__}: {exc})") from None
    faces = getattr(mesh, "faces", None) if isinstance(mesh, trimesh.Trimesh) else None
    if faces is None or len(faces) == 0:
        raise ValueError(f"world: {path!r} holds no triangles (an empty or non-mesh file)")
    return _clean(path, mesh.vertices, faces)


def is_convex_solid(verts, faces, tol: float = 1e-9) -> bool:
    """Whether a triangle mesh is the surface of a convex solid, i.e. equal to its own convex hull.

    Closed (gsj_env.worlds.walls: one part, every edge shared by an even number of faces) and every
    vertex on one side of every face's plane (to ``tol`` of the mesh's size; orientation-free). An open
    mesh (a tube without caps) is not: its hull adds the faces it lacks.

    Parameters
    ----------
    verts : numpy.ndarray
        (V, 3).
    faces : numpy.ndarray
        (F, 3) int.
    tol : float

    Returns
    -------
    bool
    """
    from .walls import mesh_parts

    parts = mesh_parts(verts, faces)
    if parts.n_parts != 1 or not parts.closed.all():
        return False
    v = np.asarray(verts, float)
    f = np.asarray(faces, np.int64)
    used = v[np.unique(f)]
    size = float(np.ptp(used, axis=0).max()) or 1.0
    a = v[f[:, 0]]
    n = np.cross(v[f[:, 1]] - a, v[f[:, 2]] - a)
    n /= np.linalg.norm(n, axis=1)[:, None]
    for s in range(0, len(f), 2048):                   # (chunk, V) side tests: bounded memory
        h = np.einsum("kvj,kj->kv", used[None, :, :] - a[s:s + 2048, None, :], n[s:s + 2048])
        if np.any((h.max(axis=1) > tol * size) & (h.min(axis=1) < -tol * size)):
            return False
    return True


def _flag(el) -> bool:
    return el is not None and str(el.get("concave", "")).strip().lower() in ("yes", "true", "1")


def urdf_convex_hull_meshes(urdf: str) -> list:
    """The collision meshes of a URDF that pybullet will replace by their convex hull although concave.

    Parameters
    ----------
    urdf : str
        Path of the URDF (mesh filenames are resolved relative to its folder; ``package://`` and
        ``file://`` prefixes are stripped).

    Returns
    -------
    list of tuple
        (link name, mesh filename as written) per concave collision mesh without ``concave="yes"``;
        meshes that cannot be found or read are left to pybullet (which reports them).
    """
    try:
        root = ET.parse(urdf).getroot()
    except (ET.ParseError, OSError):
        return []                     # pybullet's own loading reports a broken URDF
    folder = os.path.dirname(os.path.abspath(urdf))
    out = []
    for link in root.iter("link"):
        for col in link.iter("collision"):
            if _flag(col) or _flag(link):
                continue
            mesh = col.find("geometry/mesh")
            if mesh is None or not mesh.get("filename"):
                continue
            name = mesh.get("filename")
            rel = name
            for prefix in ("package://", "file://"):
                if rel.startswith(prefix):
                    rel = rel[len(prefix):]
            path = rel if os.path.isabs(rel) else os.path.join(folder, rel)
            if not os.path.isfile(path) or os.path.splitext(path)[1].lower() not in MESH_FORMATS:
                continue
            try:
                v, f = read_mesh(path)
            except ValueError:
                continue
            if not is_convex_solid(v, f):
                out.append((link.get("name", "?"), name))
    return out
