"""Dense meshes as leaves (gsj_env.meshleaves): the split covers every triangle once, the bounds never
exceed the true distance, and the Sim's branch and bound returns the whole mesh's clearance exactly
(against the same walls triangulated coarsely, below the leaf threshold, and against the analytic
distance inside a straight polygonal prism)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain
from gsj_env.meshleaves import LEAF_TRIANGLES, segment_leaf_bounds, split_leaves
from gsj_env.sim import Sim
from gsj_env.worlds.world import World

SIDES, APOTHEM_R, Z0, Z1 = 24, 0.55, -0.5, 5.5


def prism(rings):
    """An open straight prism of SIDES sides (circumradius APOTHEM_R) along z, ``rings`` rings."""
    a = 2 * np.pi * np.arange(SIDES) / SIDES
    z = np.linspace(Z0, Z1, rings)
    V = np.stack([np.broadcast_to(APOTHEM_R * np.cos(a), (rings, SIDES)),
                  np.broadcast_to(APOTHEM_R * np.sin(a), (rings, SIDES)),
                  np.broadcast_to(z[:, None], (rings, SIDES))], -1).reshape(-1, 3)
    idx = np.arange(rings * SIDES).reshape(rings, SIDES)
    a0, a1, b0, b1 = idx[:-1], np.roll(idx[:-1], -1, 1), idx[1:], np.roll(idx[1:], -1, 1)
    F = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])
    return V, F


def analytic(a, b, radius):
    """Clearance of a capsule inside the prism (far from its ends): least distance of the segment to the
    side planes (inside a convex prism, the distance to its side is the least plane distance; linear along
    the segment, so at an end) minus the capsule's radius."""
    ang = 2 * np.pi * (np.arange(SIDES) + 0.5) / SIDES
    n = np.stack([np.cos(ang), np.sin(ang), np.zeros(SIDES)], 1)
    apothem = APOTHEM_R * np.cos(np.pi / SIDES)
    return float(np.min(apothem - np.maximum(n @ np.asarray(a), n @ np.asarray(b)))) - radius


def test_split_covers_every_triangle_once_and_bounds_hold():
    V, F = prism(400)
    leaves = split_leaves(V, F)
    assert len(leaves) > 1
    sizes = [len(f) for f in leaves.faces]
    assert max(sizes) <= LEAF_TRIANGLES and sum(sizes) == len(F)
    seen = np.sort(np.concatenate([f.view([("", f.dtype)] * 3).ravel() for f in leaves.faces]))
    assert np.array_equal(seen, np.sort(F.copy().view([("", F.dtype)] * 3).ravel()))
    for k, lf in enumerate(leaves.faces):
        p = V[np.unique(lf)]
        assert np.linalg.norm(p - leaves.centre[k], axis=1).max() <= leaves.radius[k] + 1e-12
        h = p @ leaves.normal[k]
        assert h.min() >= leaves.lo[k] - 1e-12 and h.max() <= leaves.hi[k] + 1e-12


coord = st.floats(-1.0, 6.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(a=st.tuples(coord, coord, coord), b=st.tuples(coord, coord, coord), r=st.floats(0.0, 0.3))
def test_bounds_never_exceed_the_distance(a, b, r):
    """The bound of each leaf is at most the distance from the segment to dense samples of its triangles."""
    V, F = prism(60)
    leaves = split_leaves(V, F, leaf=32)
    lb = segment_leaf_bounds(a, b, leaves, r)
    s, t = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 9))
    keep = s + t <= 1
    s, t = s[keep], t[keep]
    a_, b_ = np.asarray(a, float), np.asarray(b, float)
    u = np.linspace(0, 1, 41)
    seg = a_ + u[:, None] * (b_ - a_)
    for k, lf in enumerate(leaves.faces):
        tri = V[lf]
        pts = (tri[:, None, 0] + s[None, :, None] * (tri[:, None, 1] - tri[:, None, 0])
               + t[None, :, None] * (tri[:, None, 2] - tri[:, None, 0])).reshape(-1, 3)
        sampled = np.linalg.norm(seg[:, None] - pts[None], axis=2).min()
        assert lb[k] <= sampled - r + 1e-9


@pytest.mark.parametrize("margin", [0.05, 0.25])
def test_leaves_give_the_whole_meshes_clearance(margin):
    chain = Chain.paper()
    r = float(chain.link_radius)
    coarse, dense = prism(2), prism(600)
    assert len(coarse[1]) <= 2 * LEAF_TRIANGLES < len(dense[1])           # one body / leaves
    sims = []
    for V, F in (coarse, dense):
        sim = Sim(chain, margin=margin)
        sim.load(World(name="prism", target=np.eye(4), meshes=((V, F),), split="user"))
        sims.append(sim)
    rng = np.random.default_rng(0)
    checked = 0
    try:
        for _ in range(150):
            c = np.r_[rng.uniform(-0.2, 0.2, 2), rng.uniform(1.0, 4.0)]
            d = rng.normal(size=3)
            d[2] += 2.5
            d /= np.linalg.norm(d)
            a, b = (c - 0.5 * d).tolist(), (c + 0.5 * d).tolist()
            got = [s.segment_clearance(a, b, 1.0) for s in sims]
            want = analytic(a, b, r)
            if want > 1e-3:                       # penetration depths are pybullet's, per triangle
                expect = min(want, margin)
                assert got[0] == pytest.approx(expect, abs=1e-6)
                assert got[1] == pytest.approx(expect, abs=1e-6)
                checked += 1
            else:
                assert got[1] <= 1e-3 + 1e-9       # a collision stays a collision
    finally:
        for s in sims:
            s.close()
    assert checked > 30
