"""gsj_env.sim: pybullet clearances against analytic distances, rays, counters, lifecycle."""

import math
import os

import numpy as np
import pytest

from gsj_env.meshbvh import MESH_TOL
from gsj_env.sim import Sim
from gsj_env.worlds import World
from gsj_env.worlds.boxgeom import capsule_clearance, matrix_to_quat, segment_box_distance
from gsj_env.worlds.tunnel import tube_boxes

DELTA = 0.2


def frame_along(d):
    d = np.asarray(d, float) / np.linalg.norm(d)
    a = np.array([1.0, 0, 0]) if abs(d[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(d, a)
    u /= np.linalg.norm(u)
    return d, u, np.cross(d, u)


def pipe_world(axis, radius=0.45, sides=12, length=8.0, as_mesh=False):
    """A straight polygonal pipe of box tiles (or of their triangles) around the line t * axis."""
    t, u, v = frame_along(axis)
    boxes, groups, normals = tube_boxes(np.zeros((1, 3)), t[None], u[None], v[None], np.array([radius]),
                                        np.array([length / 2]), sides, 0.08)
    tgt = np.eye(4)
    if as_mesh:
        w = World("pipe-mesh", tgt, boxes=boxes, groups=groups)
        V, F = w.triangles()
        return World("pipe-mesh", tgt, meshes=((V, F),)), normals, t
    return World("pipe", tgt, boxes=boxes, groups=groups), normals, t


def pipe_clearance(a, b, normals, radius):
    """Analytic: inside a convex prism the distance to the wall is min_j (R - x . n_j), linear along a
    segment in each j, so its minimum is at an end point."""
    return min(radius - float(np.dot(p, n)) for p in (a, b) for n in normals) - DELTA


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 1, 1), (0.3, -1, 0.2)])
@pytest.mark.parametrize("as_mesh", [False, True])
def test_capsule_in_straight_pipe(chain, axis, as_mesh):
    world, normals, t = pipe_world(axis, as_mesh=as_mesh)
    sim = Sim(chain, margin=0.3)
    try:
        sim.load(world)
        rng = np.random.default_rng(0)
        _, u, v = frame_along(axis)
        errs = []
        for _ in range(60):
            centre = rng.uniform(-0.22, 0.22) * u + rng.uniform(-0.22, 0.22) * v + rng.uniform(-1, 1) * t
            d = t + rng.uniform(-0.3, 0.3) * u + rng.uniform(-0.3, 0.3) * v
            d /= np.linalg.norm(d)
            a, b = centre - 0.5 * d, centre + 0.5 * d
            ref = pipe_clearance(a, b, normals, 0.45)
            got = sim.segment_clearance(a.tolist(), b.tolist())
            if as_mesh and ref > -DELTA:       # the axis inside: the exact distance less the radius
                want = min(ref, 0.3)             # meshes (gsj_env.meshbvh): within MESH_TOL below, never above
                assert want - MESH_TOL - 1e-9 <= got <= want + 1e-9
                if ref > 0:
                    errs.append(max(want - got - MESH_TOL, 0.0))
            elif ref >= 0.3:
                assert got == pytest.approx(0.3)
            elif ref > 0:
                errs.append(abs(got - ref))
            else:                       # penetration: negative, about the depth
                assert got <= 0.0 and abs(got - ref) < 0.02
        assert len(errs) > 20
        assert max(errs) < 1e-6          # box faces are exact, meshes within MESH_TOL below
    finally:
        sim.close()


def test_capsule_near_a_box(chain):
    """A capsule above a box face (distance = gap - delta), beside an edge and off a corner (point to
    segment distances), against pybullet and the numpy golden-section distance."""
    half = np.array([0.5, 0.3, 0.2])
    rot = np.array([[math.cos(0.4), -math.sin(0.4), 0], [math.sin(0.4), math.cos(0.4), 0], [0, 0, 1]])
    centre = np.array([0.3, -0.2, 1.0])
    box = np.concatenate([half, centre, matrix_to_quat(rot[None])[0]])
    world = World("box", np.eye(4), boxes=box[None], groups=np.array([0]))
    loc = lambda p: centre + rot @ np.asarray(p, float)  # noqa: E731
    cases = []
    # parallel to the top face, inside its x-y extent: gap 0.35 above z = +hz (exact)
    cases.append((loc([-0.3, 0.0, 0.2 + 0.35]), loc([0.3, 0.1, 0.2 + 0.35]), 0.35, 0.0))
    # a segment parallel to z beside the +x face: gap 0.3 (exact)
    cases.append((loc([0.5 + 0.3, 0.0, -0.1]), loc([0.5 + 0.3, 0.0, 0.1]), 0.3, 0.0))
    # off the corner (+hx, +hy, +hz) along the diagonal: distance = |p - corner| for the nearest point
    corner = np.array([0.5, 0.3, 0.2])
    dirn = np.array([1.0, 1.0, 1.0]) / math.sqrt(3)
    perp = np.cross(dirn, [0, 0, 1.0])
    perp /= np.linalg.norm(perp)
    p0 = corner + 0.45 * dirn
    # pybullet rounds box corners by its 0.001 collision margin: (sqrt(3) - 1) * 0.001 further
    cases.append((loc(p0 - 0.4 * perp), loc(p0 + 0.4 * perp), 0.45, (math.sqrt(3) - 1) * 1e-3))
    sim = Sim(chain, margin=0.6)
    try:
        sim.load(world)
        for a, b, gap, rounding in cases:
            got = sim.segment_clearance(a.tolist(), b.tolist())
            assert got == pytest.approx(gap - DELTA + rounding, abs=1e-6)
            num = float(segment_box_distance(a[None], b[None], box[None]).min()) - DELTA
            assert num == pytest.approx(gap - DELTA, abs=1e-9)
        # far away: the margin
        assert sim.segment_clearance([5, 5, 5], [5, 5, 6]) == pytest.approx(0.6)
    finally:
        sim.close()


def test_check_matches_numpy_on_generated_worlds(chain):
    """check(): per-link clearances of the witness (and perturbed configurations) equal the exact numpy
    capsule-box clearances (independent code) up to pybullet's edge rounding."""
    from gsj_env.worlds import generate
    sim = Sim(chain, margin=0.25)
    try:
        for k in range(3):
            w = generate("hard", k, "heldout-hard")
            sim.clear()
            sim.load(w)
            chk = sim.check(w.witness)
            ref = np.minimum(capsule_clearance(w.witness, w.boxes, DELTA), 0.25)
            # exact but for pybullet's rounding of box edges (radius 0.001): never below the exact value,
            # at most (sqrt 3 - 1) * 0.001 above it
            assert np.all(chk.clearance - ref >= -1e-9) and np.all(chk.clearance - ref <= 7.4e-4)
            assert not chk.collides and chk.min_clearance == pytest.approx(chk.clearance.min())
            bad = w.witness.copy()
            bad[1:] += np.array([0.3, 0.0, 0.0])      # shifted sideways into a wall (not a valid arm; just a test)
            chk2 = sim.check(bad)
            ref2 = np.minimum(capsule_clearance(bad, w.boxes, DELTA), 0.25)
            ok = ref2 > 0
            dev = chk2.clearance[ok] - ref2[ok]
            assert np.all(dev >= -1e-9) and np.all(dev <= 7.4e-4)
            assert np.all(chk2.clearance[~ok] <= 7.4e-4)
            assert chk2.collides
    finally:
        sim.close()


@pytest.mark.parametrize("as_mesh", [False, True])
def test_rays_hit_the_pipe_wall(chain, as_mesh):
    world, normals, t = pipe_world((0, 0, 1), radius=0.45, sides=12, as_mesh=as_mesh)
    sim = Sim(chain)
    try:
        sim.load(world)
        _, u, v = frame_along((0, 0, 1))
        origins, ends, expect = [], [], []
        for k in range(24):
            ang = 2 * math.pi * k / 24
            d = math.cos(ang) * u + math.sin(ang) * v
            hit = min(0.45 / float(np.dot(d, n)) for n in normals if np.dot(d, n) > 1e-9)
            origins.append((0.0, 0.0, 1.0))
            ends.append(tuple(np.array([0, 0, 1.0]) + 1.0 * d))
            expect.append(hit)
        got = sim.rays(origins, ends)
        assert np.allclose(got, expect, atol=1e-6)
        assert sim.ray_count == 24
        # a ray along the axis leaves through no wall within 1.0
        assert sim.rays([(0, 0, 1.0)], [(0, 0, 2.0)]) == [1.0]
    finally:
        sim.close()


def _quat_matrix(q):
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def slab_fractions(boxes, origins, ends):
    """The first hit of each ray with the oriented boxes, by the slab test in each box's frame (origins
    outside every box)."""
    out = np.ones(len(origins))
    for b in np.asarray(boxes, float):
        R = _quat_matrix(b[6:10])
        o = (origins - b[3:6]) @ R                 # R^T (p - c), row by row
        d = (ends - origins) @ R
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-b[0:3] - o) / d, (b[0:3] - o) / d
        lo = np.where(d == 0, np.where(np.abs(o) <= b[0:3], -np.inf, np.inf), np.minimum(t1, t2)).max(axis=1)
        hi = np.where(d == 0, np.where(np.abs(o) <= b[0:3], np.inf, -np.inf), np.maximum(t1, t2)).min(axis=1)
        hit = (lo <= hi) & (lo >= 0) & (lo <= 1)
        out[hit] = np.minimum(out[hit], lo[hit])
    return out


def test_rays_against_boxes_are_the_exact_boxes(chain):
    """A procedural world's rays are the slab tests of its boxes (module doc, gsj_env.boxes.boxes_rays): the
    first hits of the exact oriented boxes by an independent (numpy) slab test, from points of the witness
    outward."""
    from gsj_env import worlds

    w = worlds.suite("heldout-hard")[3]
    sim = Sim(chain)
    try:
        sim.load(w)
        rng = np.random.default_rng(0)
        o = w.witness[rng.integers(1, len(w.witness) - 1, 300)]
        e = o + 1.5 * rng.normal(size=(300, 3))
        got = np.array(sim.rays(o.tolist(), e.tolist()))
        want = slab_fractions(w.boxes, o, e)
        assert np.mean(want < 1) > 0.5 and sim.ray_count == 300
        np.testing.assert_allclose(got, want, atol=1e-9)
    finally:
        sim.close()


@pytest.mark.parametrize("as_mesh", [False, True])
def test_segment_collides_is_the_clearance_test(chain, as_mesh):
    """Sim.segment_collides: the verdict of segment_clearance <= COLLISION_TOL on links all over a pipe
    (touching, penetrating, clear), one query each; a bounded clearance is the clearance capped."""
    from gsj_env.sim import COLLIDES_MARGIN, COLLISION_TOL

    world, _, t = pipe_world((0.3, -1, 0.2), as_mesh=as_mesh)
    sim = Sim(chain)
    try:
        sim.load(world)
        rng = np.random.default_rng(1)
        verdicts = []
        for _ in range(300):
            a = rng.uniform(-0.25, 0.25, 3) + t * rng.uniform(-3, 3)
            b = a + 0.5 * t + rng.normal(size=3) * 0.1
            q = sim.query_count
            hit = sim.segment_collides(a.tolist(), b.tolist())
            assert sim.query_count == q + 1 and isinstance(hit, bool)
            c = sim.segment_clearance(a.tolist(), b.tolist())
            assert hit == (c <= COLLISION_TOL)
            assert sim.segment_clearance(a.tolist(), b.tolist(), None, 0.05) == min(c, 0.05)   # bounded
            verdicts.append(hit)
        assert 0.2 < np.mean(verdicts) < 0.8
        assert COLLISION_TOL < COLLIDES_MARGIN < sim.margin
    finally:
        sim.close()


def test_counters_and_validation(chain):
    world, _, _ = pipe_world((0, 0, 1))
    sim = Sim(chain)
    try:
        sim.load(world)
        j = np.zeros((6, 3))
        j[:, 2] = np.arange(6) - 2.5
        c0 = sim.query_count
        sim.check(j)
        assert sim.query_count == c0 + 5
        with pytest.raises(ValueError, match="joints"):
            sim.check(np.zeros((5, 3)))
        with pytest.raises(ValueError, match="joints"):
            sim.check(np.full((6, 3), np.nan))
    finally:
        sim.close()
    with pytest.raises(ValueError, match="margin"):
        Sim(chain, margin=0.0)


def test_close_twice_and_clear(chain):
    import pybullet as pb
    sim = Sim(chain)
    world, _, _ = pipe_world((0, 0, 1))
    sim.load(world)
    sim.rays([(0, 0, 0)], [(0, 0, 1)])
    cids = (sim.client,)
    sim.clear()
    assert sim.n_loaded == 0
    sim.close()
    sim.close()
    assert sim.closed
    for cid in cids:
        assert not pb.getConnectionInfo(physicsClientId=cid)["isConnected"]


def _rss_mb():
    with open(f"/proc/{os.getpid()}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")
def test_sim_cycles_do_not_leak(chain):
    """Worlds loaded and cleared repeatedly inside one Sim (resetSimulation frees the shapes)."""
    from gsj_env.worlds import generate
    w = generate("train", 1, "heldout")
    sim = Sim(chain)
    try:
        for _ in range(20):
            sim.load(w)
            sim.clear()
        base = _rss_mb()
        for _ in range(100):
            sim.load(w)
            sim.check(w.witness)
            sim.rays([(0, 0, 0.5)], [(0, 0, 1.5)])
            sim.clear()
        assert _rss_mb() - base < 20.0
    finally:
        sim.close()


def test_clear_resets_pybullet_only_when_a_world_went_into_it(chain, tmp_path):
    """Box worlds of a Sim that is not visual live outside pybullet: clear() drops them without a
    resetSimulation (pybullet's body count stays the arm's); a URDF world's bodies are freed as before.
    Either way the answers are those of a fresh Sim."""
    import pybullet as pb
    from gsj_env.worlds import generate, load_world
    from gsj_core import forward
    worlds = [generate("train", k, "heldout") for k in range(3)]
    sim = Sim(chain)
    try:
        arm_bodies = pb.getNumBodies(physicsClientId=sim.client)
        for w in worlds:
            sim.clear()
            sim.load(w)
            assert pb.getNumBodies(physicsClientId=sim.client) == arm_bodies
            fresh = Sim(chain)
            try:
                fresh.load(w)
                assert np.array_equal(sim.check(w.witness).clearance, fresh.check(w.witness).clearance)
                ray = ([(0.0, 0.0, 0.5)], [(0.3, 0.2, 3.0)])
                assert sim.rays(*ray) == fresh.rays(*ray)
            finally:
                fresh.close()
        urdf = tmp_path / "walls.urdf"
        urdf.write_text('<?xml version="1.0"?><robot name="w"><link name="b"><collision><origin xyz="0.6 0 2.5"/>'
                        '<geometry><box size="0.2 2 6"/></geometry></collision></link></robot>')
        straight = forward(chain, np.zeros(5), np.zeros(5))
        uw = load_world(urdf, straight[-1], chain)
        sim.clear()
        sim.load(uw)
        assert pb.getNumBodies(physicsClientId=sim.client) == arm_bodies + 1
        joints = straight[:, :3, 3]
        got = sim.check(joints).clearance
        sim.clear()                                        # the URDF's body freed, the arm rebuilt
        assert pb.getNumBodies(physicsClientId=sim.client) == arm_bodies
        sim.load(uw)
        assert np.array_equal(sim.check(joints).clearance, got)
    finally:
        sim.close()


@pytest.mark.parametrize("as_mesh", [False, True])
def test_segments_clearance_is_segment_clearance_one_by_one(chain, as_mesh):
    """The batched queries give the numbers of the one-by-one ones, to the bit: segments of a link's
    length (to 1e-12, on both sides of the rounding window that selects the link's capsule), longer and
    shorter ones, bounded or not, the collision test too; K queries counted. Against a mesh world the
    batch is the one-by-one path itself."""
    import math
    from gsj_env.boxes import length_windows
    from gsj_env.worlds import generate
    w = generate("hard", 2, "heldout")
    if as_mesh:
        from gsj_env.worlds import World
        V, F = w.triangles()
        w = World(name="mesh", target=w.target, meshes=[(V, F)], chain=chain)
    sim = Sim(chain)
    try:
        sim.load(w)
        rng = np.random.default_rng(1)
        base = w.witness if not as_mesh else generate("hard", 2, "heldout").witness
        A = base[rng.integers(0, len(base) - 1, 120)] + rng.normal(0.0, 0.05, (120, 3))
        u = rng.normal(size=(120, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        L = float(chain.lengths[0])
        (lo, hi), = length_windows([L])[0]
        lengths = np.concatenate([np.full(40, L), rng.uniform(0.2, 1.5, 40), np.full(10, 0.0),
                                  [lo, hi, math.nextafter(lo, 0.0), math.nextafter(hi, 9.0)] * 7 + [L, L]])
        B = A + lengths[:, None] * u
        for bound in (None, 0.1, 0.01):
            q = sim.query_count
            got = sim.segments_clearance(A, B, bound)
            assert sim.query_count - q == len(A)
            want = np.array([sim.segment_clearance(a, b, None, bound) for a, b in zip(A.tolist(), B.tolist())])
            assert np.array_equal(got, want)
        assert (got < 0.01).any() and (got == 0.01).any()
        hits = sim.segments_collide(A, B)
        assert np.array_equal(hits, [sim.segment_collides(a, b) for a, b in zip(A.tolist(), B.tolist())])
        assert hits.any() and not hits.all()
    finally:
        sim.close()


@pytest.mark.parametrize("kind", ["boxes", "mesh", "urdf", "visual"])
def test_rays_take_arrays_as_lists(chain, kind, tmp_path):
    """Sim.rays gives the same hits for (K, 3) arrays as for lists of 3-tuples (the observations pass
    arrays) in every kind of world: boxes alone, a mesh, a URDF (pybullet's rays) and a visual Sim (boxes
    in pybullet too); and some rays hit."""
    from gsj_core import forward
    from gsj_env.worlds import generate, load_world

    if kind == "mesh":
        world = pipe_world((0, 0, 1), as_mesh=True)[0]
    elif kind == "urdf":
        urdf = tmp_path / "walls.urdf"
        urdf.write_text('<?xml version="1.0"?><robot name="w"><link name="b"><collision><origin xyz="0.6 0 2.5"/>'
                        '<geometry><box size="0.2 2 6"/></geometry></collision></link></robot>')
        world = load_world(urdf, forward(chain, np.zeros(5), np.zeros(5))[-1], chain)
    else:
        world = generate("train", 0, "heldout")
    sim = Sim(chain, visual=kind == "visual")
    try:
        sim.load(world)
        rng = np.random.default_rng(1)
        o = np.tile([0.0, 0.0, 1.0], (40, 1)) + 0.05 * rng.normal(size=(40, 3))
        e = o + 1.5 * rng.normal(size=(40, 3))
        want = sim.rays([tuple(p) for p in o.tolist()], [tuple(p) for p in e.tolist()])
        got = sim.rays(o, e)
        assert got == want and any(h < 1.0 for h in want)
    finally:
        sim.close()
