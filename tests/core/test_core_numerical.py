"""The damped-least-squares baseline (gsj_core.numerical): a yardstick for the closed form, not the paper."""

import numpy as np
import pytest

from gsj_core import Chain, forward
from gsj_core.numerical import _kinematics, dls_ik, dls_seed


def _targets(chain, count, seed, scale=1.0):
    """Tip poses of random in-limit configurations (scale < 1 shrinks the box: easier targets)."""
    rng = np.random.default_rng(seed)
    beta = scale * rng.uniform(chain.beta_lo, chain.beta_hi, (count, chain.n))
    gamma = scale * rng.uniform(chain.gamma_lo, chain.gamma_hi, (count, chain.n))
    return forward(chain, beta, gamma)[:, -1], beta, gamma


@pytest.mark.parametrize("n", [3, 5, 12])
def test_jacobian_matches_finite_differences(n):
    chain = Chain.uniform(n)
    rng = np.random.default_rng(n)
    q = rng.uniform(-0.4, 0.4, (2 * n, 4))
    pos, app, jac = _kinematics(chain, q)
    frames = forward(chain, q[:n].T, q[n:].T)
    np.testing.assert_allclose(pos.T, frames[:, -1, :3, 3], atol=1e-12)
    np.testing.assert_allclose(app.T, frames[:, -1, :3, 2], atol=1e-12)
    h = 1e-6
    for k in range(2 * n):
        dq = np.zeros((2 * n, 1))
        dq[k] = h
        p1, a1, _ = _kinematics(chain, q + dq)
        p0, a0, _ = _kinematics(chain, q - dq)
        np.testing.assert_allclose(jac[:3, k], (p1 - p0) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(jac[3:, k], (a1 - a0) / (2 * h), atol=1e-8)


@pytest.mark.parametrize("n", [5, 12])
def test_converges_on_easy_targets(n):
    chain = Chain.uniform(n)
    tip, _, _ = _targets(chain, 200, seed=1, scale=0.5)
    res = dls_ik(chain, tip)
    assert res.success.all()
    assert (res.position_error <= 1e-6).all() and (res.approach_error <= 1e-6).all()
    assert chain.within_limits(res.beta, res.gamma, tol=0.0).all()
    assert (res.iterations >= 1).all() and (res.iterations < 100).all()
    # independent check of the reported errors
    frames = forward(chain, res.beta, res.gamma)[:, -1]
    np.testing.assert_allclose(np.linalg.norm(frames[:, :3, 3] - tip[:, :3, 3], axis=-1), res.position_error,
                               atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(frames[:, :3, 2] - tip[:, :3, 2], axis=-1), res.approach_error,
                               atol=1e-12)


def test_seed_already_at_target_takes_no_step():
    chain = Chain.paper()
    seed = dls_seed(chain)
    np.testing.assert_array_equal(seed, np.zeros(10))
    tip = forward(chain, seed[:5], seed[5:])[-1]
    res = dls_ik(chain, tip)
    assert res.success and res.iterations == 0
    np.testing.assert_array_equal(res.beta, np.zeros(5))


def test_reports_failure_on_unreachable_targets():
    chain = Chain.paper()
    tip, _, _ = _targets(chain, 6, seed=2)
    far = tip.copy()
    far[:3, :3, 3] *= 2.0                       # beyond the reach of the arm (|p| > 5)
    far[3, :3, 3] = [0.0, 0.0, 5.5]
    far[4, :3, :3] = np.diag([1.0, -1.0, -1.0])  # in reach but pointing back at the base: outside the box
    far[5, :3, 3] = [0.0, 0.0, 0.3]
    res = dls_ik(chain, far, iters=60)
    assert not res.success[:6].any()
    assert (res.iterations == 60).all()
    assert ((res.position_error > 1e-6) | (res.approach_error > 1e-6)).all()
    assert chain.within_limits(res.beta, res.gamma, tol=0.0).all()     # clamped, never outside the box


def test_clamping_keeps_every_iterate_in_the_box():
    chain = Chain.uniform(5, limit=np.deg2rad(10.0))
    big = Chain.uniform(5)
    tip, _, _ = _targets(big, 50, seed=3)            # many need more than 10 deg
    res = dls_ik(chain, tip, iters=50)
    assert chain.within_limits(res.beta, res.gamma, tol=0.0).all()
    assert not res.success.all()
    assert np.all(res.success == ((res.position_error <= 1e-6) & (res.approach_error <= 1e-6)))


def test_batched_equals_looped():
    chain = Chain.uniform(6)
    tip, _, _ = _targets(chain, 12, seed=4)
    tip[3, :3, 3] *= 3.0                             # one failure in the batch
    rng = np.random.default_rng(5)
    q0 = rng.uniform(-0.2, 0.2, (12, 12))
    batch = dls_ik(chain, tip, q0, iters=80)
    assert not batch.success[3] and batch.success.sum() >= 9
    for k in range(12):
        one = dls_ik(chain, tip[k], q0[k], iters=80)
        assert one.beta.shape == (6,) and one.success.shape == ()
        assert one.success == batch.success[k]
        assert one.iterations == batch.iterations[k]
        np.testing.assert_allclose(one.beta, batch.beta[k], atol=1e-12)
        np.testing.assert_allclose(one.gamma, batch.gamma[k], atol=1e-12)
        np.testing.assert_allclose(one.position_error, batch.position_error[k], atol=1e-12)


def test_leading_shapes_broadcast():
    chain = Chain.uniform(4)
    tip, _, _ = _targets(chain, 6, seed=6, scale=0.5)
    res = dls_ik(chain, tip.reshape(2, 3, 4, 4))
    assert res.beta.shape == (2, 3, 4) and res.success.shape == (2, 3) and res.iterations.shape == (2, 3)
    flat = dls_ik(chain, tip)
    np.testing.assert_allclose(res.beta.reshape(6, 4), flat.beta, atol=1e-12)
    empty = dls_ik(chain, np.zeros((0, 4, 4)))
    assert empty.beta.shape == (0, 4) and empty.success.shape == (0,)


@pytest.mark.parametrize("kwargs, name", [
    (dict(tip_pose=np.full((4, 4), np.nan)), "tip_pose"),
    (dict(tip_pose=np.ones((3, 4))), "tip_pose"),
    (dict(tip_pose=2 * np.eye(4)), "tip_pose"),
    (dict(q0=np.zeros(9)), "q0"),
    (dict(q0=np.full(10, 1.0)), "q0"),
    (dict(q0=[np.inf] * 10), "q0"),
    (dict(q0=np.zeros((3, 10))), "tip_pose, q0"),
    (dict(iters=0), "iters"),
    (dict(iters=2.5), "iters"),
    (dict(iters=True), "iters"),
    (dict(damping=0.0), "damping"),
    (dict(damping=np.nan), "damping"),
    (dict(tol=-1e-6), "tol"),
    (dict(max_step=0.0), "max_step"),
    (dict(chain="paper"), "chain"),
])
def test_bad_input_raises_naming_the_argument(kwargs, name):
    args = dict(chain=Chain.paper(), tip_pose=np.broadcast_to(np.eye(4), (2, 4, 4)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"^{name}:"):
        dls_ik(**args)
