"""The pybullet side: one client per Sim, worlds built once, one capsule per link moved between queries.

Clearance of a link (the paper's Eq. 12-16): the link is a capsule of radius delta = ``chain.link_radius``
around its axis segment O_{k-1} O_k, and its clearance is the signed distance from the capsule surface to
the nearest wall:

* exact where it is below ``margin`` (the query bound), reported as ``margin`` ("at least") above it;
  exact on box faces, but the boxes' edges and corners are rounded by pybullet's 0.001 collision margin
  (its definition of a box, kept), so near a box edge a clearance reads up to (sqrt(3) - 1) * 0.001 =
  7.3e-4 above the sharp box's (tests/env/test_sim.py); against triangle meshes (gsj_env.meshbvh) at
  most ``MESH_TOL`` = 5e-4 below the exact distance and never above it;
* <= 0 where the capsule touches or penetrates a wall (negative: minus the penetration depth);
* a link collides iff its clearance <= ``COLLISION_TOL`` = 0.001, which covers that rounding: a
  configuration called collision-free is collision-free with the exact boxes.

Who computes it: against a world's boxes, gsj_env.boxes (numba): pybullet's own answer for its rounded
boxes, equal to ``getClosestPoints``' to ~1e-15 wherever the axis stays outside the boxes (deeper, the
exact penetration depth, which pybullet's EPA solver matches on 5,999 of 6,000 random configurations:
benchmarks/bench_boxes.py), in ~5 us a query instead of ~42 (benchmarks/bench_queries.py). pybullet
builds the boxes only for the pictures (``visual``) and a URDF world (whose shapes it alone queries). User meshes stay
exact triangle meshes, but their clearance is not pybullet's: a world's meshes are merged into one tree of
oriented boxes over their triangles (gsj_env.meshbvh, numba: against a concave triangle mesh Bullet tests
every triangle whose box overlaps the capsule's, hundreds for an oblique link inside a tube) and a link's
clearance against them is the signed distance from the capsule's surface to the nearest triangle, found
by branch and bound to within MESH_TOL below (the cost does not grow with the triangles in the capsule's
box); there a negative clearance is the radius minus the axis's distance to the nearest triangle (down to
-radius), not a penetration depth. Costs measured: docs/env.md, benchmarks/README.md.

Rays (the environments' sensing) see the world only, never the arm, and are not pybullet's: against
boxes, slab tests of each box near the rays (gsj_env.boxes.boxes_rays: the exact boxes' hits, where
``rayTestBatch``'s round the edges by 0.001, up to ~1e-3 apart there), through a world's meshes, one tree
built at its load (gsj_env.meshrays.bvh_rays). pybullet never frees meshes made from vertex lists and
caches meshes loaded from files by name: neither suits endless procedural worlds (the Sim stays
leak-free: tests/env/test_sim.py). A user world's meshes are built in pybullet only
as visual shapes when the Sim renders (one per load: that memory is pybullet's). A world with a URDF is
the exception: its shapes are pybullet's only, and its rays are ``rayTestBatch``'s (the arm's capsules in
collision group 2, rays with the mask of group 1), with the meshes' tree beside them.

A collision test (:meth:`Sim.segment_collides`) needs no distance beyond ``COLLISION_TOL``, so its query
is bounded by ``COLLIDES_MARGIN``: the same answer, fewer boxes measured. Many segments at once
(:meth:`Sim.segments_clearance`) are one compiled call against boxes. pybullet frees collision shapes only
on resetSimulation: :meth:`Sim.clear` resets it (and rebuilds the capsules) when a world put bodies in it.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from gsj_core import Chain

from .boxes import BoxWalls, boxes_clearance, boxes_rays, capsule_axis, length_windows, link_length, pack_boxes, segments_clearance
from .geometry import link_quaternion
from .meshbvh import MESH_TOL, build_bvh, bvh_clearance, merge_meshes
from .meshrays import bvh_rays

__all__ = ["Sim", "Check", "build_boxes", "DEFAULT_MARGIN", "MAX_COMPOUND", "COLLISION_TOL", "COLLIDES_MARGIN", "has_display"]

#: default query margin: clearances above it are reported as equal to it
DEFAULT_MARGIN = 0.25
#: a link collides iff its clearance <= COLLISION_TOL (covers pybullet's rounding of box edges)
COLLISION_TOL = 1e-3
#: the bound of the query in :meth:`Sim.segment_collides` (a collision test needs no clearance above
#: COLLISION_TOL; the cost of a query against boxes or a URDF grows with its bound: benchmarks/bench_queries.py)
COLLIDES_MARGIN = 0.01
#: pybullet's limit on the children of one compound collision shape (MAX_COMPOUND_COLLISION_SHAPES)
MAX_COMPOUND = 16
#: multibody links per world body (a few bodies keep each createMultiBody call small)
_LINKS_PER_BODY = 64
_WORLD_GROUP, _ARM_GROUP = 1, 2
#: the most vertices / triangles of one mesh shape made from lists (pybullet's shared-memory command)
_MESH_VERTS, _MESH_TRIANGLES = 20000, 20000


def has_display() -> bool:
    """Whether a pybullet GUI can open (on Linux it needs an X / Wayland display; pybullet's GUI
    connection kills the process when it cannot reach one)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


@dataclass(frozen=True)
class Check:
    """Result of :meth:`Sim.check` / ``Problem.check``.

    clearance : (n,) per link (link k from O_{k-1} to O_k), capped at the margin; <= 0 touches a wall.
    collides : any link has clearance <= COLLISION_TOL (0.001, module doc).
    min_clearance : min of ``clearance``.
    """

    clearance: np.ndarray
    collides: bool
    min_clearance: float


def build_boxes(client: int, boxes, groups, offset=(0.0, 0.0, 0.0), colours=None, visual: bool = False) -> list:
    """A world's boxes as pybullet bodies (static, in the world collision group): each group a compound of
    <= :data:`MAX_COMPOUND` boxes, :data:`_LINKS_PER_BODY` + 1 compounds per multibody.

    The Sim builds them for its pictures and a URDF world's rays (its clearance queries are
    gsj_env.boxes'); ``benchmarks/bench_queries.py`` for pybullet's query, the previous backend.

    Parameters
    ----------
    client : int
        The pybullet client.
    boxes : array_like
        (K, 10) half extents, centre, quaternion (x, y, z, w).
    groups : array_like
        (K,) ints: the boxes of a group become one compound.
    offset : sequence of float
        Where the world's origin sits in the client.
    colours : array_like, optional
        (K, 4) RGBA (alpha 0: no visual shape).
    visual : bool
        Also create visual shapes.

    Returns
    -------
    list of int
        The bodies.
    """
    c = client
    boxes = np.asarray(boxes, float)
    groups = np.asarray(groups)
    order = np.argsort(groups, kind="stable")
    boxes, groups = boxes[order], groups[order]
    if colours is not None:
        colours = np.asarray(colours, float)[order]
    starts = np.flatnonzero(np.r_[True, groups[1:] != groups[:-1]])
    ends = np.r_[starts[1:], len(groups)]
    col_shapes, vis_shapes = [], []
    for s, e in zip(starts, ends):
        if e - s > MAX_COMPOUND:
            raise ValueError(f"world: a box group holds {e - s} boxes; pybullet allows {MAX_COMPOUND}")
        b = boxes[s:e]
        half = b[:, 0:3].tolist()
        pos = b[:, 3:6].tolist()
        orn = b[:, 6:10].tolist()
        col_shapes.append(pb.createCollisionShapeArray([pb.GEOM_BOX] * (e - s), halfExtents=half,
                                                       collisionFramePositions=pos,
                                                       collisionFrameOrientations=orn, physicsClientId=c))
        if visual:
            keep = np.ones(e - s, bool) if colours is None else colours[s:e, 3] > 0
            if np.any(keep):
                m = int(keep.sum())
                rgba = ([[0.6, 0.65, 0.7, 1.0]] * m if colours is None else colours[s:e][keep].tolist())
                vis_shapes.append(pb.createVisualShapeArray(
                    [pb.GEOM_BOX] * m, halfExtents=b[keep, 0:3].tolist(),
                    visualFramePositions=b[keep, 3:6].tolist(),
                    visualFrameOrientations=b[keep, 6:10].tolist(),
                    rgbaColors=rgba, physicsClientId=c))
            else:
                vis_shapes.append(-1)
        else:
            vis_shapes.append(-1)
    bodies = []
    for k in range(0, len(col_shapes), _LINKS_PER_BODY + 1):
        cs = col_shapes[k:k + _LINKS_PER_BODY + 1]
        vs = vis_shapes[k:k + _LINKS_PER_BODY + 1]
        m = len(cs) - 1
        body = pb.createMultiBody(
            0, cs[0], vs[0], basePosition=offset,
            linkMasses=[0] * m, linkCollisionShapeIndices=cs[1:], linkVisualShapeIndices=vs[1:],
            linkPositions=[[0, 0, 0]] * m, linkOrientations=[[0, 0, 0, 1]] * m,
            linkInertialFramePositions=[[0, 0, 0]] * m, linkInertialFrameOrientations=[[0, 0, 0, 1]] * m,
            linkParentIndices=[0] * m, linkJointTypes=[pb.JOINT_FIXED] * m,
            linkJointAxis=[[0, 0, 1]] * m, physicsClientId=c)
        for link in range(-1, m):
            pb.setCollisionFilterGroupMask(body, link, _WORLD_GROUP, -1, physicsClientId=c)
        bodies.append(body)
    return bodies


class _Slot:
    __slots__ = ("bodies", "offset", "key", "boxes", "mesh", "ray_tree", "ray_boxes", "pybullet_rays")

    def __init__(self, bodies, offset, key, boxes=None, mesh=None, ray_tree=None, pybullet_rays=True,
                 ray_boxes=None):
        self.bodies = bodies          # the pybullet bodies the clearance queries ask (a URDF's)
        self.boxes = boxes            # None, or the world's boxes for gsj_env.boxes.boxes_clearance
        self.offset = offset
        self.key = key
        self.mesh = mesh              # None, or the world's meshes as one gsj_env.meshbvh.MeshBVH
        self.ray_tree = ray_tree      # None, or the tree of the meshes' triangles the rays go through
        self.ray_boxes = ray_boxes    # None, or the packed boxes the rays are tested against (boxes_rays)
        self.pybullet_rays = pybullet_rays   # rays also asked of pybullet (a URDF: its shapes are pybullet's only)


class Sim:
    """A pybullet client with worlds and the arm's link capsules.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm (capsule radius ``chain.link_radius``, one capsule per distinct link length).
    margin : float
        Query margin (> 2 COLLISION_TOL): clearances are exact below it. The query's cost grows with it
        (more boxes within reach of the capsule): the environments use 0.05, all their reward needs.
    gui : bool
        Connect with pybullet.GUI (render_mode="human") instead of DIRECT.
    visual : bool
        Also create visual shapes (needed for rendering; off for speed otherwise).

    Counters: ``query_count`` (capsule clearance queries), ``ray_count`` (rays cast).
    """

    def __init__(self, chain: Chain, margin: float = DEFAULT_MARGIN, gui: bool = False, visual: bool = False):
        if not (isinstance(margin, (int, float)) and math.isfinite(margin) and margin > 2 * COLLISION_TOL):
            raise ValueError(f"margin: expected a finite number > {2 * COLLISION_TOL} (the collision tolerance "
                             f"is {COLLISION_TOL}), got {margin!r}")
        self.chain = chain
        self.margin = float(margin)
        self.gui = bool(gui) and has_display()
        if gui and not self.gui:
            warnings.warn("Sim: no display (DISPLAY / WAYLAND_DISPLAY unset): the pybullet GUI cannot open, "
                          "using DIRECT (render_mode='human' shows nothing)", RuntimeWarning, stacklevel=2)
        self.visual = bool(visual) or self.gui
        self.client = -1
        self.client = pb.connect(pb.GUI if self.gui else pb.DIRECT)
        if self.client < 0:
            raise RuntimeError("pybullet: could not connect (only one GUI connection per process is allowed)")
        if self.gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=self.client)
        self.query_count = 0
        self.ray_count = 0
        self._radius = float(chain.link_radius)
        self._slots: list[_Slot] = []
        self._active: _Slot | None = None
        self._spacing = 4.0 * float(chain.reach) + 20.0
        self._pybullet_worlds = False      # a world loaded since the last clear put bodies in pybullet
        self._build_arm()
        # a segment as long as a link (to 1e-12) is queried with that link's capsule (gsj_env.boxes.link_length)
        self._windows, self._window_lengths = length_windows(chain.lengths)

    # ------------------------------------------------------------------ lifecycle
    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has disconnected the client."""
        return self.client < 0

    def close(self) -> None:
        """Disconnect (safe to call more than once)."""
        if getattr(self, "client", -1) >= 0:
            try:
                pb.disconnect(physicsClientId=self.client)
            except pb.error:      # already gone
                pass
            self.client = -1
        self._slots = []
        self._active = None

    def __del__(self):
        try:
            self.close()
        except Exception:         # interpreter shutdown
            pass

    def _need_open(self):
        if self.client < 0:
            raise RuntimeError("Sim is closed")

    def clear(self) -> None:
        """Remove every world: where a world put bodies in pybullet (a URDF; any world of a visual Sim),
        resetSimulation frees all collision shapes and the arm is rebuilt; worlds held only here (boxes
        and meshes of a Sim that is not visual: the queries and rays never ask pybullet) are just dropped,
        the arm's bodies kept (a resetSimulation and the arm's rebuild cost ~3 ms a target)."""
        self._need_open()
        self._slots = []
        self._active = None
        if self._pybullet_worlds:
            pb.resetSimulation(physicsClientId=self.client)
            self._pybullet_worlds = False
            self._build_arm()

    # ------------------------------------------------------------------ arm
    def _build_arm(self):
        c = self.client
        r = float(self.chain.link_radius)
        self._caps = {}
        self._caps_exact = {}        # the chain's capsules by exact float length (segment_clearance: no rounding per query)
        self.link_body = []
        colour = [0.95, 0.55, 0.1, 1.0]
        for length in self.chain.lengths:
            key = round(float(length), 12)
            if key not in self._caps:
                self._caps[key] = self._make_capsule(float(length), r, colour)
            self._caps_exact[float(length)] = self._caps[key]
            # one body per link (links of equal length still get their own, for rendering)
            self.link_body.append(self._make_capsule(float(length), r, colour) if self.visual else self._caps[key])
        self._marker = None
        if self.visual:
            vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=1.15 * r, rgbaColor=[0.1, 0.8, 0.2, 1.0],
                                       physicsClientId=c)
            self._marker = pb.createMultiBody(0, -1, vis, basePosition=[0, 0, -1000], physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=0.8 * r, rgbaColor=[0.2, 0.2, 0.9, 1.0],
                                       physicsClientId=c)
            self._base_marker = pb.createMultiBody(0, -1, vis, basePosition=[0, 0, -1000], physicsClientId=c)

    def _make_capsule(self, length, radius, colour):
        c = self.client
        col = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=radius, height=length, physicsClientId=c)
        vis = -1
        if self.visual:
            vis = pb.createVisualShape(pb.GEOM_CAPSULE, radius=radius, length=length, rgbaColor=colour,
                                       physicsClientId=c)
        body = pb.createMultiBody(0, col, vis, basePosition=[0, 0, -1000], physicsClientId=c)
        pb.setCollisionFilterGroupMask(body, -1, _ARM_GROUP, _WORLD_GROUP, physicsClientId=c)
        return body

    def _capsule_for(self, length: float):
        key = round(float(length), 12)
        body = self._caps.get(key)
        if body is None:
            body = self._make_capsule(float(length), float(self.chain.link_radius), [0.95, 0.55, 0.1, 1.0])
            self._caps[key] = body
        return body

    # ------------------------------------------------------------------ worlds
    def load(self, world, key=None) -> int:
        """Build ``world`` once in this client.

        Worlds sit at distinct offsets so that several can live in one client; queries, rays and
        rendering go to the active one (:meth:`activate`; the first world loaded becomes active).

        Parameters
        ----------
        world : gsj_env.worlds.World
            Its boxes, meshes and URDF are built (ValueError if pybullet rejects one).
        key : hashable, optional
            Kept with the slot, for the caller.

        Returns
        -------
        int
            The world's slot.
        """
        self._need_open()
        k = len(self._slots)
        offset = (self._spacing * (k % 16), self._spacing * (k // 16), 0.0)
        bodies = []
        c = self.client
        boxes, groups = world.boxes, world.groups
        packed = None
        if boxes is not None and len(boxes):
            packed = pack_boxes(boxes)
            if self.visual or world.urdf is not None:
                # pybullet's boxes serve the pictures and a URDF world's rays only: the queries use ``packed``
                build_boxes(c, boxes, groups, offset, world.box_colours, self.visual)
        mesh = ray_tree = None
        if world.meshes:
            verts, faces = merge_meshes(world.meshes)
            mesh = ray_tree = build_bvh(verts, faces)
            if self.visual:                      # pictures only: the queries and rays use the tree
                self._build_mesh_visual(verts, faces, mesh.order, offset)
        # rays against the boxes by their slabs (module doc), unless pybullet holds them for a URDF world
        ray_boxes = packed if world.urdf is None else None
        if world.urdf is not None:
            try:
                body = pb.loadURDF(world.urdf, basePosition=offset, useFixedBase=True,
                                   flags=pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS, physicsClientId=c)
            except pb.error as exc:
                raise ValueError(f"world: pybullet could not load the URDF {world.urdf!r} ({exc})") from None
            for link in range(-1, pb.getNumJoints(body, physicsClientId=c)):
                pb.setCollisionFilterGroupMask(body, link, _WORLD_GROUP, -1, physicsClientId=c)
            bodies.append(body)
        slot = _Slot(tuple(bodies), offset, key, packed, mesh, ray_tree,
                     pybullet_rays=world.urdf is not None or (ray_tree is None and ray_boxes is None),
                     ray_boxes=ray_boxes)
        self._slots.append(slot)
        if self.visual or world.urdf is not None:     # bodies went into pybullet (else it holds the arm only)
            self._pybullet_worlds = True
            # rebalance pybullet's broadphase tree now: after loads it is lopsided and every ray and query
            # walks it (measured: rays 2x slower with 20 worlds loaded until this is called)
            pb.performCollisionDetection(physicsClientId=c)
        if self._active is None:
            self._active = slot
        return k

    @property
    def n_loaded(self) -> int:
        """The number of worlds loaded since the last :meth:`clear`."""
        return len(self._slots)

    def activate(self, slot: int) -> None:
        """Make world ``slot`` (a :meth:`load` result) the one that queries, rays and rendering use.

        Parameters
        ----------
        slot : int
            A slot returned by :meth:`load` since the last :meth:`clear`.
        """
        slots = self._slots
        if not 0 <= slot < len(slots):
            raise ValueError(f"slot: expected a loaded world's slot in [0, {len(slots) - 1}], got {slot!r}"
                             if slots else f"slot: no world is loaded (got {slot!r})")
        self._active = slots[slot]

    def box_walls(self, slot: int) -> BoxWalls | None:
        """World ``slot``'s walls for compiled code when they are boxes only (the compiled path of
        :meth:`segments_clearance` and :meth:`rays`: the same numbers), else None (meshes, a URDF, no walls).
        Queries and rays made on them are counted by the caller in ``query_count`` and ``ray_count``."""
        self.activate(slot)
        s = self._active
        if s.bodies or s.mesh is not None or s.boxes is None or s.ray_tree is not None or s.pybullet_rays:
            return None
        return BoxWalls(s.boxes, self._windows, self._window_lengths, self._radius, self.margin, s.ray_boxes)

    @property
    def active_slot(self) -> int | None:
        """The slot of the active world (None when no world is loaded)."""
        return None if self._active is None else self._slots.index(self._active)

    @property
    def offset(self) -> tuple:
        """The active world's offset in the client (x, y, z); (0, 0, 0) when none is loaded."""
        return self._active.offset if self._active is not None else (0.0, 0.0, 0.0)

    def _build_mesh_visual(self, verts, faces, order, offset):
        """A mesh as pybullet bodies without collision shapes, for the pictures (queries and rays never
        see them): one body when it fits one shared-memory command (<= _MESH_VERTS vertices and
        _MESH_TRIANGLES triangles), else pieces of consecutive triangles in ``order``."""
        c = self.client
        verts = np.asarray(verts, float)
        faces = np.asarray(faces, np.int64)
        if len(verts) <= _MESH_VERTS and len(faces) <= _MESH_TRIANGLES:
            pieces = [faces]
        else:
            f = faces[order]
            pieces, todo = [], [f[k:k + _MESH_TRIANGLES] for k in range(0, len(f), _MESH_TRIANGLES)]
            while todo:
                piece = todo.pop()
                if len(np.unique(piece)) > _MESH_VERTS:
                    todo += [piece[:len(piece) // 2], piece[len(piece) // 2:]]
                else:
                    pieces.append(piece)
        for piece in pieces:
            used, local = np.unique(piece, return_inverse=True)
            vis = pb.createVisualShape(pb.GEOM_MESH, vertices=verts[used].tolist(), indices=local.reshape(-1).tolist(),
                                       rgbaColor=[0.6, 0.65, 0.7, 1.0], physicsClientId=c)
            if vis < 0:
                raise ValueError("world: pybullet rejected the mesh")
            pb.createMultiBody(0, -1, vis, basePosition=offset, physicsClientId=c)

    # ------------------------------------------------------------------ queries
    def segment_clearance(self, a, b, length: float | None = None, bound: float | None = None) -> float:
        """Clearance of the capsule of radius delta around the segment a -> b in the active world
        (module doc; counted in ``query_count``, not validated: the hot path).

        Parameters
        ----------
        a, b : sequence of float
            3-sequences of Python floats (base frame).
        length : float, optional
            The capsule's length (default: the chain's link length equal to |b - a| to 1e-12, else
            |b - a|; a URDF world's pybullet capsule of that length is created once if the chain has none).
        bound : float, optional
            Report clearances above ``bound`` (in (COLLISION_TOL, margin]) as ``bound``: the boxes' (and a
            URDF's) query is bounded by it, the cheaper the lower, and its distances below it are the
            same. Against meshes the query keeps ``margin`` (their branch and bound depends on the
            starting bound; the value is then capped at ``bound``). Default ``margin``.

        Returns
        -------
        float
            Capped at ``margin`` (or ``bound``); <= COLLISION_TOL collides, negative penetrates.
        """
        if bound is None or bound >= self.margin:
            return self._clearance(a, b, length, self.margin)
        if self._active.mesh is not None:
            return min(self._clearance(a, b, length, self.margin), bound)
        return self._clearance(a, b, length, bound)

    def segments_clearance(self, A, B, bound: float | None = None) -> np.ndarray:
        """:meth:`segment_clearance` of K segments A[k] -> B[k] (K queries, counted), each capsule of the
        chain's link length its own length selects (as without ``length``): one compiled call where the
        active world's walls are boxes only, else one query after the other (meshes, a URDF).

        Parameters
        ----------
        A, B : numpy.ndarray
            (K, 3) float each (base frame; not validated: the hot path).
        bound : float, optional
            As :meth:`segment_clearance`.

        Returns
        -------
        numpy.ndarray
            (K,) float, the same numbers as :meth:`segment_clearance` one by one.
        """
        slot = self._active
        if slot.bodies or slot.mesh is not None:
            seg = self.segment_clearance
            return np.array([seg(a, b, None, bound) for a, b in zip(A.tolist(), B.tolist())], float)
        cap = self.margin if bound is None or bound >= self.margin else bound
        self.query_count += len(A)
        if slot.boxes is None:
            return np.full(len(A), cap)
        A, B = np.ascontiguousarray(A, dtype=np.float64), np.ascontiguousarray(B, dtype=np.float64)
        return segments_clearance(slot.boxes, A, B, self._windows, self._window_lengths, self._radius, cap)

    def segments_collide(self, A, B) -> np.ndarray:
        """(K,) bool: :meth:`segment_collides` of K segments (K queries, counted; as :meth:`segments_clearance`)."""
        return self.segments_clearance(A, B, COLLIDES_MARGIN) <= COLLISION_TOL

    def segment_collides(self, a, b, length: float | None = None) -> bool:
        """Whether that capsule collides (its :meth:`segment_clearance` <= COLLISION_TOL), one query
        (counted), bounded by :data:`COLLIDES_MARGIN` (the same answer: the distances below a bound do not
        depend on it; against meshes the full query, capped).

        Parameters
        ----------
        a, b : sequence of float
            As :meth:`segment_clearance`.
        length : float, optional
            As :meth:`segment_clearance`.

        Returns
        -------
        bool
        """
        return self.segment_clearance(a, b, length, COLLIDES_MARGIN) <= COLLISION_TOL

    def _clearance(self, a, b, length, margin):
        ax, ay, az = a[0], a[1], a[2]
        dx, dy, dz = b[0] - ax, b[1] - ay, b[2] - az
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if length is None:
            # a segment as long as a link (to 1e-12) is that link's capsule: the same number as the
            # link's own query (Problem.check), whatever the rounding of the segment's endpoints
            length = link_length(d, self._windows, self._window_lengths)
        slot = self._active
        self.query_count += 1
        best = margin
        axis = capsule_axis(ax, ay, az, dx, dy, dz, d, length)
        if slot.boxes is not None:
            best = boxes_clearance(slot.boxes, *axis, self._radius, best)
        if slot.bodies:
            body = self._caps_exact.get(length)
            if body is None:
                body = self._capsule_for(length)
            if d > 0.0:
                q = link_quaternion(dx / d, dy / d, dz / d)
            else:
                q = (0.0, 0.0, 0.0, 1.0)
            o = slot.offset
            c = self.client
            pb.resetBasePositionAndOrientation(body, (ax + 0.5 * dx + o[0], ay + 0.5 * dy + o[1], az + 0.5 * dz + o[2]),
                                               q, physicsClientId=c)
            for wb in slot.bodies:
                for pt in pb.getClosestPoints(body, wb, margin, physicsClientId=c):
                    if pt[8] < best:
                        best = pt[8]
        mesh = slot.mesh
        if mesh is not None:
            best = bvh_clearance(mesh.tri, mesh.box, mesh.node, *axis, self._radius, best, MESH_TOL)
        return best

    def link_clearance(self, link: int, a, b) -> float:
        """Clearance of link ``link`` placed from a = O_{link-1} to b = O_link (:meth:`segment_clearance`
        with the capsule of length l_link).

        Parameters
        ----------
        link : int
            1..n.
        a, b : sequence of float
            3-sequences (base frame).

        Returns
        -------
        float
        """
        return self.segment_clearance(a, b, self.chain.lengths[link - 1])

    def check(self, joints) -> Check:
        """Per-link clearance of a configuration in the active world (n queries).

        Parameters
        ----------
        joints : array_like
            (n+1, 3) joint centres O_0..O_n (base frame), every row finite.

        Returns
        -------
        Check
        """
        j = np.asarray(joints, float)
        n = self.chain.n
        if j.shape != (n + 1, 3):
            raise ValueError(f"joints: expected shape ({n + 1}, 3) (joint centres O_0..O_n), got {j.shape}")
        if not np.all(np.isfinite(j)):
            raise ValueError("joints: expected finite values (every joint placed), found NaN or inf")
        rows = j.tolist()
        lengths = self.chain.lengths
        cl = [self.segment_clearance(rows[k], rows[k + 1], lengths[k]) for k in range(n)]
        m = min(cl)
        return Check(np.array(cl), bool(m <= COLLISION_TOL), float(m))

    def rays(self, origins, ends) -> list:
        """Cast rays origin -> end against the active world (counted in ``ray_count``).

        Parameters
        ----------
        origins, ends : sequence of sequence of float
            Equally many 3-sequences (base frame).

        Returns
        -------
        list of float
            Hit fractions along each ray, 1.0 where nothing is hit.
        """
        slot = self._active
        tree, ray_boxes = slot.ray_tree, slot.ray_boxes
        self.ray_count += len(origins)
        got = None
        if tree is not None or ray_boxes is not None:
            fr = np.asarray(origins, float).reshape(-1, 3)
            to = np.asarray(ends, float).reshape(-1, 3)
            if ray_boxes is not None:
                got = boxes_rays(ray_boxes, fr, to)
            if tree is not None:
                hit = bvh_rays(tree.tri, tree.box, tree.node, fr, to)
                got = hit if got is None else np.minimum(got, hit)
            got = got.tolist()
            if not slot.pybullet_rays:
                return got
        o = slot.offset
        if o[0] or o[1] or o[2]:
            fr = [(p[0] + o[0], p[1] + o[1], p[2] + o[2]) for p in origins]
            to = [(p[0] + o[0], p[1] + o[1], p[2] + o[2]) for p in ends]
        else:
            fr, to = origins, ends
        out = pb.rayTestBatch(fr, to, collisionFilterMask=_WORLD_GROUP, physicsClientId=self.client)
        hits = [h[2] if h[0] >= 0 else 1.0 for h in out]
        return hits if got is None else [min(x, y) for x, y in zip(hits, got)]

    # ------------------------------------------------------------------ rendering
    def pose_arm(self, joints, target=None) -> None:
        """Put the link capsules (and the target marker) at a configuration, for rendering.

        Parameters
        ----------
        joints : array_like
            (n+1, 3) joint centres; links with a NaN end are hidden.
        target : array_like, optional
            (3,) where to draw the target marker (hidden when None).
        """
        self._need_open()
        o = self._active.offset if self._active is not None else (0.0, 0.0, 0.0)
        c = self.client
        j = np.asarray(joints, float)
        for k, body in enumerate(self.link_body):
            a, b = j[k], j[k + 1]
            if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                pb.resetBasePositionAndOrientation(body, [0, 0, -1000], [0, 0, 0, 1], physicsClientId=c)
                continue
            d = b - a
            dn = float(np.linalg.norm(d))
            q = link_quaternion(*(d / dn)) if dn > 0 else (0, 0, 0, 1)
            mid = (a + b) / 2 + np.asarray(o)
            pb.resetBasePositionAndOrientation(body, mid.tolist(), q, physicsClientId=c)
        if self._marker is not None:
            pos = [0, 0, -1000] if target is None else (np.asarray(target, float) + np.asarray(o)).tolist()
            pb.resetBasePositionAndOrientation(self._marker, pos, [0, 0, 0, 1], physicsClientId=c)
            pb.resetBasePositionAndOrientation(self._base_marker, list(o), [0, 0, 0, 1], physicsClientId=c)

    def camera_image(self, eye, look_at, up, width: int, height: int, fov: float = 45.0) -> np.ndarray:
        """An image of the active world from the TinyRenderer (headless).

        Parameters
        ----------
        eye, look_at, up : array_like
            (3,) camera position, the point it looks at, its up direction (base frame).
        width, height : int
            Image size in pixels.
        fov : float
            Vertical field of view (degrees).

        Returns
        -------
        numpy.ndarray
            (height, width, 3) uint8 RGB.
        """
        self._need_open()
        o = np.asarray(self.offset)
        view = pb.computeViewMatrix((np.asarray(eye) + o).tolist(), (np.asarray(look_at) + o).tolist(),
                                    list(up), physicsClientId=self.client)
        proj = pb.computeProjectionMatrixFOV(fov, width / height, 0.05, 100.0, physicsClientId=self.client)
        img = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                lightDirection=[0.3, -0.5, 1.0], shadow=0, physicsClientId=self.client)
        rgba = np.asarray(img[2], dtype=np.uint8).reshape(height, width, 4)
        return np.ascontiguousarray(rgba[..., :3])
