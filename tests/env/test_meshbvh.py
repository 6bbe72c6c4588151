"""Exact mesh clearance (gsj_env.meshbvh): each distance kernel against an independent computation
(a different algorithm: plane projection and edge clamps, minimised along the segment by golden-section
search; analytic cases; pybullet's own distances on small meshes), the tree against brute force over
every triangle, and the Sim's answer against the analytic clearance inside a prism and against pybullet."""

import numpy as np
import pybullet as pb
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_env.meshbvh import (LEAF_TRIANGLES, MESH_TOL, build_bvh, bvh_clearance, merge_meshes, node_bound,
                             point_triangle_distance, segment_box_distance, segment_segment_distance,
                             segment_triangle_distance)
from gsj_env.meshrays import bvh_rays

coord = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord)


# ------------------------------------------------------------------ independent references (numpy)
def ref_point_segment(p, a, b):
    d = b - a
    dd = d @ d
    t = 0.0 if dd == 0 else min(max((p - a) @ d / dd, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + t * d)))


def ref_point_triangle(p, tri):
    """Projection onto the plane; inside the triangle (barycentric signs) that is the distance, else the
    least distance to the three edges."""
    a, b, c = tri
    n = np.cross(b - a, c - a)
    n = n / np.linalg.norm(n)
    h = (p - a) @ n
    x = p - h * n
    s = [np.cross(b - a, x - a) @ n, np.cross(c - b, x - b) @ n, np.cross(a - c, x - c) @ n]
    if min(s) >= 0:
        return abs(float(h))
    return min(ref_point_segment(p, a, b), ref_point_segment(p, b, c), ref_point_segment(p, c, a))


def ref_segment_triangle(p, q, tri):
    """The distance from p + s (q - p) to the triangle is convex in s: golden-section search on [0, 1]."""
    f = lambda s: ref_point_triangle(p + s * (q - p), tri)                     # noqa: E731
    lo, hi = 0.0, 1.0
    g = (np.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(90):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
    return min(f(0.0), f(1.0), f1, f2)


def good_triangle(tri):
    a, b, c = tri
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a))
    return area > 1e-3 * max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(c - b), 1e-9) ** 2


# ------------------------------------------------------------------ the kernels
@settings(max_examples=300, deadline=None)
@given(p=point, a=point, b=point, c=point)
def test_point_triangle_matches_plane_projection(p, a, b, c):
    tri = np.array([a, b, c], float)
    if not good_triangle(tri):
        return
    got = np.sqrt(point_triangle_distance(np.array(p, float), tri.ravel(), 0))
    assert got == pytest.approx(ref_point_triangle(np.array(p, float), tri), abs=1e-9)


@settings(max_examples=300, deadline=None)
@given(p=point, q=point, a=point, b=point, c=point)
def test_segment_triangle_matches_golden_section(p, q, a, b, c):
    tri = np.array([a, b, c], float)
    if not good_triangle(tri):
        return
    p, q = np.array(p, float), np.array(q, float)
    got = np.sqrt(segment_triangle_distance(p, q, tri.ravel(), 0))
    want = ref_segment_triangle(p, q, tri)
    assert got == pytest.approx(want, abs=1e-7)
    assert got <= want + 1e-9                  # conservative: never above a feasible pair's distance


def test_segment_triangle_closed_forms():
    tri = np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], float)
    d = lambda p, q: float(np.sqrt(segment_triangle_distance(np.array(p, float), np.array(q, float), tri, 0)))  # noqa
    assert d([0.2, 0.2, -1], [0.2, 0.2, 1]) == 0.0                      # crosses the face
    assert d([0.1, 0.1, 0.3], [0.3, 0.2, 0.3]) == pytest.approx(0.3, abs=1e-15)   # parallel above the face
    assert d([0.1, 0.1, 0.5], [0.2, 0.1, 2.0]) == pytest.approx(0.5, abs=1e-15)   # its lower end above the face
    assert d([-1, -1, 0.4], [-1, -1, 2.0]) == pytest.approx(np.sqrt(2.16), abs=1e-12)  # vertex 0
    # a skew line over the hypotenuse: the edge x + y = 1 and the line x = y = 0.75 + u, z = 0.25 ... closed form
    assert d([0.75, 0.75, 0.25], [0.75, 0.75, 3.0]) == pytest.approx(np.hypot(0.5 / np.sqrt(2), 0.25), abs=1e-12)
    assert d([0.5, -1, 0.2], [0.5, 2, 0.2]) == pytest.approx(0.2, abs=1e-15)       # over the face, beyond it
    assert d([0.5, 0.5, 0.0], [0.5, 0.5, 0.0]) == pytest.approx(0.0, abs=1e-15)    # a point on the hypotenuse


@settings(max_examples=200, deadline=None)
@given(p1=point, q1=point, p2=point, q2=point)
def test_segment_segment_against_sampling(p1, q1, p2, q2):
    p1, q1, p2, q2 = (np.array(x, float) for x in (p1, q1, p2, q2))
    got = np.sqrt(segment_segment_distance(p1, q1, p2, q2))
    # the distance from a point of segment 1 to segment 2 is convex along segment 1: golden section
    f = lambda s: ref_point_segment(p1 + s * (q1 - p1), p2, q2)        # noqa: E731
    s = np.linspace(0, 1, 2001)
    vals = np.array([f(x) for x in s])
    k = int(np.argmin(vals))
    lo, hi = s[max(k - 1, 0)], s[min(k + 1, len(s) - 1)]
    for _ in range(80):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if f(m1) <= f(m2):
            hi = m2
        else:
            lo = m1
    want = min(vals.min(), f(0.5 * (lo + hi)))
    assert got == pytest.approx(want, abs=1e-7)
    assert got <= want + 1e-9


@settings(max_examples=300, deadline=None)
@given(a=point, b=point, lo=point, ext=st.tuples(*[st.floats(0.0, 1.5)] * 3))
def test_segment_box_distance_is_exact(a, b, lo, ext):
    """Against the point-box distance (closed form) sampled along the segment and refined by ternary
    search (it is convex along the segment); never above it (the tree's pruning relies on that)."""
    a, b, lo = np.array(a, float), np.array(b, float), np.array(lo, float)
    hi = lo + np.array(ext)
    box = np.r_[lo, hi]
    d = b - a
    got = segment_box_distance(a[0], a[1], a[2], d[0], d[1], d[2], box)
    f = lambda s: float(np.linalg.norm(np.maximum(np.maximum(lo - (a + s * d), 0), (a + s * d) - hi)))  # noqa
    s = np.linspace(0, 1, 1001)
    vals = np.array([f(x) for x in s])
    k = int(np.argmin(vals))
    l_, h_ = s[max(k - 1, 0)], s[min(k + 1, len(s) - 1)]
    for _ in range(80):
        m1, m2 = l_ + (h_ - l_) / 3, h_ - (h_ - l_) / 3
        if f(m1) <= f(m2):
            h_ = m2
        else:
            l_ = m1
    want = min(vals.min(), f(0.5 * (l_ + h_)))
    assert got == pytest.approx(want, abs=1e-8)
    assert got <= want + 1e-12


# ------------------------------------------------------------------ the tree
def prism(rings, sides=24, radius=0.55, z0=-0.5, z1=5.5):
    """An open straight prism of ``sides`` sides (circumradius ``radius``) along z, ``rings`` rings."""
    a = 2 * np.pi * np.arange(sides) / sides
    z = np.linspace(z0, z1, rings)
    V = np.stack([np.broadcast_to(radius * np.cos(a), (rings, sides)),
                  np.broadcast_to(radius * np.sin(a), (rings, sides)),
                  np.broadcast_to(z[:, None], (rings, sides))], -1).reshape(-1, 3)
    idx = np.arange(rings * sides).reshape(rings, sides)
    a0, a1, b0, b1 = idx[:-1], np.roll(idx[:-1], -1, 1), idx[1:], np.roll(idx[1:], -1, 1)
    F = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3), np.stack([a0, b1, b0], -1).reshape(-1, 3)])
    return V, F


def soup(n, seed):
    rng = np.random.default_rng(seed)
    c = rng.uniform(-2, 2, (n, 1, 3))
    V = (c + rng.normal(scale=0.15, size=(n, 3, 3))).reshape(-1, 3)
    return V, np.arange(3 * n).reshape(n, 3)


def test_tree_holds_every_triangle_once_in_boxes_that_contain_it():
    V, F = prism(300)
    t = build_bvh(V, F)
    assert len(t) == len(F)
    assert np.array_equal(np.sort(t.order), np.arange(len(F)))
    assert np.array_equal(t.tri, V[F[t.order]].reshape(-1, 9))
    leaf = t.node[:, 0] < 0
    assert t.node[leaf, 2].max() <= LEAF_TRIANGLES and t.node[leaf, 2].sum() == len(F)
    for i in range(len(t.node)):
        s, m = t.node[i, 1], t.node[i, 2]
        pts = t.tri[s:s + m].reshape(-1, 3)
        axes = t.box[i, :9].reshape(3, 3)
        assert np.allclose(axes @ axes.T, np.eye(3), atol=1e-12)
        h = pts @ axes.T
        assert np.all(h >= t.box[i, 9:12]) and np.all(h <= t.box[i, 12:15])
        c = t.node[i, 0]
        if c >= 0:                                # the children split the parent's range
            assert t.node[c, 1] == s and t.node[c, 2] + t.node[c + 1, 2] == m
            assert t.node[c + 1, 1] == s + t.node[c, 2]
    assert np.array_equal(build_bvh(V, F).tri, t.tri)              # deterministic


@settings(max_examples=60, deadline=None)
@given(p=point, q=point, r=st.floats(0.0, 0.3), seed=st.integers(0, 3))
def test_node_bounds_never_exceed_the_distance_to_their_triangles(p, q, r, seed):
    """Every node's bound (and its cheap slab part, whatever the skip) is at most the distance from the
    capsule to each of its triangles (the independent golden-section distance)."""
    V, F = soup(24, seed)
    t = build_bvh(V, F)
    p, q = np.array(p, float), np.array(q, float)
    d = q - p
    dist = np.array([ref_segment_triangle(p, q, t.tri[k].reshape(3, 3)) for k in range(len(t))]) - r
    for i in range(len(t.node)):
        s, m = t.node[i, 1], t.node[i, 2]
        for skip in (-np.inf, np.inf):
            assert node_bound(*p, *d, t.box[i], r, skip) <= dist[s:s + m].min() + 1e-9


def brute(V, F, p, q, r, cap):
    tri = V[F].reshape(-1, 9)
    return min(cap, min(np.sqrt(segment_triangle_distance(p, q, tri[k], 0)) for k in range(len(tri))) - r)


@pytest.mark.parametrize("mesh", ["prism", "soup"])
@pytest.mark.parametrize("cap", [0.05, 0.25, 10.0])
def test_tree_query_equals_brute_force(mesh, cap):
    V, F = prism(40) if mesh == "prism" else soup(400, 1)
    t = build_bvh(V, F)
    rng = np.random.default_rng(2)
    for _ in range(60):
        p = rng.uniform(-1.5, 1.5, 3) + [0, 0, 2.5 if mesh == "prism" else 0]
        q = p + rng.normal(scale=0.6, size=3)
        r = float(rng.uniform(0, 0.3))
        want = brute(V, F, p, q, r, cap)
        assert bvh_clearance(t.tri, t.box, t.node, *p, *q, r, cap, 0.0) == want     # the same triangle's float
        got = bvh_clearance(t.tri, t.box, t.node, *p, *q, r, cap, MESH_TOL)
        assert want - MESH_TOL <= got <= want                     # within the tolerance, never above


def test_merge_renumbers_faces():
    (V1, F1), (V2, F2) = prism(3), soup(5, 0)
    V, F = merge_meshes([(V1, F1), (V2, F2)])
    assert np.array_equal(V[F], np.concatenate([V1[F1], V2[F2]]))


@pytest.mark.parametrize("bad", [dict(verts=np.zeros((3, 2))), dict(faces=np.zeros((0, 3), int)),
                                 dict(faces=np.array([[0, 1, 9]])), dict(leaf=0),
                                 dict(verts=np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]))])
def test_build_rejects_bad_input(bad):
    kw = dict(verts=np.eye(3), faces=np.array([[0, 1, 2]]), leaf=4) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        build_bvh(kw["verts"], kw["faces"], kw["leaf"])


# ------------------------------------------------------------------ against pybullet
def test_small_meshes_match_pybullets_distance():
    """Capsules against random triangle soups: the tree's clearance is pybullet's getClosestPoints
    distance (collision margin 0) wherever the capsule clears."""
    c = pb.connect(pb.DIRECT)
    try:
        checked = 0
        for seed in range(4):
            V, F = soup(30, seed)
            col = pb.createCollisionShape(pb.GEOM_MESH, vertices=V.tolist(), indices=F.ravel().tolist(),
                                          flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
            wall = pb.createMultiBody(0, col, -1, physicsClientId=c)
            pb.changeDynamics(wall, -1, collisionMargin=0.0, physicsClientId=c)
            t = build_bvh(V, F)
            rng = np.random.default_rng(10 + seed)
            for _ in range(40):
                r, length = float(rng.uniform(0.02, 0.2)), float(rng.uniform(0.1, 1.0))
                cap = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=r, height=length, physicsClientId=c)
                body = pb.createMultiBody(0, cap, -1, physicsClientId=c)
                mid = rng.uniform(-2, 2, 3)
                u = rng.normal(size=3)
                u /= np.linalg.norm(u)
                z = np.array([0, 0, 1.0])
                ax = np.cross(z, u)
                s = np.linalg.norm(ax)
                quat = [0, 0, 0, 1] if s < 1e-9 else [*(ax / s * np.sin(np.arctan2(s, u @ z) / 2)),
                                                       np.cos(np.arctan2(s, u @ z) / 2)]
                pb.resetBasePositionAndOrientation(body, mid.tolist(), quat, physicsClientId=c)
                pts = pb.getClosestPoints(body, wall, 1.0, physicsClientId=c)
                want = min([x[8] for x in pts], default=1.0)
                p, q = mid - 0.5 * length * u, mid + 0.5 * length * u
                got = bvh_clearance(t.tri, t.box, t.node, *p, *q, r, 1.0, MESH_TOL)
                if want > 1e-3:                   # pybullet's distances are good to ~1e-6
                    assert want - MESH_TOL - 1e-5 <= got <= want + 1e-5
                    checked += 1
                else:
                    assert got <= 1e-3 + 1e-5
        assert checked > 60
    finally:
        pb.disconnect(physicsClientId=c)


# ------------------------------------------------------------------ the Sim
def analytic(a, b, radius, sides=24, circum=0.55):
    """Clearance of a capsule inside the prism (far from its ends): least distance of the segment to the
    side planes (inside a convex prism, the distance to its side is the least plane distance; linear along
    the segment, so at an end) minus the capsule's radius."""
    ang = 2 * np.pi * (np.arange(sides) + 0.5) / sides
    n = np.stack([np.cos(ang), np.sin(ang), np.zeros(sides)], 1)
    apothem = circum * np.cos(np.pi / sides)
    return float(np.min(apothem - np.maximum(n @ np.asarray(a), n @ np.asarray(b)))) - radius


@pytest.mark.parametrize("margin", [0.05, 0.25])
def test_sim_clearance_is_the_analytic_one_at_any_density(margin):
    from gsj_core import Chain
    from gsj_env.sim import Sim
    from gsj_env.worlds.world import World

    chain = Chain.paper()
    r = float(chain.link_radius)
    sims = []
    for rings in (2, 40, 2000):                   # 48, 1.9k, 96k triangles
        V, F = prism(rings)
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
            exact = min(max(want, -r), margin)   # an axis leaving the prism crosses a side: -r
            for g in got:
                assert exact - MESH_TOL - 1e-12 <= g <= exact + 1e-12
            checked += want > 1e-3
    finally:
        for s in sims:
            s.close()
    assert checked > 30


def ref_ray_fractions(V, F, origins, ends):
    """Least hit fraction of each ray over all triangles (Moller-Trumbore in numpy, 1.0 for a miss)."""
    T = V[F]
    a, e1, e2 = T[:, 0], T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    out = []
    for o, e in zip(np.asarray(origins, float), np.asarray(ends, float)):
        d = e - o
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        ok = np.abs(det) > 1e-15
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o - a
        u = np.einsum("ij,ij->i", s, h) * inv
        q = np.cross(s, e1)
        v = (q @ d) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)
        out.append(float(t[hit].min()) if hit.any() else 1.0)
    return np.array(out)


def test_rays_match_pybullets_rays():
    """The tree's rays (gsj_env.meshrays.bvh_rays) against pybullet's rayTestBatch on the same mesh (one
    concave mesh body, collision margin 0): the same rays hit, at the same fractions to 1e-6."""
    V, F = prism(300, sides=24)                     # 14k triangles: one pybullet shape
    rng = np.random.default_rng(5)
    o = np.c_[rng.uniform(-0.4, 0.4, (400, 2)), rng.uniform(-1.0, 6.5, 400)]
    d = rng.normal(size=(400, 3))
    e = o + rng.uniform(0.2, 2.0, (400, 1)) * d / np.linalg.norm(d, axis=1)[:, None]
    t = build_bvh(V, F)
    got = bvh_rays(t.tri, t.box, t.node, o, e)
    c = pb.connect(pb.DIRECT)
    try:
        col = pb.createCollisionShape(pb.GEOM_MESH, vertices=V.tolist(), indices=F.ravel().tolist(),
                                      flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
        wall = pb.createMultiBody(0, col, -1, physicsClientId=c)
        pb.changeDynamics(wall, -1, collisionMargin=0.0, physicsClientId=c)
        hits = pb.rayTestBatch(o.tolist(), e.tolist(), physicsClientId=c)
        want = np.array([h[2] if h[0] >= 0 else 1.0 for h in hits])
    finally:
        pb.disconnect(physicsClientId=c)
    assert np.all((want < 1) == (got < 1)) and 0.2 < np.mean(want < 1) < 0.95
    assert np.abs(got - want).max() < 1e-6
    assert np.abs(got - ref_ray_fractions(V, F, o, e)).max() < 1e-12


def test_rays_against_a_dense_mesh_match_the_triangles():
    """The Sim's rays against a mesh of 94k triangles (the tree's, no pybullet body): the exact hit
    fractions of the original triangles."""
    from gsj_core import Chain
    from gsj_env.sim import Sim
    from gsj_env.worlds.world import World

    V, F = prism(1200, sides=40)                    # 94k triangles, 48k vertices: several pieces
    sim = Sim(Chain.paper())
    try:
        sim.load(World(name="prism", target=np.eye(4), meshes=((V, F),), split="user"))
        rng = np.random.default_rng(3)
        o = np.c_[rng.uniform(-0.3, 0.3, (200, 2)), rng.uniform(0.0, 5.0, 200)]
        d = rng.normal(size=(200, 3))
        e = o + 1.5 * d / np.linalg.norm(d, axis=1)[:, None]
        got = np.array(sim.rays(o.tolist(), e.tolist()))
        want = ref_ray_fractions(V, F, o, e)
        assert np.all((want < 1) == (got < 1)) and np.mean(want < 1) > 0.5
        assert np.abs(got - want).max() < 1e-6
    finally:
        sim.close()
