"""The compiled kernels (gsj_core.kernels) against independent numpy computations, case by case."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain, distances_from_joints, forward, sphere_intersection
from gsj_core import kernels as K

LIM = np.deg2rad(25)


def _kernel_roots(c1, c2, r0, r1, r2):
    bx, by, bz, ezx, ezy, ezz, z, exists, tangent, degen = K.intersect(*c1, *c2, r0, r1, r2)
    base, ez = np.array([bx, by, bz]), np.array([ezx, ezy, ezz])
    return base + z * ez, base - z * ez, exists, tangent, degen


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2 ** 31), shrink=st.sampled_from([1.0, 0.5, 1e-6, 0.0]), kind=st.sampled_from(
    ["generic", "tangent", "miss", "collinear"]))
def test_intersect_equals_the_numpy_reference(seed, shrink, kind):
    """Roots and flags of kernels.intersect equal spheres.sphere_intersection (the numpy form), for
    generic, tangent (a point of the plane), missing and collinear configurations."""
    rng = np.random.default_rng(seed)
    c1, c2 = rng.normal(size=(2, 3)) * 2
    if kind == "collinear":
        c2 = c1 * rng.uniform(0.3, 2.0)
    p = rng.normal(size=3)
    if kind == "tangent":                       # p in the plane of the centres: the spheres touch
        n = np.cross(c1, c2)
        p = p - (p @ n) / (n @ n) * n
    p = p * (1 if kind != "generic" else shrink + 0.5)
    r0, r1, r2 = np.linalg.norm(p), np.linalg.norm(p - c1), np.linalg.norm(p - c2)
    if kind == "miss":
        r0 *= 0.1
    ref = sphere_intersection(np.zeros(3), r0, c1, r1, c2, r2)
    plus, minus, exists, tangent, degen = _kernel_roots(c1, c2, r0, r1, r2)
    assert exists == bool(ref.exists) and tangent == bool(ref.tangent) and degen == bool(ref.degenerate)
    if exists:
        np.testing.assert_allclose(plus, ref.plus, rtol=0, atol=1e-12)
        np.testing.assert_allclose(minus, ref.minus, rtol=0, atol=1e-12)


def test_place_section_puts_the_branch_on_its_side_of_the_plane():
    """branch True: O_i . (O_{i+1} x O_{i+2}) >= 0 (the convention of gsj_core.spheres), at the three
    distances asked for."""
    c = Chain.paper()
    P = K.chain_params(c)
    rng = np.random.default_rng(1)
    for _ in range(50):
        beta, gamma = rng.uniform(-LIM, LIM, (2, 5))
        J = forward(c, beta, gamma)[:, :3, 3]
        for branch in (True, False):
            p = J.copy()
            r0, lv = np.linalg.norm(J[2]), np.linalg.norm(J[4] - J[2])
            ok, degen = K.place_section(P, 2, p, r0, lv, branch)
            assert ok and not degen
            side = p[2] @ np.cross(p[3], p[4])
            assert (side >= 0) == branch
            np.testing.assert_allclose([np.linalg.norm(p[2]), np.linalg.norm(p[2] - p[3]), np.linalg.norm(p[4] - p[2])],
                                       [r0, c.lengths[2], lv], atol=1e-12)


def test_angles_target_inverts_forward_and_returns_its_tool_frame(forward_reference):
    c = Chain.uniform(7, twist=np.deg2rad(13))
    P = K.chain_params(c)
    rng = np.random.default_rng(2)
    for _ in range(30):
        beta, gamma = rng.uniform(-LIM, LIM, (2, 7))
        F = forward_reference(c.lengths, c.twists, beta, gamma)
        b, g, rot = np.empty(7), np.empty(7), np.empty((3, 3))
        tip = K.angles_target(P, np.ascontiguousarray(F[:, :3, 3]), b, g, rot)
        np.testing.assert_allclose(b, beta, atol=1e-12)
        np.testing.assert_allclose(g, gamma, atol=1e-12)
        np.testing.assert_allclose(rot, F[-1, :3, :3], atol=1e-12)
        np.testing.assert_allclose(tip, F[-1, :3, 3], atol=1e-12)


def test_chain_params_is_cached_and_read_only():
    c = Chain.paper()
    P = K.chain_params(c)
    assert K.chain_params(c) is P and not P.flags.writeable
    np.testing.assert_array_equal(P[0], c.lengths)
    np.testing.assert_allclose(P[1] ** 2 + P[2] ** 2, 1.0)
    assert K.chain_params(Chain.paper()) is not P                  # keyed by the chain object


@pytest.mark.parametrize("n, count", [(3, 7), (5, 8), (5, 9), (12, 5)])
def test_solve_batch_pairs_equal_solve_target_bit_for_bit(n, count):
    """solve_batch solves two targets at a time (_solve_pair) and an odd last one alone: every output of
    every row equals solve_target's on that row exactly, feasible rows and rows whose spheres miss."""
    c = Chain.paper() if n == 5 else Chain.uniform(n)
    P = K.chain_params(c)
    rng = np.random.default_rng(50 + n + count)
    beta, gamma = rng.uniform(-LIM, LIM, (2, count, n))
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    d[1::3, 0] *= 0.3                                  # spheres miss in these rows
    tip = np.ascontiguousarray(F[:, -1].reshape(count, 16))
    fout, bout = np.empty((count, 5 * n + 6)), np.empty((count, n + 1), bool)
    K.solve_batch(P, tip, d, br, fout, bout)
    assert not bout[1::3, 0].any() and bout[::3, 0].all()
    for b in range(count):
        p, bb, gg, rot, sec = np.empty((n + 1, 3)), np.empty(n), np.empty(n), np.empty((3, 3)), np.empty(n - 2, bool)
        feas, degen, within, roll, pe, ae = K.solve_target(P, tip[b], d[b], br[b], p, bb, gg, rot, sec)
        want = np.concatenate([bb, gg, p.reshape(-1), [roll, pe, ae]])
        np.testing.assert_array_equal(fout[b], want)
        np.testing.assert_array_equal(bout[b], np.concatenate([[feas, degen, within], sec]))
