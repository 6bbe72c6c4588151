"""gsj_env.boxes: the capsule-box clearance in numba against pybullet's getClosestPoints (the answer it
replaces), against analytic distances, and its penetration depth against a brute-force minimum over
directions."""

import math

import numpy as np
import pybullet as pb
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_env.boxes import BOX_MARGIN, boxes_clearance, boxes_rays, pack_boxes, segment_box_depth
from gsj_env.geometry import link_quaternion
from gsj_env.sim import Sim


def _random_quaternion(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


class _Bullet:
    """A bare pybullet client: one box, one capsule, getClosestPoints (the reference)."""

    def __init__(self):
        self.c = pb.connect(pb.DIRECT)

    def clearance(self, box, a, b, radius, margin=2.0):
        c = self.c
        pb.resetSimulation(physicsClientId=c)
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=box[0:3].tolist(), physicsClientId=c)
        body = pb.createMultiBody(0, shape, basePosition=box[3:6].tolist(), baseOrientation=box[6:10].tolist(),
                                  physicsClientId=c)
        d = np.asarray(b, float) - np.asarray(a, float)
        length = float(np.linalg.norm(d))
        cap = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=radius, height=length, physicsClientId=c)
        cb = pb.createMultiBody(0, cap, physicsClientId=c)
        u = d / length
        pb.resetBasePositionAndOrientation(cb, (np.asarray(a, float) + 0.5 * d).tolist(),
                                           link_quaternion(*u), physicsClientId=c)
        pts = pb.getClosestPoints(cb, body, margin, physicsClientId=c)
        return min([p[8] for p in pts], default=margin)

    def close(self):
        pb.disconnect(physicsClientId=self.c)


@pytest.fixture(scope="module")
def bullet():
    b = _Bullet()
    yield b
    b.close()


def _ours(box, a, b, radius, cap=2.0):
    return boxes_clearance(pack_boxes(box[None]), *map(float, a), *map(float, b), radius, cap)


def test_analytic_face_edge_corner():
    """Above a face: the gap less the radius. Beside an edge and off a corner: pybullet's rounding by
    BOX_MARGIN, (sqrt 2 - 1) and (sqrt 3 - 1) times it further."""
    r = 0.1
    box = np.array([0.5, 0.4, 0.3, 0.2, -0.1, 1.0, 0.0, 0.0, 0.0, 1.0])
    c = box[3:6]
    for g in (0.3, 0.05, 0.002):
        got = _ours(box, c + [-0.2, 0.0, 0.3 + r + g], c + [0.2, 0.1, 0.3 + r + g], r)
        assert got == pytest.approx(g, abs=1e-12)
        s = (r + g) / math.sqrt(2)                       # a segment along y beside the edge x = hx, z = hz
        got = _ours(box, c + [0.5 + s, -0.2, 0.3 + s], c + [0.5 + s, 0.2, 0.3 + s], r)
        assert got == pytest.approx(g + (math.sqrt(2) - 1) * BOX_MARGIN, abs=1e-12)
        u = np.array([1.0, 1.0, 1.0]) / math.sqrt(3)   # along the diagonal, off the corner
        p = c + [0.5, 0.4, 0.3] + (r + g) * u
        got = _ours(box, p, p + 0.7 * u, r)
        assert got == pytest.approx(g + (math.sqrt(3) - 1) * BOX_MARGIN, abs=1e-12)
    # far away: the cap; the axis through the centre: minus (the depth to the nearest face + margin + radius)
    assert _ours(box, c + [5, 5, 5], c + [5, 5, 6], r, cap=0.25) == 0.25
    got = _ours(box, c + [-0.1, 0.0, 0.0], c + [0.1, 0.0, 0.0], r)
    assert got == pytest.approx(-(0.3 - BOX_MARGIN) - BOX_MARGIN - r, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_equals_pybullet_outside_the_shrunk_box(bullet, seed):
    """Random rotated boxes and capsules near them (clear, touching, overlapping but with the axis outside
    the shrunk box): pybullet's number to 1e-12, capped the same way."""
    rng = np.random.default_rng(seed)
    half = rng.uniform(0.01, 1.0, 3)
    box = np.concatenate([half, rng.uniform(-1, 1, 3), _random_quaternion(rng)])
    radius = rng.uniform(0.02, 0.3)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    centre = box[3:6] + rng.normal(size=3) * (np.linalg.norm(half) + radius)
    length = rng.uniform(0.05, 1.5)
    a, b = centre - 0.5 * length * u, centre + 0.5 * length * u
    ours = _ours(box, a, b, radius)
    if ours < -radius - BOX_MARGIN:
        return                                      # the axis is inside: test_depth_is_the_least_translation
    assert ours == pytest.approx(bullet.clearance(box, a, b, radius), abs=1e-12)
    cap = rng.uniform(0.01, 0.5)
    assert _ours(box, a, b, radius, cap) == min(ours, cap)


def test_depth_is_the_least_translation(bullet):
    """Where the axis meets the shrunk box: the depth equals a brute-force minimum of the separating
    translation over 200,000 directions (from below: the true minimum is at most the sampled one), and
    pybullet's EPA depth on most configurations (it returns less on a few: never more than this)."""
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(200_000, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    agree = 0
    for _ in range(60):
        h = rng.uniform(0.05, 1.0, 3)
        length = rng.uniform(0.2, 1.5)
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        a = rng.uniform(-1, 1, 3) * h - 0.5 * length * u
        d = length * u
        got = segment_box_depth(*a, *d, *h)
        s0, s1 = dirs @ a, dirs @ (a + d)
        sep = np.minimum(np.maximum(s0, s1) + np.abs(dirs) @ h, np.abs(dirs) @ h - np.minimum(s0, s1))
        assert 0.0 <= got <= sep.min() + 1e-12 and sep.min() - got < 5e-3
        box = np.concatenate([h + BOX_MARGIN, [0, 0, 0, 0, 0, 0, 1.0]])
        ref = bullet.clearance(box, a, a + d, 0.1)
        ours = _ours(box, a, a + d, 0.1)
        assert ours == pytest.approx(-got - BOX_MARGIN - 0.1, abs=1e-12)
        assert ref >= ours - 1e-9                   # EPA never reports a deeper penetration
        agree += abs(ref - ours) < 1e-9
    assert agree >= 55


def test_sim_queries_equal_pybullet_on_generated_worlds(chain):
    """The Sim's clearances on a procedural world (every box, rotated, grouped in compounds) equal those of
    a pybullet client holding the same boxes, on links along the witness shifted at random; bounded
    queries and the collision test agree."""
    from gsj_env.sim import COLLISION_TOL
    from gsj_env.worlds import generate

    w = generate("hard", 3, "heldout-hard")
    c = pb.connect(pb.DIRECT)
    sim = Sim(chain, margin=0.25)
    try:
        bodies = []
        for bx in np.asarray(w.boxes, float):
            s = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=bx[0:3].tolist(), physicsClientId=c)
            bodies.append(pb.createMultiBody(0, s, basePosition=bx[3:6].tolist(), baseOrientation=bx[6:10].tolist(),
                                             physicsClientId=c))
        length = float(chain.lengths[0])
        shape = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=chain.link_radius, height=length, physicsClientId=c)
        cap = pb.createMultiBody(0, shape, physicsClientId=c)
        sim.load(w)
        rng = np.random.default_rng(3)
        W = np.asarray(w.witness, float)
        hits = 0
        for _ in range(400):
            k = rng.integers(len(W) - 1)
            a = W[k] + rng.normal(0, 0.08, 3)
            u = W[k + 1] + rng.normal(0, 0.08, 3) - a
            u /= np.linalg.norm(u)
            b = a + length * u
            pb.resetBasePositionAndOrientation(cap, (0.5 * (a + b)).tolist(), link_quaternion(*u), physicsClientId=c)
            ref = min([p[8] for bd in bodies for p in pb.getClosestPoints(cap, bd, 0.25, physicsClientId=c)],
                      default=0.25)
            got = sim.segment_clearance(a.tolist(), b.tolist(), length)
            if ref > -chain.link_radius:            # the axis outside every shrunk box
                assert got == pytest.approx(ref, abs=1e-12)
            assert sim.segment_collides(a.tolist(), b.tolist(), length) == (ref <= COLLISION_TOL)
            assert sim.segment_clearance(a.tolist(), b.tolist(), length, 0.05) == min(got, 0.05)
            hits += ref <= COLLISION_TOL
        assert 40 < hits < 360
    finally:
        sim.close()
        pb.disconnect(physicsClientId=c)


def test_pack_boxes_rejects_bad_boxes():
    with pytest.raises(ValueError, match=r"boxes: expected shape \(K, 10\)"):
        pack_boxes(np.zeros((3, 9)))
    with pytest.raises(ValueError, match="boxes: every half extent must be >= 0.001"):
        pack_boxes(np.array([[0.5, 0.0005, 0.5, 0, 0, 0, 0, 0, 0, 1.0]]))


# ------------------------------------------------------------------------------------------- rays
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_boxes_rays_are_the_box_triangles_hits(seed, random_boxes):
    """The slab test against the tree of the same boxes' 12 triangles each (World.triangles' faces)."""
    from gsj_env.meshbvh import build_bvh
    from gsj_env.meshrays import bvh_rays
    from gsj_env.worlds.boxgeom import box_triangles
    rng = np.random.default_rng(seed)
    boxes = random_boxes(rng, int(rng.integers(1, 15)))
    origins = rng.uniform(-2.0, 2.0, (30, 3))
    ends = origins + rng.normal(0.0, 1.5, (30, 3))
    origins[:3] = boxes[0, 3:6]                    # from a box's centre: the hit is where the ray leaves it
    ends[3] = origins[3]                           # a ray of length 0 meets nothing
    tree = build_bvh(*box_triangles(boxes))
    want = bvh_rays(tree.tri, tree.box, tree.node, origins, ends)
    got = boxes_rays(pack_boxes(boxes), origins, ends)
    assert got[3] == 1.0
    assert np.allclose(got, want, rtol=0.0, atol=1e-12)


def test_boxes_rays_analytic():
    box = np.array([[0.5, 0.25, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    pk = pack_boxes(box)
    o = np.array([[-2.0, 0.0, 0.0], [0.0, 0.0, 0.0], [-2.0, 0.3, 0.0], [-2.0, 0.0, 0.0], [0.0, -3.0, 0.5]])
    e = np.array([[2.0, 0.0, 0.0], [0.0, 0.0, 4.0], [2.0, 0.3, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.5]])
    got = boxes_rays(pk, o, e)
    assert got[0] == pytest.approx(1.5 / 4.0, abs=1e-15)       # enters the x face at x = -0.5
    assert got[1] == pytest.approx(1.0 / 4.0, abs=1e-15)       # from inside: leaves the z face at z = 1
    assert got[2] == 1.0                                       # parallel to the y slab, outside it
    assert got[3] == 1.0                                       # stops short of the box
    assert got[4] == pytest.approx(2.75 / 4.0, abs=1e-15)      # the y face at y = -0.25
    q = np.array([0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)])   # 45 deg about z
    diamond = np.array([[0.5, 0.5, 0.5, 0.0, 0.0, 0.0, *q]])
    hit = boxes_rays(pack_boxes(diamond), np.array([[-2.0, 0.0, 0.0]]), np.array([[2.0, 0.0, 0.0]]))
    assert hit[0] == pytest.approx((2.0 - 0.5 * math.sqrt(2.0)) / 4.0, abs=1e-15)   # the corner at x = -sqrt(2)/2


def test_boxes_rays_against_pybullet(random_boxes):
    """pybullet's rayTestBatch on its own boxes: equal away from the edges its 0.001 margin rounds."""
    rng = np.random.default_rng(5)
    boxes = random_boxes(rng, 8)
    c = pb.connect(pb.DIRECT)
    try:
        for b in boxes:
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=b[0:3].tolist(), physicsClientId=c)
            pb.createMultiBody(0, shape, basePosition=b[3:6].tolist(), baseOrientation=b[6:10].tolist(),
                               physicsClientId=c)
        origins = rng.uniform(-2.5, 2.5, (400, 3))
        aim = boxes[rng.integers(0, len(boxes), 400), 3:6] + rng.normal(0.0, 0.4, (400, 3))   # most hit a box
        ends = origins + 1.5 * (aim - origins)
        got = boxes_rays(pack_boxes(boxes), origins, ends)
        ref = np.array([h[2] if h[0] >= 0 else 1.0
                        for h in pb.rayTestBatch(origins.tolist(), ends.tolist(), physicsClientId=c)])
    finally:
        pb.disconnect(c)
    # pybullet casts from a box's inside outwards as a miss; compare the rays that start outside every box
    from gsj_env.worlds.boxgeom import point_box_distance
    outside = point_box_distance(origins, boxes).min(axis=1) > 1e-3
    length = np.linalg.norm(ends - origins, axis=1)
    diff = np.abs(got - ref)[outside] * length[outside]
    assert outside.sum() > 300 and (got[outside] < 1.0).sum() > 50
    assert np.all(diff < 2e-3)                            # the rounded edges and corners (0.001 margin)
    assert np.median(diff) < 1e-9


@settings(max_examples=200, deadline=None)
@given(length=st.floats(0.05, 5.0), steps=st.integers(-3000, 3000), scale=st.sampled_from([1e-16, 1e-15, 1e-13]))
def test_link_length_is_the_rounding_rule(length, steps, scale):
    """link_length over length_windows picks a link's length exactly where the segment's own length rounds
    to it at 12 decimals (gsj_env.sim's rule), the first of lengths that round alike, else keeps d."""
    import math

    from gsj_env.boxes import length_windows, link_length
    lengths = [length, 1.0, length + 1e-14]              # the third rounds like the first: the first wins
    windows, selected = length_windows(lengths)
    d = length + steps * scale * length
    want = {}
    for x in lengths:
        want.setdefault(round(x, 12), x)
    assert link_length(d, windows, selected) == want.get(round(d, 12), d)
    lo, hi = (float(x) for x in windows[0])            # Python's round (numpy's float64 rounds otherwise)
    assert round(lo, 12) == round(hi, 12) == round(length, 12)
    assert round(math.nextafter(lo, 0.0), 12) != round(length, 12) != round(math.nextafter(hi, 9.0), 12)
