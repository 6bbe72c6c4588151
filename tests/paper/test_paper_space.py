"""Eq. (12)-(16) in the cylinder and the thinnest enclosing cylinder (gsj_paper.space, gsj_paper.enclosing)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gsj_paper as G
from gsj_paper.enclosing import circumcircles


def test_link_clearance_is_the_sampled_eq15_value(space):
    rng = np.random.default_rng(3)
    p0 = rng.normal(0, 0.3, (50, 3)) + np.array([0.2, -0.8, 2.0])
    p1 = p0 + rng.normal(0, 0.6, (50, 3))
    np.testing.assert_allclose(G.axis_clearance(space, p0, p1), G.axis_clearance_sampled(space, p0, p1),
                               atol=1e-12)


_coord = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(start=st.tuples(_coord, _coord, _coord), axis=st.tuples(_coord, _coord, _coord),
       radius=st.floats(0.05, 1.5), seed=st.integers(0, 2 ** 32 - 1))
def test_link_clearance_is_the_minimum_along_the_link_in_any_cylinder(start, axis, radius, seed):
    """The concavity argument of axis_clearance: the end-point value is the minimum over the whole link
    (a brute-force check on 2001 points of each link, any cylinder, links inside, crossing or outside)."""
    start, axis = np.array(start), np.array(axis)
    if np.linalg.norm(axis) < 0.1:
        axis = axis + np.array([0.0, 0.0, 1.0])
    space = G.Cylinder(start, start + axis, radius)
    rng = np.random.default_rng(seed)
    mid = start + 0.5 * axis
    p0 = mid + rng.normal(0, radius, (20, 3))
    p1 = mid + rng.normal(0, radius, (20, 3))
    u = np.linspace(0, 1, 2001)[:, None, None]
    dense = G.point_clearance(space, p0 + u * (p1 - p0)).min(axis=0)
    exact = G.axis_clearance(space, p0, p1)
    np.testing.assert_allclose(exact, dense, atol=1e-12)


def test_point_clearance_is_signed(space):
    u = space.axis
    e = np.cross(u, [1.0, 0, 0])
    e /= np.linalg.norm(e)
    mid = 0.5 * (space.start + space.end)
    assert G.point_clearance(space, mid) == pytest.approx(space.radius)
    assert G.point_clearance(space, mid + 0.7 * e) == pytest.approx(space.radius - 0.7)
    assert G.point_clearance(space, space.start - 0.1 * u) == pytest.approx(-0.1)
    with pytest.raises(ValueError):
        G.Cylinder([0, 0, 0], [0, 0, 0], 1.0)
    with pytest.raises(ValueError):
        G.Cylinder([0, 0, 0], [0, 0, 1], -1.0)


def test_enclosing_cylinder_of_points_on_a_cylinder():
    t = np.linspace(0, 4 * np.pi, 40)
    axis = np.array([0.1, 0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0])
    e1 = np.cross(axis, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    pts = 0.3 * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2) + (t / 3)[:, None] * axis
    r, u = G.enclosing_cylinder(pts, guess=[0, 0, 1])
    assert r == pytest.approx(0.3, abs=1e-4)
    assert abs(u @ axis) == pytest.approx(1.0, abs=1e-6)


def test_smallest_enclosing_circle_is_exact():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(200, 6, 2))
    best = np.full(200, np.inf)                       # brute force: every pair and triple circle
    for idx in itertools.chain(itertools.combinations(range(6), 2), itertools.combinations(range(6), 3)):
        pts = q[:, idx]
        if len(idx) == 2:
            c = pts.mean(axis=1)
        else:
            a, b, cc = pts[:, 0], pts[:, 1], pts[:, 2]
            c, _ = circumcircles(a, b, cc)
        r = np.linalg.norm(pts[:, 0] - c, axis=-1)
        inside = np.all(np.linalg.norm(q - c[:, None], axis=-1) <= r[:, None] + 1e-12, axis=-1)
        best = np.where(inside, np.minimum(best, r), best)
    np.testing.assert_allclose(G.smallest_enclosing_circle(q), best, atol=1e-12)
