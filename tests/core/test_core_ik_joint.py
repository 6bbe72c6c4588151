"""gsj_core.ik_joint: the forward kinematics, Jacobian and inverse map it uses, checked independently."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gsj_core import Chain, distances_from_joints, forward, solve
from gsj_core.ik_joint import close_pose, distances_of_centres, pose_jacobian, tool_frame
from gsj_core.kernels import chain_params

LIM = np.deg2rad(24)


def _angles(data, n, lim=LIM):
    el = st.floats(-lim, lim)
    return data.draw(arrays(float, (n,), elements=el)), data.draw(arrays(float, (n,), elements=el))


@settings(max_examples=30, deadline=None)
@given(n=st.sampled_from([3, 5, 8, 12]), data=st.data())
def test_pose_jacobian_is_the_forward_kinematics_and_its_derivative(forward_reference, n, data):
    """Centres and zero error at the pose of the angles (plain-matrix reference); the Jacobian's columns
    against central differences of the tool point and of the rotation (R(q + h) R(q)^T's axis vector)."""
    c = Chain.uniform(n)
    beta, gamma = _angles(data, n)
    ref = forward_reference(c.lengths, c.twists, beta, gamma)
    goal = np.empty(12)
    tool_frame(np.ascontiguousarray(ref[-1].reshape(16)), goal)
    p, err, jac = np.empty((n + 1, 3)), np.empty(6), np.empty((6, 2 * n))
    cost = pose_jacobian(chain_params(c), beta, gamma, goal, False, p, err, jac)
    np.testing.assert_allclose(p, ref[:, :3, 3], atol=1e-13)
    assert cost <= 1e-28
    h = 1e-6
    for j in range(2 * n):
        q = [beta.copy(), gamma.copy()]
        q[j % 2][j // 2] += h
        hi = forward_reference(c.lengths, c.twists, *q)[-1]
        q[j % 2][j // 2] -= 2 * h
        lo = forward_reference(c.lengths, c.twists, *q)[-1]
        np.testing.assert_allclose(jac[:3, j], (hi[:3, 3] - lo[:3, 3]) / (2 * h), atol=1e-8)
        w = hi[:3, :3] @ lo[:3, :3].T                      # rotation by 2h * omega
        omega = np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / 2 / (2 * h)
        np.testing.assert_allclose(jac[3:, j], omega, atol=1e-8)


@settings(max_examples=30, deadline=None)
@given(n=st.sampled_from([3, 5, 8, 12]), data=st.data())
def test_distances_of_centres_is_distances_from_joints_and_solve_returns_the_centres(n, data):
    c = Chain.uniform(n)
    beta, gamma = _angles(data, n)
    F = forward(c, beta, gamma)
    joints = F[:, :3, 3]
    dist, br = np.empty(2 * n - 5), np.empty(n - 2, bool)
    distances_of_centres(np.ascontiguousarray(joints), dist, br)
    d_ref, b_ref = distances_from_joints(c, joints)
    np.testing.assert_array_equal(dist, d_ref)
    np.testing.assert_array_equal(br, b_ref)


def test_close_pose_reaches_a_pose_from_a_nearby_start_and_stays_in_the_box():
    """From angles 2-3 deg off a configuration, the iteration meets that configuration's pose to 1e-12;
    the answer lies in the box; the position error is no larger than the error it reports; the distances
    and branches of its centres give solve the same pose."""
    c = Chain.paper()
    rng = np.random.default_rng(0)
    met = 0
    for _ in range(50):
        beta, gamma = rng.uniform(-0.35, 0.35, (2, 5))
        T = forward(c, beta, gamma)[-1]
        goal = np.empty(12)
        tool_frame(np.ascontiguousarray(T.reshape(16)), goal)
        b, g = beta + rng.uniform(-0.05, 0.05, 5), gamma + rng.uniform(-0.05, 0.05, 5)
        work = (np.empty((6, 10)), np.empty((6, 6)), np.empty((3, 6)), np.empty((2, 5)), np.empty(10, bool))
        e = close_pose(chain_params(c), goal, False, b, g, np.empty((6, 3)), *work, 30, 1e-12, np.zeros(1, np.int64))
        assert np.all(np.abs(b) <= c.beta_hi) and np.all(np.abs(g) <= c.gamma_hi)
        F = forward(c, b, g)[-1]
        assert abs(np.linalg.norm(F[:3, 3] - T[:3, 3]) - e) <= 1e-9 or np.linalg.norm(F[:3, 3] - T[:3, 3]) <= e
        if e <= 1e-12:
            met += 1
            np.testing.assert_allclose(F[:3, :], T[:3, :], atol=1e-11)
            d, br = np.empty(5), np.empty(3, bool)
            p = forward(c, b, g)[:, :3, 3]
            distances_of_centres(np.ascontiguousarray(p), d, br)
            s = solve(c, T, d, br)
            assert s.within_limits and s.position_error <= 1e-10 and abs(s.roll_error) <= 1e-10
    assert met >= 45


def test_close_pose_free_roll_meets_position_and_approach_only():
    c = Chain.uniform(8)
    rng = np.random.default_rng(1)
    beta, gamma = rng.uniform(-0.35, 0.35, (2, 8))
    T = forward(c, beta, gamma)[-1]
    goal = np.empty(12)
    tool_frame(np.ascontiguousarray(T.reshape(16)), goal)
    b, g = beta + 0.04, gamma - 0.03
    work = (np.empty((6, 16)), np.empty((6, 6)), np.empty((3, 6)), np.empty((2, 8)), np.empty(16, bool))
    e = close_pose(chain_params(c), goal, True, b, g, np.empty((9, 3)), *work, 30, 1e-12, np.zeros(1, np.int64))
    F = forward(c, b, g)[-1]
    assert e <= 1e-12
    np.testing.assert_allclose(F[:3, 3], T[:3, 3], atol=1e-11)
    np.testing.assert_allclose(F[:3, 2], T[:3, 2], atol=1e-11)
    assert np.abs(F[:3, 0] - T[:3, 0]).max() > 1e-6          # the roll was left free


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2 ** 31), scale=st.sampled_from([1e-6, 1.0, 1e6]), damp=st.sampled_from([0.0, 1e-10, 1.0]))
def test_ldl_solve6_solves_symmetric_positive_definite_systems(seed, scale, damp):
    """ldl_solve6 (close_pose's 6 x 6 solve, from the lower triangle) against numpy's LU solve, on
    J J^T + damp I of random 6 x 10 Jacobians over scales; an indefinite matrix is refused."""
    from gsj_core.ik_joint import ldl_solve6
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, 10)) * scale
    A = J @ J.T + damp * np.eye(6)
    y = rng.normal(size=6)
    a = np.tril(A) + np.triu(rng.normal(size=(6, 6)), 1)      # only the lower triangle may be read
    x = y.copy()
    assert ldl_solve6(a, x)
    want = np.linalg.solve(A, y)
    np.testing.assert_allclose(A @ x, y, rtol=0, atol=1e-9 * np.linalg.norm(A, 2) * np.linalg.norm(want) + 1e-12)
    B = A.copy()
    B[5, 5] = -abs(B[5, 5]) - 1.0                              # indefinite: the last pivot is negative
    assert not ldl_solve6(np.tril(B), y.copy())
