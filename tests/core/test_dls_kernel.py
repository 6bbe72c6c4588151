"""The compiled DLS iteration (gsj_core.dls_kernel, ``dls_ik(compiled=True)``) against the numpy one it
re-implements, and its answers against forward kinematics (an independent computation)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain, dls_ik, forward


def _targets(chain, count, seed, scale):
    rng = np.random.default_rng(seed)
    beta = scale * rng.uniform(chain.beta_lo, chain.beta_hi, (count, chain.n))
    gamma = scale * rng.uniform(chain.gamma_lo, chain.gamma_hi, (count, chain.n))
    return forward(chain, beta, gamma)[:, -1]


@settings(max_examples=25, deadline=None)
@given(n=st.sampled_from([3, 5, 8]), seed=st.integers(0, 2**31 - 1), scale=st.floats(0.2, 1.0),
       max_step=st.sampled_from([None, 0.05, 0.2]), iters=st.integers(1, 120))
def test_compiled_equals_numpy(n, seed, scale, max_step, iters):
    """Same seeds, same targets: the same success, iteration counts and angles (to rounding)."""
    chain = Chain.uniform(n)
    tips = _targets(chain, 16, seed, scale)
    rng = np.random.default_rng(seed + 1)
    q0 = rng.uniform(np.concatenate([chain.beta_lo, chain.gamma_lo]), np.concatenate([chain.beta_hi, chain.gamma_hi]),
                     (16, 2 * n))
    a = dls_ik(chain, tips, q0=q0, iters=iters, tol=1e-7, max_step=max_step)
    b = dls_ik(chain, tips, q0=q0, iters=iters, tol=1e-7, max_step=max_step, compiled=True)
    assert b.beta.shape == a.beta.shape == (16, n) and b.success.shape == (16,)
    same = a.iterations == b.iterations
    assert same.mean() >= 0.9                       # a rounding difference may move a convergence by a step
    np.testing.assert_array_equal(a.success[same], b.success[same])
    np.testing.assert_allclose(b.beta[same], a.beta[same], atol=1e-8)
    np.testing.assert_allclose(b.gamma[same], a.gamma[same], atol=1e-8)
    np.testing.assert_allclose(b.position_error[same], a.position_error[same], atol=1e-9)


def test_compiled_answers_meet_the_target_inside_the_box():
    chain = Chain.paper()
    tips = _targets(chain, 64, seed=3, scale=0.8)
    res = dls_ik(chain, tips, iters=300, tol=1e-9, compiled=True)
    assert res.success.mean() > 0.5
    F = forward(chain, res.beta[res.success], res.gamma[res.success])[:, -1]
    np.testing.assert_allclose(F[:, :3, 3], tips[res.success][:, :3, 3], atol=1e-8)
    np.testing.assert_allclose(F[:, :3, 2], tips[res.success][:, :3, 2], atol=1e-8)
    assert bool(np.all(chain.within_limits(res.beta, res.gamma, tol=1e-12)))
    # out of reach: never converges, reported as such with its residual
    far = np.eye(4)
    far[2, 3] = 10.0 * float(np.sum(chain.lengths))
    miss = dls_ik(chain, far, iters=20, compiled=True)
    assert not bool(miss.success) and int(miss.iterations) == 20 and float(miss.position_error) > 1.0


def test_compiled_is_checked():
    with pytest.raises(ValueError, match="compiled: expected True or False"):
        dls_ik(Chain.paper(), np.eye(4), compiled="yes")
