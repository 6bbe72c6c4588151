import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gsj_core import Chain, angles_from_joints, distances_from_joints, forward, solve, sphere_intersection_paper
from gsj_core import paper

LIM = np.deg2rad(25)
BRANCHES = np.array(list(itertools.product([True, False], repeat=3)))


def test_paper_section_41_all_branches(forward_reference):
    """MATH.md, "Figures to reproduce": the tip is met, 6 of 8 branch combinations within 25 deg."""
    c = Chain.paper()
    sol = solve(c, paper.tip_pose(), paper.DISTANCES, BRANCHES)
    assert sol.feasible.all()
    # against the printed (not exactly orthonormal) pose
    for k in range(8):
        F = forward_reference(c.lengths, c.twists, sol.beta[k], sol.gamma[k])
        assert np.linalg.norm(F[-1, :3, 3] - paper.P5) < 1e-4
        assert np.linalg.norm(F[-1, :3, 2] - paper.A5) < 1e-4
    assert sol.position_error.max() < 1e-12 and sol.approach_error.max() < 1e-12
    worst = np.rad2deg(np.maximum(np.abs(sol.beta), np.abs(sol.gamma)).max(axis=1))
    assert sol.within_limits.sum() == 6
    np.testing.assert_array_equal(sol.within_limits, worst <= 25)
    assert 21.3 <= worst[sol.within_limits].min() and worst[sol.within_limits].max() <= 24.2
    np.testing.assert_allclose(np.sort(worst[~sol.within_limits]), [33.4, 34.2], atol=0.05)
    roll = np.abs(np.rad2deg(sol.roll_error))
    assert np.all((roll > 2.9) & (roll < 8.0))     # "3 to 8 degrees depending on the branches"


def test_paper_pose_as_printed_is_accepted():
    c = Chain.paper()
    sol = solve(c, paper.tip_pose(raw=True), paper.DISTANCES, BRANCHES[0])
    assert sol.feasible
    assert sol.position_error < 1e-12


def roundtrip(chain, beta, gamma):
    F = forward(chain, beta, gamma)
    J = F[..., :3, 3]
    d, br = distances_from_joints(chain, J)
    sol = solve(chain, F[..., -1, :, :], d, br)
    return J, d, br, sol


@settings(max_examples=60, deadline=None)
@given(n=st.sampled_from([3, 4, 5, 8, 12]), data=st.data())
def test_roundtrip_random_in_limit_angles(roundtrip_tol, n, data):
    c = Chain.uniform(n)
    beta = data.draw(arrays(float, (n,), elements=st.floats(-LIM, LIM)))
    gamma = data.draw(arrays(float, (n,), elements=st.floats(-LIM, LIM)))
    J, d, br, sol = roundtrip(c, beta, gamma)
    assert sol.feasible
    tol = roundtrip_tol(J)
    np.testing.assert_allclose(sol.beta, beta, atol=tol)
    np.testing.assert_allclose(sol.gamma, gamma, atol=tol)
    np.testing.assert_allclose(sol.joints, J, atol=tol * c.reach)
    assert sol.within_limits or not c.within_limits(beta, gamma, tol=-tol)
    assert abs(sol.roll_error) < 1e3 * tol


def test_roundtrip_many_random_configurations_to_1e9(roundtrip_tol):
    """100k random in-limit configurations per n: well-conditioned ones round-trip to 1e-9 (all do, to the
    conditioning-aware bound)."""
    for n in (3, 5, 12):
        c = Chain.uniform(n)
        rng = np.random.default_rng(n)
        beta, gamma = rng.uniform(-LIM, LIM, (2, 20000, n))
        J, d, br, sol = roundtrip(c, beta, gamma)
        assert sol.feasible.all()
        err = np.maximum(np.abs(sol.beta - beta).max(-1), np.abs(sol.gamma - gamma).max(-1))
        tol = np.array([roundtrip_tol(j) for j in J])
        assert np.all(err <= tol)
        assert np.median(err) < 1e-12


@pytest.mark.parametrize("n", [3, 4, 5, 8, 12])
def test_roundtrip_planar_bends_through_base_axis(n):
    """No twist, gamma = 0: the arm bends in the xz plane through the base axis, where the paper's Eq. (8)
    divides by zero. Every section is then a tangent case (O_i lies in the plane of its three centres);
    the robust form solves short chains to 1e-9 wherever O_{i+2} is not nearly on the line O_0-O_{i+1}
    (j/s >= 1e-2). Elsewhere, and along long chains where a section's rounding passes to the next, a
    tangent section moves like the square root of that rounding (MATH.md): the median stays at 1e-9, the
    worst case (n = 12) at 1e-3."""
    c = Chain.uniform(n, twist=0.0)
    rng = np.random.default_rng(10 + n)
    beta = rng.uniform(-LIM, LIM, (500, n))
    gamma = np.zeros((500, n))
    J, d, br, sol = roundtrip(c, beta, gamma)
    assert np.abs(J[..., 1]).max() == 0.0
    r0 = d[:, 1] if n > 3 else c.lengths[0]
    _, _, _, defined = sphere_intersection_paper(J[:, n - 1], c.lengths[n - 2], J[:, n], d[:, 0], r0)
    assert not defined.any()
    assert sol.feasible.all()
    jmin = np.full(len(J), np.inf)
    for i in range(n - 2, 0, -1):
        u1, u2 = J[:, i + 1], J[:, i + 2]
        ex = u1 / np.linalg.norm(u1, axis=1)[:, None]
        w = u2 - (u2 * ex).sum(1)[:, None] * ex
        jmin = np.minimum(jmin, np.linalg.norm(w, axis=1) / np.linalg.norm(u2, axis=1))
    err = np.maximum(np.abs(sol.beta - beta).max(1), np.abs(sol.gamma - gamma).max(1))
    good = jmin >= 1e-2
    assert good.mean() > 0.25
    assert np.median(err) <= 1e-9
    assert err.max() <= 1e-3
    if n <= 5:
        assert err[good].max() <= 1e-9
        np.testing.assert_allclose(sol.joints[good], J[good], atol=1e-9)


@pytest.mark.parametrize("n", [3, 5, 12])
def test_straight_arm(n):
    """All angles zero: the centres are collinear and the spheres only touch (MATH.md): solved to 1e-6."""
    c = Chain.uniform(n)
    J, d, br, sol = roundtrip(c, np.zeros(n), np.zeros(n))
    assert sol.feasible and not sol.degenerate and sol.within_limits
    np.testing.assert_allclose(sol.beta, 0, atol=1e-6)
    np.testing.assert_allclose(sol.gamma, 0, atol=1e-6)
    np.testing.assert_allclose(sol.joints, J, atol=1e-6)


def test_collinear_but_not_touching_is_degenerate_not_silently_wrong():
    """Last link pointing straight at the base and l_v4 < 2: O_3 may be anywhere on a circle around the
    base axis, all at the same distance from O_0 -> a whole circle of solutions, reported."""
    c = Chain.paper()
    T = np.eye(4)
    T[2, 3] = 5.0
    h = (1 - 1.95 ** 2 + 1) / 2                   # circle of spheres (O_4, 1), (O_5, 1.95) along z
    l_o3 = np.hypot(4 + h, np.sqrt(1 - h * h))
    d = np.array([1.95, l_o3, 1.95, 1.95, 1.95])
    sol = solve(c, T, d, [True, True, True])
    assert sol.degenerate and not sol.feasible and not sol.within_limits
    assert np.isnan(sol.beta).all()


def test_batched_equals_looped_and_infeasible_elements_do_not_spoil_others():
    c = Chain.paper()
    rng = np.random.default_rng(5)
    beta, gamma = rng.uniform(-LIM, LIM, (2, 6, 5))
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    d[2, 0] = 0.5                      # spheres miss for this element
    T = F[:, -1]
    sol = solve(c, T.reshape(2, 3, 4, 4), d.reshape(2, 3, 5), br.reshape(2, 3, 3))
    assert sol.beta.shape == (2, 3, 5) and sol.joints.shape == (2, 3, 6, 3) and sol.feasible.shape == (2, 3)
    assert sol.feasible.reshape(-1).tolist() == [True, True, False, True, True, True]
    assert sol.section_feasible.reshape(6, 3)[2].tolist() == [False, False, False]   # later sections unknown
    for k in range(6):
        one = solve(c, T[k], d[k], br[k])
        np.testing.assert_allclose(one.beta, sol.beta.reshape(6, 5)[k], atol=1e-15)
        assert bool(one.feasible) == bool(sol.feasible.reshape(6)[k])
    np.testing.assert_allclose(sol.beta.reshape(6, 5)[[0, 1, 3, 4, 5]], beta[[0, 1, 3, 4, 5]], atol=1e-8)


def test_large_batch_crosses_chunks():
    c = Chain.paper()
    rng = np.random.default_rng(6)
    beta, gamma = rng.uniform(-LIM, LIM, (2, 20001, 5))
    J, d, br, sol = roundtrip(c, beta, gamma)
    assert sol.feasible.all()
    assert np.median(np.abs(sol.beta - beta)) < 1e-12


def test_chunk_boundaries_do_not_change_any_field(monkeypatch):
    """solve() writes each chunk into slices of batch-last buffers: a chunk of 7 must give the same
    arrays, field by field, as one chunk, with infeasible elements in several chunks."""
    import importlib
    solve_module = importlib.import_module("gsj_core.solve")      # (gsj_core.solve is also the function)
    c = Chain.paper()
    rng = np.random.default_rng(16)
    beta, gamma = rng.uniform(-LIM, LIM, (2, 30, 5))
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    d[[3, 11, 12, 25], 0] = 0.5                       # spheres miss in these elements
    T, d, br = F[:, -1].reshape(5, 6, 4, 4), d.reshape(5, 6, 5), br.reshape(5, 6, 3)
    whole = solve(c, T, d, br)
    monkeypatch.setattr(solve_module, "CHUNK", 7)
    chunked = solve(c, T, d, br)
    for field in whole.__dataclass_fields__:
        a, b = getattr(whole, field), getattr(chunked, field)
        assert a.shape == b.shape, field
        np.testing.assert_array_equal(a, b, err_msg=field)
    assert (~whole.feasible).sum() == 4 and whole.joints.shape == (5, 6, 6, 3)
    assert np.isnan(whole.joints.reshape(30, 6, 3)[11]).all() and np.isfinite(whole.joints.reshape(30, 6, 3)[10]).all()


@pytest.mark.parametrize("n", [3, 5, 12])
def test_single_target_path_equals_the_batched_one(n):
    """One target runs the kernels on numpy scalars (solve's single-target path); every field must equal
    the batched result for that element, feasible or not."""
    c = Chain.paper() if n == 5 else Chain.uniform(n)
    rng = np.random.default_rng(40 + n)
    beta, gamma = rng.uniform(-LIM, LIM, (2, 60, n))
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    d[::7, 0] *= 0.3                                   # spheres miss for these
    whole = solve(c, F[:, -1], d, br)
    assert (~whole.feasible).sum() == 9
    for k in range(60):
        one = solve(c, F[k, -1], d[k], br[k])
        for field in whole.__dataclass_fields__:
            a, b = getattr(one, field), getattr(whole, field)[k]
            assert a.shape == b.shape, field
            if a.dtype == bool:
                assert np.array_equal(a, b), (k, field)
            else:
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-15, err_msg=f"{k} {field}")


def test_broadcast_one_pose_many_distances():
    c = Chain.paper()
    d = paper.DISTANCES + np.linspace(0, 0.02, 7)[:, None] * np.array([1, 0, 0, 0, 0])
    sol = solve(c, paper.tip_pose(), d, [True, False, True])
    assert sol.beta.shape == (7, 5)
    assert sol.position_error.max() < 1e-12


def test_angles_from_joints_inverts_forward():
    c = Chain.uniform(7)
    rng = np.random.default_rng(7)
    beta, gamma = rng.uniform(-LIM, LIM, (2, 50, 7))
    b, g = angles_from_joints(c, forward(c, beta, gamma)[..., :3, 3])
    np.testing.assert_allclose(b, beta, atol=1e-12)
    np.testing.assert_allclose(g, gamma, atol=1e-12)


def _pose():
    return paper.tip_pose()


@pytest.mark.parametrize("pose, dist, br, word", [
    (np.eye(3), paper.DISTANCES, [1, 1, 1], "tip_pose"),
    (np.full((4, 4), np.nan), paper.DISTANCES, [1, 1, 1], "tip_pose"),
    (np.diag([2.0, 1, 1, 1]), paper.DISTANCES, [1, 1, 1], "orthonormal"),
    (np.diag([-1.0, 1, 1, 1]), paper.DISTANCES, [1, 1, 1], "reflection"),
    (np.r_[np.eye(4)[:3], [[0, 0, 1, 1]]], paper.DISTANCES, [1, 1, 1], "last row"),
    (_pose(), paper.DISTANCES[:4], [1, 1, 1], "distances"),
    (_pose(), np.r_[paper.DISTANCES[:4], np.inf], [1, 1, 1], "distances"),
    (_pose(), -paper.DISTANCES, [1, 1, 1], "distances"),
    (_pose(), paper.DISTANCES, [1, 1], "branches"),
    (_pose(), paper.DISTANCES, [1, 2, 1], "branches"),
    (_pose(), paper.DISTANCES, ["a", "b", "c"], "branches"),
    (np.stack([_pose()] * 2), np.stack([paper.DISTANCES] * 3), [1, 1, 1], "broadcast"),
])
def test_solve_bad_input(pose, dist, br, word):
    with pytest.raises(ValueError, match=word):
        solve(Chain.paper(), pose, dist, br)


def test_solve_bad_chain():
    with pytest.raises(ValueError, match="chain"):
        solve("paper", _pose(), paper.DISTANCES, [1, 1, 1])


def test_empty_batch():
    sol = solve(Chain.paper(), np.zeros((0, 4, 4)), np.zeros((0, 5)) + 1, np.zeros((0, 3), bool))
    assert sol.beta.shape == (0, 5)


def test_roll_error_matches_roll_angle_of_the_forward_kinematics():
    """solve's inline (structure-of-arrays) roll equals roll_angle on forward()'s tool rotation."""
    from gsj_core import roll_angle
    c = Chain.paper()
    sol = solve(c, paper.tip_pose(), paper.DISTANCES, BRANCHES)
    F = forward(c, sol.beta, sol.gamma)
    np.testing.assert_allclose(sol.roll_error, roll_angle(F[:, -1, :3, :3], paper.tip_pose()[:3, :3]), atol=1e-12)
