"""gsj_core.continuity.solve_continuous: the closed form with each root of Eq. (9) nearest a reference,
checked against gsj_core.solve, the forward kinematics of a plain reference and the mirror root."""

import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from gsj_core import Chain, angles_from_joints, distances_from_joints, forward, solve
from gsj_core.continuity import solve_continuous

LIM = np.deg2rad(25)


def _config(chain, seed):
    rng = np.random.default_rng(seed)
    beta = rng.uniform(-LIM, LIM, chain.n) * 0.9
    gamma = rng.uniform(-LIM, LIM, chain.n) * 0.9
    F = forward(chain, beta, gamma)
    J = F[:, :3, 3].copy()
    J[0] = 0.0
    return F[-1], J, beta, gamma


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.sampled_from([3, 4, 5, 7]))
@example(seed=905, n=7)                                        # a tangent section (below)
def test_reference_itself_is_found(seed, n, roundtrip_tol):
    """With the configuration itself as reference, its own distances give it back, branches included.

    A branch may differ only where the two roots of Eq. (9) coincide to rounding (a section nearly tangent,
    O_i within ~1e-6 of the plane of O_0, O_{i+1}, O_{i+2}: MATH.md): there the configuration's own branch
    gives the same joints as the reported one."""
    chain = Chain.uniform(n)
    T, J, beta, gamma = _config(chain, seed)
    d, br = distances_from_joints(chain, J)
    sol = solve_continuous(chain, T, d, J)
    assert bool(sol.feasible)
    tol = max(1e3 * roundtrip_tol(J), 1e-8)
    np.testing.assert_allclose(sol.joints, J, atol=tol)
    if not np.array_equal(sol.branches, br):
        own = solve(chain, T, d, br)
        assert bool(own.feasible)
        np.testing.assert_allclose(own.joints, sol.joints, atol=tol)


def test_tangent_section_branch_is_either():
    """The case hypothesis found (seed 905, n = 7): section 5 is tangent to 8e-7, the reported branch differs
    from the configuration's and both give the same joints; a well-conditioned section's mirror does not."""
    chain = Chain.uniform(7)
    T, J, _, _ = _config(chain, 905)
    d, br = distances_from_joints(chain, J)
    sol = solve_continuous(chain, T, d, J)
    assert bool(sol.feasible)
    flipped = br.copy()
    flipped[0] = ~flipped[0]                                   # section n - 2 = 5, the tangent one
    np.testing.assert_allclose(solve(chain, T, d, flipped).joints, J, atol=1e-5)
    flipped = br.copy()
    flipped[-1] = ~flipped[-1]                                 # section 1, conditioned 3e-4
    assert np.abs(solve(chain, T, d, flipped).joints - J).max() > 1e-3


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1))
def test_nearest_root_and_agreement_with_solve(seed, forward_reference):
    """Another reference: the result is gsj_core.solve with the branches it reports; each section's root
    is at least as near the reference as its mirror (the other branch of that section, the earlier
    sections kept); the tip is met (forward kinematics by plain 4x4 products)."""
    chain = Chain.paper()
    T, J, _, _ = _config(chain, seed)
    _, Jref, _, _ = _config(chain, seed + 1)
    rng = np.random.default_rng(seed)
    d0 = distances_from_joints(chain, J)[0]
    D = np.abs(d0 + rng.normal(0.0, 0.003, (16, chain.n_distances)))
    D[0] = d0                                                  # always feasible
    sol = solve_continuous(chain, T, D, Jref)
    ref = solve(chain, T, D, sol.branches)
    np.testing.assert_array_equal(sol.feasible, ref.feasible)
    f = sol.feasible
    assert f.any()
    np.testing.assert_allclose(sol.joints[f], ref.joints[f], atol=1e-9)
    for k in np.flatnonzero(f):
        for s, i in enumerate(range(chain.n - 2, 0, -1)):
            flip = sol.branches[k].copy()
            flip[s] = ~flip[s]
            other = solve(chain, T, D[k], flip)
            if np.all(np.isfinite(other.joints[i])):
                assert (np.linalg.norm(sol.joints[k, i] - Jref[i])
                        <= np.linalg.norm(other.joints[i] - Jref[i]) + 1e-12)
        b, g = angles_from_joints(chain, sol.joints[k])
        F = forward_reference(chain.lengths, chain.twists, b, g)
        assert np.linalg.norm(F[-1, :3, 3] - T[:3, 3]) < 1e-9
        assert np.linalg.norm(F[-1, :3, 2] - T[:3, 2]) < 1e-9


def test_batch_shape_and_misses():
    """Leading axes are kept; distances whose spheres miss are infeasible with NaN joints."""
    chain = Chain.paper()
    T, J, _, _ = _config(chain, 3)
    d = distances_from_joints(chain, J)[0]
    D = np.stack([np.stack([d, d * 3.0]), np.stack([d, d])])
    sol = solve_continuous(chain, T, D, J)
    assert sol.joints.shape == (2, 2, 6, 3) and sol.branches.shape == (2, 2, 3) and sol.feasible.shape == (2, 2)
    assert sol.feasible.tolist() == [[True, False], [True, True]]
    assert np.isnan(sol.joints[0, 1]).all()


def test_mirror_reference_picks_mirror():
    """A reference on the other root of a section: the mirror configuration is picked (branch flipped)."""
    chain = Chain.paper()
    T, J, _, _ = _config(chain, 11)
    d, br = distances_from_joints(chain, J)
    for combo in itertools.product([True, False], repeat=3):
        other = solve(chain, T, d, np.array(combo))
        if not bool(other.feasible):
            continue
        sol = solve_continuous(chain, T, d, other.joints)
        np.testing.assert_allclose(sol.joints, other.joints, atol=1e-7)
        np.testing.assert_array_equal(sol.branches, combo)


@pytest.mark.parametrize("kw,msg", [
    ({"distances": np.ones(4)}, "distances"), ({"distances": -np.ones(5)}, "distances"),
    ({"reference": np.zeros((5, 3))}, "reference"), ({"tip_pose": np.eye(3)}, "tip_pose"),
    ({"distances": np.full(5, np.nan)}, "distances")])
def test_bad_input(kw, msg):
    chain = Chain.paper()
    T, J, _, _ = _config(chain, 0)
    args = {"tip_pose": T, "distances": distances_from_joints(chain, J)[0], "reference": J}
    args.update(kw)
    with pytest.raises(ValueError, match=msg):
        solve_continuous(chain, **args)
