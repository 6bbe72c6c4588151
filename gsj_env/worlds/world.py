"""The World: one narrow space and one target, as pure data (numpy arrays, picklable, no pybullet)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from gsj_core import Chain

from .boxgeom import box_triangles

__all__ = ["World"]


@dataclass(frozen=True, eq=False)
class World:
    """A narrow space (walls) in the arm's base frame and a target tip pose.

    Attributes
    ----------
    name : str
        e.g. "train/heldout/17", "paper", "user:bay.obj".
    target : (4, 4) array
        The tip pose ^0T_n (only p_n and a_n are met by the closed form; the roll is reported).
    boxes : (K, 10) array or None
        Wall boxes: half extents, centre, quaternion (x, y, z, w) (the procedural worlds).
    groups : (K,) int array or None
        Compound group of each box (<= 16 boxes per group: pybullet's compound limit).
    box_colours : (K, 4) array or None
        Display colours; alpha 0 hides a box from the camera (cut-away view), collision unchanged.
    box_kinds : (K,) int array or None
        0 a wall tile (its inner face is the local -y face), 1 an end cap, 2 an obstacle.
    meshes : tuple of (vertices (V, 3), faces (F, 3) int)
        Concave triangle meshes (user .obj worlds).
    urdf : str or None
        Absolute path of a user URDF (loaded fixed at the base frame).
    chain : gsj_core.Chain or None
        The arm the world is for: the chain a procedural world (and its witness) was built for, the one a
        user world was loaded for (``gsj_env.worlds.load_world``). None only for a World built by hand,
        which means the paper's arm: ``gsj_env.Problem`` then uses ``Chain.paper()``.
    witness : (n+1, 3) array or None
        Joint centres of a within-limits, collision-free configuration reaching ``target``.
    witness_distances, witness_branches : the witness in the closed form's coordinates.
    centreline : (M, 3) array or None; radius : (M,) array or None
        The tunnel's centreline at its stations and the inscribed radius of each ring of walls.
    path : (W, 4, 4) array or None; witness_path : (W, n+1, 3) or None
        Targets along a path (TunnelPath) and a witness configuration for each.
    family, split, index : provenance of procedural worlds ("train"/"hard", "train"/"heldout"/...).
    difficulty : dict
        ``witness_clearance`` (smallest clearance of the witness links, smaller = harder),
        ``design_clearance`` (the clearance the tunnel was swept with), ``max_angle_deg`` (largest
        |beta|, |gamma| of the witness), ``total_bend_deg``, ``n_obstacles``, ``length``.
    camera : dict
        ``eye``, ``look_at``, ``up`` for rendering (the cut-away side faces the eye).
    """

    name: str
    target: np.ndarray
    boxes: np.ndarray | None = None
    groups: np.ndarray | None = None
    box_colours: np.ndarray | None = None
    box_kinds: np.ndarray | None = None
    meshes: tuple = ()
    urdf: str | None = None
    chain: object = None
    witness: np.ndarray | None = None
    witness_distances: np.ndarray | None = None
    witness_branches: np.ndarray | None = None
    centreline: np.ndarray | None = None
    radius: np.ndarray | None = None
    path: np.ndarray | None = None
    witness_path: np.ndarray | None = None
    family: str = ""
    split: str = ""
    index: int = -1
    difficulty: dict = field(default_factory=dict)
    camera: dict = field(default_factory=dict)

    @property
    def key(self) -> tuple:
        """(family, split, index) for procedural worlds, else (name,)."""
        return (self.family, self.split, self.index) if self.family else (self.name,)

    @property
    def arm(self):
        """gsj_core.Chain: the arm this world is for, ``chain``, or the paper's arm for a world without
        one (built by hand); what a Problem of it is solved for unless told."""
        return self.chain if self.chain is not None else Chain.paper()

    def with_target(self, target) -> "World":
        """The same walls with another target (no witness).

        Parameters
        ----------
        target : array_like
            (4, 4) tip pose.

        Returns
        -------
        World
        """
        return replace(self, target=np.asarray(target, float), witness=None, witness_distances=None,
                       witness_branches=None, path=None, witness_path=None)

    def triangles(self):
        """The walls as one triangle soup in the base frame: vertices (V, 3), faces (F, 3) int.

        Boxes give 12 triangles each, meshes as loaded. URDF worlds are not expanded (empty result)."""
        vs, fs, base = [], [], 0
        if self.boxes is not None and len(self.boxes):
            v, f = box_triangles(self.boxes)
            vs.append(v)
            fs.append(f)
            base += len(v)
        for v, f in self.meshes:
            vs.append(np.asarray(v, float))
            fs.append(np.asarray(f, np.int64) + base)
            base += len(v)
        if not vs:
            return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
        return np.concatenate(vs), np.concatenate(fs)

    def bounds(self):
        """Axis-aligned bounds (lo (3,), hi (3,)) of the walls (and target, witness)."""
        pts = [np.asarray(self.target, float)[:3, 3][None]]
        v, _ = self.triangles()
        if len(v):
            pts.append(v)
        if self.witness is not None:
            pts.append(self.witness)
        p = np.concatenate(pts)
        return p.min(axis=0), p.max(axis=0)

    def __repr__(self):
        nb = 0 if self.boxes is None else len(self.boxes)
        return (f"World({self.name!r}, boxes={nb}, meshes={len(self.meshes)}, urdf={self.urdf is not None}, "
                f"witness={self.witness is not None}, path={0 if self.path is None else len(self.path)})")
