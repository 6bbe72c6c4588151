"""gsj_env.boxes: the capsule-box clearance in numba against pybullet's getClosestPoints (the answer it
replaces), against analytic distances, and its penetration depth against a brute-force minimum over
directions."""

import math

import numpy as np
import pybullet as pb
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_env.boxes import BOX_MARGIN, boxes_clearance, pack_boxes, segment_box_depth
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
