import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gsj_core import (circle_angle, circle_distance_range, point_on_circle, sphere_circle, sphere_intersection,
                      sphere_intersection_paper)

vec = arrays(float, (3,), elements=st.floats(-3, 3))


@settings(max_examples=200, deadline=None)
@given(c1=vec, c2=vec, p=vec)
def test_roots_lie_on_all_three_spheres(c1, c2, p):
    """Spheres built around a known point p: both roots are at the three distances, one of them is p."""
    c0 = np.zeros(3)
    cr = np.cross(c1, c2)
    if np.linalg.norm(c1) < 1e-2 or np.linalg.norm(cr) < 1e-2 * max(1, np.linalg.norm(c1) * np.linalg.norm(c2)):
        return   # nearly collinear centres: covered by the dedicated tests below
    r0, r1, r2 = np.linalg.norm(p - c0), np.linalg.norm(p - c1), np.linalg.norm(p - c2)
    hit = sphere_intersection(c0, r0, c1, r1, c2, r2)
    assert hit.exists and not hit.degenerate
    for root in (hit.plus, hit.minus):
        np.testing.assert_allclose([np.linalg.norm(root - c0), np.linalg.norm(root - c1), np.linalg.norm(root - c2)],
                                   [r0, r1, r2], atol=1e-6)
    # p is the root named by its side of the plane
    side = (p @ cr) >= 0
    err = np.linalg.norm(hit.select(side) - p)
    z = abs(p @ cr) / np.linalg.norm(cr)
    if hit.tangent:
        # taken as touching: allowed only when p is off the centres' plane by rounding-level amounts,
        # and then the returned point (on the plane) is off by about that much
        scale = max(1.0, np.linalg.norm(c1), np.linalg.norm(c2), np.linalg.norm(p))
        assert z <= 1e-5 * scale
        assert err <= z + 1e-7
    else:
        assert err <= 1e-7 + 1e-12 / max(z, 1e-300)
    # the plus root is on the positive side
    assert hit.plus @ cr >= -1e-9


def test_robust_equals_paper_where_paper_is_defined():
    rng = np.random.default_rng(3)
    c1 = rng.normal(size=(2000, 3)) * 2
    c2 = rng.normal(size=(2000, 3)) * 2
    p = rng.normal(size=(2000, 3))
    r0, r1, r2 = np.linalg.norm(p, axis=1), np.linalg.norm(p - c1, axis=1), np.linalg.norm(p - c2, axis=1)
    hit = sphere_intersection(np.zeros(3), r0, c1, r1, c2, r2)
    pp, pm, ok, defined = sphere_intersection_paper(c1, r1, c2, r2, r0)
    assert defined.mean() > 0.99
    # well conditioned subset: roots far apart and denominator not tiny
    den = np.abs(c2[:, 0] * c1[:, 1] - c2[:, 1] * c1[:, 0])
    good = ok & hit.exists & (np.linalg.norm(hit.plus - hit.minus, axis=1) > 1e-3) & (den > 1e-2)
    assert good.sum() > 1500
    # same unordered pair of roots
    d_same = np.maximum(np.linalg.norm(hit.plus - pp, axis=1), np.linalg.norm(hit.minus - pm, axis=1))
    d_swap = np.maximum(np.linalg.norm(hit.plus - pm, axis=1), np.linalg.norm(hit.minus - pp, axis=1))
    assert np.max(np.minimum(d_same, d_swap)[good]) < 1e-8


def test_planar_bend_through_base_axis():
    """O_0, O_{i+1}, O_{i+2} in the xz plane: Eq. (8)'s denominator is zero, the robust form is exact."""
    c1 = np.array([0.3, 0.0, 3.0])
    c2 = np.array([0.9, 0.0, 3.8])
    p = np.array([0.1, 0.0, 2.0])             # also in the plane: tangent case, one root
    r = [np.linalg.norm(p), np.linalg.norm(p - c1), np.linalg.norm(p - c2)]
    hit = sphere_intersection(np.zeros(3), r[0], c1, r[1], c2, r[2])
    assert hit.exists and hit.tangent
    np.testing.assert_allclose(hit.plus, p, atol=1e-12)
    np.testing.assert_allclose(hit.minus, p, atol=1e-12)
    _, _, ok, defined = sphere_intersection_paper(c1, r[1], c2, r[2], r[0])
    assert not defined and not ok
    q = np.array([0.1, 0.4, 2.0])             # off the plane: two mirror roots, y = +/-0.4
    r = [np.linalg.norm(q), np.linalg.norm(q - c1), np.linalg.norm(q - c2)]
    hit = sphere_intersection(np.zeros(3), r[0], c1, r[1], c2, r[2])
    assert not hit.tangent
    np.testing.assert_allclose(sorted([hit.plus[1], hit.minus[1]]), [-0.4, 0.4], atol=1e-12)


def test_spheres_that_miss():
    hit = sphere_intersection(np.zeros(3), 1.0, np.array([5.0, 0, 0]), 1.0, np.array([0, 5.0, 0]), 1.0)
    assert not hit.exists and np.all(np.isnan(hit.plus))


def test_collinear_centres_touching_is_unique():
    """The straight arm: centres on one line, spheres touch: the point is unique (MATH.md)."""
    c1, c2 = np.array([0, 0, 3.0]), np.array([0, 0, 4.0])
    hit = sphere_intersection(np.zeros(3), 2.0, c1, 1.0, c2, 2.0)
    assert hit.exists and hit.tangent and not hit.degenerate
    np.testing.assert_allclose(hit.plus, [0, 0, 2.0], atol=1e-12)


def test_collinear_centres_circle_is_reported_degenerate():
    c1, c2 = np.array([0, 0, 3.0]), np.array([0, 0, 4.0])
    p = np.array([0.6, 0, 2.2])               # off the line: a whole circle of solutions
    r = [np.linalg.norm(p), np.linalg.norm(p - c1), np.linalg.norm(p - c2)]
    hit = sphere_intersection(np.zeros(3), *[r[0]], c1, r[1], c2, r[2])
    assert hit.exists and hit.degenerate
    for root in (hit.plus, hit.minus):
        np.testing.assert_allclose([np.linalg.norm(root), np.linalg.norm(root - c1), np.linalg.norm(root - c2)], r,
                                   atol=1e-9)
    # inconsistent third radius on collinear centres: no solution
    hit = sphere_intersection(np.zeros(3), r[0], c1, r[1], c2, r[2] + 0.1)
    assert not hit.exists


def test_batched_equals_looped():
    rng = np.random.default_rng(4)
    c1, c2, p = rng.normal(size=(3, 7, 5, 3))
    r = [np.linalg.norm(p, axis=-1), np.linalg.norm(p - c1, axis=-1), np.linalg.norm(p - c2, axis=-1)]
    hit = sphere_intersection(np.zeros(3), r[0], c1, r[1], c2, r[2])
    assert hit.plus.shape == (7, 5, 3)
    for idx in np.ndindex(7, 5):
        one = sphere_intersection(np.zeros(3), r[0][idx], c1[idx], r[1][idx], c2[idx], r[2][idx])
        np.testing.assert_allclose(one.plus, hit.plus[idx], atol=1e-15)
        np.testing.assert_allclose(one.minus, hit.minus[idx], atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(c1=vec, c2=vec, ref=vec, r1=st.floats(0.2, 2), r2=st.floats(0.2, 2), phi=st.floats(-3.1, 3.1))
@example(c1=np.zeros(3), c2=np.full(3, 0.75), ref=np.array([2.01930425e-08, 0.0, 0.0]), r1=1.0, r2=1.0,
         phi=0.0)                                      # ref 1.6e-8 from the axis: w must stay perpendicular to it
def test_circle_of_two_spheres(c1, c2, ref, r1, r2, phi):
    D = np.linalg.norm(c2 - c1)
    circ = sphere_circle(c1, r1, c2, r2)
    margin = min(D - abs(r1 - r2), r1 + r2 - D)
    if abs(margin) > 1e-9 and D > 1e-9:
        assert bool(circ.exists) == (margin > 0)
    if not circ.exists or circ.radius < 1e-6:
        return
    p = point_on_circle(circ, ref, phi)
    np.testing.assert_allclose([np.linalg.norm(p - c1), np.linalg.norm(p - c2)], [r1, r2], rtol=0, atol=1e-9)
    lo, hi = circle_distance_range(circ, ref)
    assert lo - 1e-9 <= np.linalg.norm(p - ref) <= hi + 1e-9
    m = circ.centre - ref
    rho = np.linalg.norm(m - (m @ circ.axis) * circ.axis)
    if rho > 1e-6:
        np.testing.assert_allclose(circle_angle(circ, ref, p), phi, atol=1e-7)
        np.testing.assert_allclose(np.linalg.norm(point_on_circle(circ, ref, 0.0) - ref), lo, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(point_on_circle(circ, ref, np.pi) - ref), hi, atol=1e-9)
        # sin(phi) >= 0 is the positive side of the plane (ref, c1, c2): branch True
        side = (p - ref) @ np.cross(c1 - ref, c2 - c1)   # = (c1-ref) x (c2-ref), conditioned when c2 ~ c1
        if abs(np.sin(phi)) > 1e-3:
            assert (side > 0) == (np.sin(phi) > 0)
