"""Worlds: procedural tunnel families, the named evaluation suites, the paper's case, user worlds.

* ``generate(family, index, split="train", chain=None)``: one procedural tunnel (gsj_env.worlds.tunnel),
  deterministic in its arguments. Families: "train", "hard".
* ``suite(name, chain=None)``: a fixed-size, reproducible, lazily built sequence of worlds:

  ==============  =====================================================================  ====
  name            content                                                                size
  ==============  =====================================================================  ====
  heldout         family "train", split "heldout" (seeds training never draws)             200
  heldout-hard    family "hard" (clearance 0.03-0.05, bends near the limits, 2-5           200
                  obstacles), split "heldout-hard"
  paper           the Section 4.1 pose in the 0.55 cylinder (gsj_env.worlds.cylinder)        1
  validation      family "train", split "validation": for choosing checkpoints and         200
                  hyperparameters (training's EvalCallback), so that ``heldout`` stays a test
  ==============  =====================================================================  ====

* ``path_suite(name, chain=None)``: worlds with a path of targets (TunnelPath): "paper" (the paper's
  lines and circle), "heldout" / "heldout-hard" (insertion paths, 50 each), "validation" (50, for
  checkpoint selection, like the reach suite of that name) and "validation-hard" (50 of family "hard"
  on the validation split: for choosing path planners' settings on hard paths, so that "heldout-hard"
  stays a test).
* ``training_world(rng, family="train", chain=None)``: a training world; its index is drawn from ``rng``
  and its split is always "train", whose seed stream is disjoint from every suite's.
* ``load_world(path, target, chain=None)``: a user mesh (.obj, .stl, .ply, .glb, .gltf: gsj_env.worlds.meshio)
  or .urdf (gsj_env.worlds.user for the checks, gsj_env.worlds.walls for "inside a wall").

Every world carries the arm it is for (``World.chain``): the ``chain`` given to these functions, and
``Chain.paper()``, the paper's 5-joint arm, when ``chain`` is None. ``Problem(world)`` solves for that arm.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence

import numpy as np

from gsj_core import Chain, forward

from .cylinder import paper_path_worlds, paper_world
from .tunnel import FAMILIES, Family, build_tunnel, world_seed
from .meshio import MESH_FORMATS, ConcaveMeshWarning, read_mesh, urdf_convex_hull_meshes
from .user import validate_pose, pose_from_approach, resolve_path
from .walls import INSIDE, ON_WALL, locate_point, mesh_parts
from .world import World

__all__ = ["World", "Family", "FAMILIES", "SUITES", "PATH_SUITES", "generate", "suite", "suite_names", "path_suite",
           "training_world", "paper_world", "paper_path_worlds", "load_world", "pose_from_approach", "validate_pose", "world_seed",
           "MESH_FORMATS", "ConcaveMeshWarning", "check_reach"]

#: name -> (family, split, size)
SUITES = {"heldout": ("train", "heldout", 200), "heldout-hard": ("hard", "heldout-hard", 200), "paper": None,
          "validation": ("train", "validation", 200)}
#: path suites: name -> (family, split, size) (None: the paper's paths)
PATH_SUITES = {"heldout": ("train", "path-heldout", 50), "heldout-hard": ("hard", "path-heldout-hard", 50),
               "paper": None, "validation": ("train", "path-validation", 50),
               "validation-hard": ("hard", "path-validation", 50)}
#: waypoints of an insertion path
INSERTION_POINTS = 10
#: the index range training draws from (any index is outside every suite because the split differs)
TRAIN_INDEX_RANGE = 2 ** 31


def _chain(chain):
    if chain is None:
        return Chain.paper()
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    return chain


def generate(family: str, index: int, split: str = "train", chain: Chain | None = None) -> World:
    """One procedural tunnel with its witness (deterministic in family, split, index and chain).

    Parameters
    ----------
    family : str
        A key of FAMILIES ("train", "hard").
    index : int
        The world's index within the split.
    split : str
        "train", "heldout", "heldout-hard", "validation", or a "path-..." split (a world with a path).
    chain : gsj_core.Chain, optional
        Default ``Chain.paper()``.

    Returns
    -------
    World
    """
    if split.startswith("path-"):
        return _path_world(family, split, index, _chain(chain))
    return build_tunnel(_chain(chain), family, split, index)


def training_world(rng: np.random.Generator, family: str = "train", chain: Chain | None = None,
                   path: bool = False) -> World:
    """A training world: index drawn from ``rng``, split "train" (or "path-train").

    Parameters
    ----------
    rng : numpy.random.Generator
    family : str
    chain : gsj_core.Chain, optional
    path : bool
        A world with a path of targets (TunnelPath).

    Returns
    -------
    World
    """
    index = int(rng.integers(0, TRAIN_INDEX_RANGE))
    return generate(family, index, "path-train" if path else "train", chain)


class Suite(Sequence):
    """A fixed-size, reproducible sequence of worlds, built on first access (and kept).

    Parameters
    ----------
    name : str
        The suite's name (for messages).
    items : iterable
        One item per world, passed to ``builder``.
    builder : callable
        item -> World.
    """

    def __init__(self, name: str, items, builder):
        self.name = name
        self._items = list(items)
        self._builder = builder
        self._cache = {}

    def __len__(self):
        return len(self._items)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"suite {self.name!r} has {len(self)} worlds, index {k} is out of range")
        if k not in self._cache:
            self._cache[k] = self._builder(self._items[k])
        return self._cache[k]

    def __repr__(self):
        return f"Suite({self.name!r}, size={len(self)})"


def suite_names() -> list:
    """The names of the evaluation suites (the keys of SUITES)."""
    return list(SUITES)


def suite(name: str, chain: Chain | None = None) -> Suite:
    """The named evaluation suite (module doc).

    Parameters
    ----------
    name : str
        A key of SUITES.
    chain : gsj_core.Chain, optional
        Default: the paper's arm.

    Returns
    -------
    Suite
    """
    if name not in SUITES:
        raise ValueError(f"suite: expected one of {sorted(SUITES)}, got {name!r}")
    chain = _chain(chain)
    spec = SUITES[name]
    if spec is None:
        return Suite(name, [0], lambda _k: paper_world(chain))
    family, split, size = spec
    return Suite(name, range(size), lambda k: build_tunnel(chain, family, split, k))


def path_suite(name: str, chain: Chain | None = None) -> Suite:
    """Worlds with target paths (TunnelPath).

    Parameters
    ----------
    name : str
        A key of PATH_SUITES ("paper", "heldout", "heldout-hard", "validation", "validation-hard").
    chain : gsj_core.Chain, optional
        Default: the paper's arm.

    Returns
    -------
    Suite
    """
    if name not in PATH_SUITES:
        raise ValueError(f"suite: expected one of {sorted(PATH_SUITES)}, got {name!r}")
    chain = _chain(chain)
    spec = PATH_SUITES[name]
    if spec is None:
        worlds = paper_path_worlds(chain)
        return Suite(name, range(len(worlds)), lambda k: worlds[k])
    family, split, size = spec
    return Suite(name, range(size), lambda k: _path_world(family, split, k, chain))


# ------------------------------------------------------------------------------------ insertion paths
def _path_world(family, split, index, chain):
    """A tunnel swept around a witness *path*: joint angles interpolated from a more bent configuration
    (the tip shallower in the tunnel) to the witness (the deepest target), INSERTION_POINTS waypoints;
    the tunnel contains every waypoint's configuration, so every waypoint is solvable and the witness
    path is continuous."""
    if not split.startswith("path-"):
        raise ValueError(f"split: path worlds use 'path-*' splits, got {split!r}")
    W = INSERTION_POINTS

    def extra(rng, beta, gamma):
        k = rng.uniform(0.3, 0.6)
        q1 = np.concatenate([beta, gamma])
        lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
        hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
        q0 = np.clip(q1 * (1.0 + k) + rng.uniform(-0.05, 0.05, q1.shape), lo * 0.98, hi * 0.98)
        ts = np.linspace(0.0, 1.0, W)
        qs = q0[None] + ts[:, None] * (q1 - q0)[None]
        frames = forward(chain, qs[:, :chain.n], qs[:, chain.n:])
        joints = frames[:, :, :3, 3].copy()
        joints[:, 0] = 0.0

        def attach(world, clearances):
            from dataclasses import replace
            d = dict(world.difficulty)
            d["witness_clearance"] = float(min(c.min() for c in clearances))
            d["path_length"] = float(np.linalg.norm(np.diff(joints[:, -1], axis=0), axis=1).sum())
            return replace(world, target=frames[0, -1].copy(), witness=joints[0].copy(), witness_distances=None,
                           witness_branches=None, path=frames[:, -1].copy(), witness_path=joints.copy(),
                           difficulty=d)
        return list(joints[:-1]), attach

    return build_tunnel(chain, family, _path_split(split), index, extra_configs=extra)


def _path_split(split):
    # path worlds get their own seed streams (split ids of tunnel.world_seed)
    return {"path-train": "path", "path-heldout": "path-heldout", "path-heldout-hard": "path-heldout-hard",
            "path-validation": "path-validation"}[split]


# ------------------------------------------------------------------------------------ user worlds
def load_world(path, target, chain: Chain | None = None, name: str | None = None) -> World:
    """A user world.

    Parameters
    ----------
    path : str or os.PathLike
        A static mesh (one of MESH_FORMATS: .obj, .stl, .ply, .glb, .gltf) or a URDF of the narrow space,
        in the arm's base frame.
    target : array_like
        (4, 4) tip pose (see :func:`pose_from_approach`).
    chain : gsj_core.Chain, optional
        The arm the world is for (its reach and the probe below use it). None means the paper's arm,
        ``Chain.paper()``.
    name : str, optional
        Default: the file's name.

    Returns
    -------
    World
        Whose ``chain`` is ``chain`` (``Chain.paper()`` when None was given), so that ``Problem(world)``
        solves for that arm.

    Raises
    ------
    ValueError
        A malformed or empty mesh, a target out of reach, on a wall or inside a closed part of the walls
        (gsj_env.worlds.user, gsj_env.worlds.walls).
    FileNotFoundError
        A missing file.

    Warns
    -----
    ConcaveMeshWarning
        A URDF collision mesh that is concave without ``concave="yes"`` (pybullet uses its convex hull).
    """
    from ..problem import Problem
    chain = _chain(chain)
    path = resolve_path(path)
    tgt = validate_pose("target", target)
    ext = os.path.splitext(path)[1].lower()
    base = os.path.basename(path)
    if ext in MESH_FORMATS:
        verts, faces = read_mesh(path)
        world = World(name=name or f"user:{base}", target=tgt, meshes=((verts, faces),), split="user",
                      chain=chain, camera=_camera_from_points(verts))
    elif ext == ".urdf":
        for link, mesh in urdf_convex_hull_meshes(path):
            warnings.warn(f"world: {base}: link {link!r}: the collision mesh {mesh!r} is concave and lacks "
                          f'concave="yes": pybullet uses its convex hull', ConcaveMeshWarning, stacklevel=2)
        world = World(name=name or f"user:{base}", target=tgt, urdf=path, split="user", chain=chain,
                      camera=_camera_from_points(np.array([[0, 0, 0], tgt[:3, 3]], float)))
    else:
        raise ValueError(f"world: expected a mesh ({', '.join(MESH_FORMATS)}) or a .urdf file, got {base!r}")
    check_reach(chain, tgt)
    if world.meshes:
        _check_inside(world.meshes[0], tgt[:3, 3])
    prob = Problem(world, chain)
    try:
        from ..sim import COLLISION_TOL
        if prob.tip_clearance <= COLLISION_TOL:
            raise ValueError("target: too close to a wall (the last link, fixed by the target pose, touches a wall; "
                             f"clearance {prob.tip_clearance:.4g})")
        base_c = prob.sim.segment_clearance((0.0, 0.0, 0.0), (0.0, 0.0, 1e-6), 1e-6)
        if base_c <= COLLISION_TOL:
            raise ValueError("world: the arm's base O_0 (the origin) touches a wall")
        _probe(prob)
    finally:
        prob.close()
    return world


def _check_inside(mesh, p):
    """Target and base against the closed parts of the mesh (gsj_env.worlds.walls: triangulation-free).

    A closed part containing both the base and the target is an enclosure the arm works in, not a wall."""
    parts = mesh_parts(*mesh)
    where_t, in_t = locate_point(p, parts)
    if where_t == ON_WALL:
        raise ValueError(f"target: on a wall (the target point {np.round(p, 6).tolist()} lies on a triangle of the mesh)")
    where_b, in_b = locate_point(np.zeros(3), parts)
    if where_b == ON_WALL:
        raise ValueError("world: the arm's base O_0 (the origin) lies on a wall")
    if where_t == INSIDE and np.any(in_t & ~in_b):
        raise ValueError(f"target: inside a wall (the target point {np.round(p, 6).tolist()} lies inside a closed "
                         "part of the mesh that does not contain the base)")
    if where_b == INSIDE and np.any(in_b & ~in_t):
        raise ValueError("world: the arm's base O_0 (the origin) lies inside a closed part of the mesh that does "
                         "not contain the target")


def check_reach(chain: Chain, tgt) -> None:
    """Refuse a target out of reach by a proof: O_(n-1) = p_n - l_n a_n (Eq. 4) beyond the other links'
    length, or an approach vector turned further from the base's z axis than the bend cones (Eq. 11) allow.

    Parameters
    ----------
    chain : gsj_core.Chain
    tgt : numpy.ndarray
        (4, 4) a validated tip pose (:func:`validate_pose`).

    Raises
    ------
    ValueError
        ``target: out of reach (...)``.
    """
    p = tgt[:3, 3]
    a = tgt[:3, 2] / np.linalg.norm(tgt[:3, 2])
    pn1 = p - chain.lengths[-1] * a
    big = float(np.abs(pn1).max())
    r = big * float(np.linalg.norm(pn1 / big)) if big > 0 else 0.0     # no overflow for huge coordinates
    far = float(chain.lengths[:-1].sum())
    if r > far + 1e-9:
        raise ValueError(f"target: out of reach (the last joint O_(n-1) = p_n - l_n a_n is {r:.4g} from the base; "
                         f"the other links reach {far:.4g})")
    # each UJ turns the link axis by at most its bend cone (Eq. 11), so the angle between the base's z axis
    # and a_n is at most their sum (the triangle inequality on the sphere of directions)
    turn = float(np.arccos(np.clip(a[2], -1.0, 1.0)))
    most = float(np.sum(chain.max_bend))
    if turn > most + 1e-9:
        raise ValueError(f"target: out of reach (the approach vector is {np.degrees(turn):.1f} deg from the base's "
                         f"z axis; the {chain.n} joints bend it {np.degrees(most):.1f} deg at most)")


def _probe(prob):
    """Out of reach only by a proof: the first section (i = n-2) has no admissible placement under bounds
    that every configuration in the joint box meets.

    The bounds: the bend cone of UJ n (Eq. 11's exact l_v bound, the box lies inside the cone), |O_i| <= l_1
    + ... + l_i, and |O_i| >= the exact Eq. 11 value for i <= 2 (>= 0 beyond: the library's numerical
    minimum over the box is an estimate, not a bound). Anything not refused here is a planner's "no
    solution found", never "out of reach"."""
    from ..geometry import section_interval

    c = prob.consts
    i = prob.sections[0]
    J0 = prob.start()
    lo = c.lO_min.get(i, 0.0) if i <= 2 else 0.0
    iv = section_interval(i, [float(x) for x in J0[i + 1]], [float(x) for x in J0[i + 2]], c.lengths[i],
                          c.lengths[i + 1], c.max_bend[i + 1], lo, c.lO_max.get(i, 0.0), c.lengths[0])
    if not iv.ok:
        raise ValueError("target: out of reach (no configuration in the joint box places the first section: "
                         "the Eq. 10-11 intervals of its distances are empty for this target)")


def _camera_from_points(pts):
    pts = np.asarray(pts, float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid = 0.5 * (lo + hi)
    extent = float(np.linalg.norm(hi - lo)) + 1.0
    return {"eye": mid + np.array([0.0, -1.0, 0.2]) * (0.85 * extent + 0.8), "look_at": mid,
            "up": np.array([0.0, 0.0, 1.0])}

