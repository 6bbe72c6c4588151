import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gsj_core import Chain, approach_angles, forward, gsj_angles, gsj_rotation, joint_centres, link_transform
from gsj_core import rot_x, rot_y, rot_z

LIM = np.deg2rad(25)


def angles(n):
    return arrays(float, (n,), elements=st.floats(-LIM, LIM))


@settings(max_examples=60, deadline=None)
@given(n=st.sampled_from([3, 5, 8]), data=st.data())
def test_forward_matches_plain_matrix_products(forward_reference, n, data):
    c = Chain.uniform(n)
    b, g = data.draw(angles(n)), data.draw(angles(n))
    np.testing.assert_allclose(forward(c, b, g), forward_reference(c.lengths, c.twists, b, g), atol=1e-12)


def test_eq2_matches_product_of_basic_rotations():
    rng = np.random.default_rng(0)
    b, g, a = rng.uniform(-1.5, 1.5, (3, 50))
    np.testing.assert_allclose(gsj_rotation(b, g, a), rot_y(b) @ rot_x(g) @ rot_z(a), atol=1e-14)
    A = link_transform(b, g, a, 2.0)
    np.testing.assert_allclose(A[:, :3, 3], 2.0 * A[:, :3, 2], atol=1e-14)
    np.testing.assert_allclose(A[:, 3], np.tile([0, 0, 0, 1.0], (50, 1)))


def test_forward_batched_equals_looped_and_shapes():
    c = Chain.paper()
    rng = np.random.default_rng(1)
    b = rng.uniform(-LIM, LIM, (4, 3, 5))
    g = rng.uniform(-LIM, LIM, (4, 3, 5))
    F = forward(c, b, g)
    assert F.shape == (4, 3, 6, 4, 4)
    for idx in np.ndindex(4, 3):
        np.testing.assert_allclose(F[idx], forward(c, b[idx], g[idx]), atol=1e-15)
    J = joint_centres(c, b, g)
    np.testing.assert_allclose(J, F[..., :3, 3])
    np.testing.assert_allclose(np.linalg.norm(np.diff(J, axis=-2), axis=-1), 1.0, atol=1e-12)
    # broadcasting: one gamma for all betas
    F2 = forward(c, b, g[0, 0])
    np.testing.assert_allclose(F2[0, 0], F[0, 0])


def test_straight_arm_is_along_z():
    c = Chain.paper()
    J = joint_centres(c, np.zeros(5), np.zeros(5))
    np.testing.assert_allclose(J, np.c_[np.zeros((6, 2)), np.arange(6.0)], atol=1e-15)


@pytest.mark.parametrize("b, g, word", [
    (np.zeros(4), np.zeros(5), "beta"),
    (np.zeros(5), np.zeros((2, 4)), "gamma"),
    (np.full(5, np.nan), np.zeros(5), "beta"),
    (np.zeros(5), np.full(5, np.inf), "gamma"),
    (np.zeros((2, 5)), np.zeros((3, 5)), "broadcast"),
    ("abc", np.zeros(5), "beta"),
])
def test_forward_bad_input(b, g, word):
    with pytest.raises(ValueError, match=word):
        forward(Chain.paper(), b, g)


@settings(max_examples=100, deadline=None)
@given(b=st.floats(-1.5, 1.5), g=st.floats(-1.5, 1.5), a=st.floats(-1.5, 1.5))
def test_single_gsj_inverse_eq5_eq6(b, g, a):
    R = gsj_rotation(b, g, a)
    a_, b_, g_ = gsj_angles(R)
    np.testing.assert_allclose([a_, b_, g_], [a, b, g], atol=1e-9)
    b2, g2 = approach_angles(3.0 * R[:, 2])          # length does not matter
    np.testing.assert_allclose([b2, g2], [b, g], atol=1e-9)


def test_gsj_angles_bad_input():
    with pytest.raises(ValueError, match="rotation"):
        gsj_angles(np.eye(4))
