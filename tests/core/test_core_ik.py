"""gsj_core.ik: the distances and branches chosen by the library, the full pose met, never a wrong success."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gsj_core import Chain, IKSolution, Solution, distances_from_joints, forward, ik, joint_centres, paper, solve
from gsj_core.ik import ik_bounds
from gsj_core.ik_coords import build, coords_near, reference_curve
from gsj_core.kernels import chain_params

LIM24 = np.deg2rad(24)


def _check_answers(chain, pose, sol, forward_reference, roll=True):
    """Every success: in the box, and the plain-matrix forward kinematics of its angles gives the pose."""
    ok = np.asarray(sol.success).reshape(-1)
    beta = np.asarray(sol.beta).reshape(-1, chain.n)
    gamma = np.asarray(sol.gamma).reshape(-1, chain.n)
    poses = np.asarray(pose).reshape(-1, 4, 4)
    for k in np.flatnonzero(ok):
        assert np.all(beta[k] >= chain.beta_lo - 1e-9) and np.all(beta[k] <= chain.beta_hi + 1e-9)
        assert np.all(gamma[k] >= chain.gamma_lo - 1e-9) and np.all(gamma[k] <= chain.gamma_hi + 1e-9)
        F = forward_reference(chain.lengths, chain.twists, beta[k], gamma[k])[-1]
        np.testing.assert_allclose(F[:3, 3], poses[k, :3, 3], atol=1e-9)
        np.testing.assert_allclose(F[:3, 2], poses[k, :3, 2], atol=1e-9)
        if roll:
            np.testing.assert_allclose(F[:3, :3], poses[k, :3, :3], atol=2e-9)


@settings(max_examples=25, deadline=None)
@given(n=st.sampled_from([5, 8, 12]), data=st.data(), roll=st.booleans())
def test_ik_reaches_poses_of_random_in_limit_angles(forward_reference, n, data, roll):
    """Random in-limit angles -> forward pose -> ik -> forward reproduces the pose to 1e-9, in the box."""
    c = Chain.uniform(n)
    lim = np.deg2rad(20)
    beta = data.draw(arrays(float, (n,), elements=st.floats(-lim, lim)))
    gamma = data.draw(arrays(float, (n,), elements=st.floats(-lim, lim)))
    seed = data.draw(st.integers(0, 2 ** 31))
    F = forward(c, beta, gamma)
    T = F[-1]
    sol = ik(c, T, roll=roll, seed=seed)
    assert isinstance(sol, IKSolution) and isinstance(sol, Solution)
    # the known limits of the search (ik's docstring): a nearly stretched arm, whose O_{n-1} lies within
    # 0.5% of the full reach of the first n-1 links, may go unsolved; so may poses of n = 8, 12 that
    # need a coherent shape (hypothesis finds them: nearly straight arms with one or two bends; the
    # rates on random angles are the tests below); a success is never wrong
    stretched = np.linalg.norm(F[-2, :3, 3]) > 0.995 * c.lengths[:-1].sum()
    assert bool(sol.success) or stretched or n > 5
    _check_answers(c, T, sol, forward_reference, roll)


def test_ik_rate_for_n8(forward_reference):
    """n = 8, angles uniform in +-24 deg (benchmarks/README.md has the rates on 1,000 poses)."""
    c = Chain.uniform(8)
    rng = np.random.default_rng(8)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 60, 8))
    T = forward(c, beta, gamma)[:, -1]
    five = ik(c, T, roll=False, seed=0)
    six = ik(c, T, seed=0)
    assert five.success.mean() >= 0.95 and six.success.mean() >= 0.9
    _check_answers(c, T, five, forward_reference, roll=False)
    _check_answers(c, T, six, forward_reference)


def test_ik_rate_for_n12(forward_reference):
    """n = 12, angles uniform in +-24 deg: the rates of the search with the reference-curve draws
    (benchmarks/README.md has the rates with and without them)."""
    c = Chain.uniform(12)
    rng = np.random.default_rng(12)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 40, 12))
    T = forward(c, beta, gamma)[:, -1]
    five = ik(c, T, roll=False, seed=0)
    six = ik(c, T, seed=0)
    assert five.success.mean() >= 0.95 and six.success.mean() >= 0.9
    _check_answers(c, T, five, forward_reference, roll=False)
    _check_answers(c, T, six, forward_reference)


def test_ik_success_rate_on_the_paper_arm_and_its_answers(forward_reference):
    """200 poses of angles uniform in +-24 deg: all solved with the roll (the benchmark: 1,000)."""
    c = Chain.paper()
    rng = np.random.default_rng(3)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 200, 5))
    T = forward(c, beta, gamma)[:, -1]
    sol = ik(c, T, seed=1)
    assert sol.success.mean() >= 0.99
    _check_answers(c, T, sol, forward_reference)
    assert np.abs(sol.roll_error[sol.success]).max() <= 1e-9


def test_ik_answer_is_solve_of_its_distances_and_branches():
    """The Solution fields are gsj_core.solve's for the distances and branches returned."""
    c = Chain.paper()
    rng = np.random.default_rng(4)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 30, 5))
    T = forward(c, beta, gamma)[:, -1]
    sol = ik(c, T, seed=2)
    ok = sol.success
    ref = solve(c, T[ok], sol.distances[ok], sol.branches[ok])
    for field in Solution.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(ref, field), getattr(sol, field)[ok], err_msg=field)


def test_ik_unreachable_poses_are_never_a_success():
    """Out of reach, behind the base, or reachable only outside the joint box: success False, NaN distances."""
    c = Chain.paper()
    far = np.eye(4)
    far[2, 3] = 6.0                                  # beyond the reach of 5
    behind = np.eye(4)
    behind[:3, :3] = np.diag([1.0, -1.0, -1.0])      # approach pointing down at the base
    behind[2, 3] = 2.0
    bent = forward(c, np.full(5, np.deg2rad(40)), np.zeros(5))[-1]      # needs 40 deg in every joint
    sol = ik(c, np.stack([far, behind, bent]), seed=0, samples=64)
    assert not sol.success.any()
    assert np.isnan(sol.distances[~sol.feasible]).all()
    sol5 = ik(c, np.stack([far, behind, bent]), seed=0, samples=64, roll=False)
    assert not sol5.success.any()


def test_ik_batched_equals_one_target_per_call_and_is_seeded():
    c = Chain.uniform(8)
    rng = np.random.default_rng(5)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 6, 8))
    T = forward(c, beta, gamma)[:, -1]
    whole = ik(c, T.reshape(2, 3, 4, 4), seed=7)
    assert whole.beta.shape == (2, 3, 8) and whole.distances.shape == (2, 3, 11) and whole.success.shape == (2, 3)
    again = ik(c, T.reshape(2, 3, 4, 4), seed=7)
    np.testing.assert_array_equal(whole.distances, again.distances)
    for k in range(6):
        one = ik(c, T[k], seed=7)
        assert one.success.shape == ()
        np.testing.assert_array_equal(one.distances, whole.distances.reshape(6, 11)[k])
        np.testing.assert_array_equal(one.beta, whole.beta.reshape(6, 8)[k])
    other = ik(c, T, seed=8)
    assert not np.array_equal(other.distances, whole.distances.reshape(6, 11))


def test_ik_without_roll_meets_position_and_approach():
    c = Chain.paper()
    sol = ik(c, paper.tip_pose(), roll=False, seed=0)
    assert sol.success and sol.position_error <= 1e-9 and sol.approach_error <= 1e-9
    full = ik(c, paper.tip_pose(), seed=0)
    assert full.success and abs(full.roll_error) <= 1e-9


def test_ik_n3_has_no_free_distance_to_close_the_roll():
    """n = 3: one distance (l_v2), so the roll is generally not closable; still never a wrong success."""
    c = Chain.uniform(3)
    rng = np.random.default_rng(6)
    beta, gamma = rng.uniform(-LIM24, LIM24, (2, 20, 3))
    T = forward(c, beta, gamma)[:, -1]
    five = ik(c, T, roll=False, seed=0)
    assert five.success.mean() >= 0.9
    assert np.all(five.position_error[five.success] <= 1e-9)
    six = ik(c, T, seed=0)
    assert np.all(np.abs(six.roll_error[six.success]) <= 1e-9)


@pytest.mark.parametrize("kwargs, word", [
    (dict(pose=np.eye(3)), "pose"), (dict(pose=np.full((4, 4), np.nan)), "pose"),
    (dict(pose=np.diag([2.0, 1, 1, 1])), "orthonormal"), (dict(pose=np.diag([-1.0, 1, 1, 1])), "reflection"),
    (dict(seed=-1), "seed"), (dict(seed=1.5), "seed"), (dict(samples=0), "samples"), (dict(tol=0.0), "tol"),
    (dict(roll="yes"), "roll"), (dict(chain="paper"), "chain"),
])
def test_ik_bad_input(kwargs, word):
    args = dict(chain=Chain.paper(), pose=paper.tip_pose())
    args.update(kwargs)
    chain, pose = args.pop("chain"), args.pop("pose")
    with pytest.raises(ValueError, match=word):
        ik(chain, pose, **args)


@pytest.mark.parametrize("n", [5, 8, 12])
def test_coords_near_a_true_configuration_rebuilds_it(n):
    """The reference-curve draws' map: with the joint centres of random in-limit angles (bent: a straight
    arm is the collinear case of Eq. 7-9) as the reference, coords_near gives coordinates that build
    those very centres, and its distances are those of the configuration (distances_from_joints)."""
    c = Chain.uniform(n)
    prm, bnd = chain_params(c), ik_bounds(c)
    m = c.n_distances
    rng = np.random.default_rng(n)
    for beta, gamma in rng.uniform(-np.deg2rad(20), np.deg2rad(20), (10, 2, n)):
        J = joint_centres(c, beta, gamma)
        t = np.ascontiguousarray(forward(c, beta, gamma)[-1].reshape(16))
        u, br, p, dist = np.empty(m), np.empty(n - 2, bool), np.empty((n + 1, 3)), np.empty(m)
        ctr = np.zeros(1, np.int64)
        assert coords_near(prm, bnd, t, np.array(J), u, br, p, dist, ctr)
        d_true, b_true = distances_from_joints(c, J)
        np.testing.assert_allclose(dist, d_true, atol=1e-9)
        # sections n-2 .. 2 follow the reference's side; section 1 keeps build's rule (the side nearer
        # the base axis), so O_1 is the configuration's own or its mirror in the plane (O_0, O_2, O_3)
        np.testing.assert_array_equal(br[:-1], b_true[:-1])
        rows = slice(0, n + 1) if br[-1] == b_true[-1] else slice(2, n + 1)
        np.testing.assert_allclose(p[rows], J[rows], atol=1e-9)
        assert np.all((u >= 0) & (u <= 1))
        p2, dist2 = np.empty((n + 1, 3)), np.empty(m)
        assert build(prm, bnd, t, u, br.copy(), p2, dist2, ctr)        # the coordinates alone rebuild it
        np.testing.assert_allclose(p2, p, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(n=st.sampled_from([6, 8, 12]), s0=st.floats(0.1, 3.0), s1=st.floats(0.1, 3.0), data=st.data())
def test_reference_curve_points_lie_on_the_hermite_curve_spaced_by_length(n, s0, s1, data):
    """reference_curve against a dense numpy evaluation of the same cubic Hermite curve: ends at O_0 and
    O_{n-1} (Eq. 4), the points on the curve, their arc-length positions in proportion to the links."""
    c = Chain.uniform(n, length=data.draw(st.floats(0.5, 2.0)))
    lim = np.deg2rad(20)
    beta = data.draw(arrays(float, (n,), elements=st.floats(-lim, lim)))
    gamma = data.draw(arrays(float, (n,), elements=st.floats(-lim, lim)))
    F = forward(c, beta, gamma)
    T = F[-1]
    q = T[:3, 3] - c.lengths[-1] * T[:3, 2]
    ref = np.full((n + 1, 3), np.nan)
    reference_curve(chain_params(c), np.ascontiguousarray(T.reshape(16)), s0, s1, ref)
    np.testing.assert_allclose(ref[0], 0, atol=1e-15)
    np.testing.assert_allclose(ref[n - 1], q, atol=1e-12)
    s = np.linspace(0, 1, 200001)[:, None]
    curve = ((-2 * s ** 3 + 3 * s ** 2) * q + (s ** 3 - 2 * s ** 2 + s) * s0 * np.array([0, 0, 1.0])
             + (s ** 3 - s ** 2) * s1 * T[:3, 2])
    arc = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    near = np.array([np.argmin(np.linalg.norm(curve - r, axis=1)) for r in ref[1:n - 1]])
    assert np.linalg.norm(curve[near] - ref[1:n - 1], axis=1).max() < 1e-4        # on the curve
    want = np.cumsum(c.lengths[:n - 2]) / c.lengths[:n - 1].sum()
    np.testing.assert_allclose(arc[near] / arc[-1], want, atol=0.01)            # 32-chord arc length


def test_ik_per_draw_kernels_have_no_reference_counting(tmp_path):
    """The public kernels that ik calls per draw are compiled without numba's reference counting (they
    allocate nothing; otherwise each call increments and decrements the count of its array arguments,
    atomically): their own compiled bodies call neither NRT_incref nor NRT_decref. Compiled afresh in a
    subprocess with an empty numba cache (numba shows no LLVM IR for cached code); the close_pose
    wrapper, which allocates, is the control that does."""
    import os
    import subprocess
    import sys
    code = ("import re, gsj_core as G, gsj_core.paper\n"
            "from gsj_core import ik_coords as C, ik_joint as J, kernels as K\n"
            "c = G.Chain.paper()\n"
            "G.ik(c, gsj_core.paper.tip_pose(), seed=0)\n"
            "w = (np.empty((6, 10)), np.empty((6, 6)), np.empty((3, 6)), np.empty((2, 5)), np.empty(10, bool))\n"
            "g = np.empty(12); J.tool_frame(np.ascontiguousarray(gsj_core.paper.tip_pose().reshape(16)), g)\n"
            "J.close_pose(K.chain_params(c), g, False, np.zeros(5), np.zeros(5), np.empty((6, 3)), *w, 3, 1e-12,\n"
            "             np.zeros(1, np.int64))\n"
            "for f in (J.close_pose_in, C.build, C.coords_near, C.reference_curve_in, K.solve_target,\n"
            "          K.angles_target, J.distances_of_centres, J.tool_frame, J.close_pose):\n"
            "    name = f.__name__\n"
            "    for block in re.split(r'\\n(?=define )', f.inspect_llvm(f.signatures[0])):\n"
            "        head = block.split('\\n', 1)[0]\n"
            "        m = re.search(r'@\"?([^\"(]+)', head)\n"
            "        if not head.startswith('define') or 'cpython' in head or 'cfunc' in head or m is None:\n"
            "            continue\n"
            "        if re.sub(r'B\\d+v\\d+B.*', '', m.group(1)).endswith(str(len(name)) + name):\n"
            "            print(name, block.count('@NRT_incref') + block.count('@NRT_decref'))\n"
            "            break\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", "import numpy as np\n" + code], env=env, capture_output=True,
                         text=True, check=True)
    counts = dict((name, int(k)) for name, k in (line.split() for line in out.stdout.splitlines()))
    assert len(counts) == 9, out.stdout
    assert counts.pop("close_pose") > 0, out.stdout                  # the control: it allocates, so it counts
    assert all(k == 0 for k in counts.values()), counts
