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


def _rows_of_solve_target(P, tip, d, br):
    """solve_target row by row, laid out as solve_batch's float and bool buffers."""
    n = P.shape[1]
    fs, bs = [], []
    for b in range(tip.shape[0]):
        p, bb, gg, rot, sec = np.empty((n + 1, 3)), np.empty(n), np.empty(n), np.empty((3, 3)), np.empty(n - 2, bool)
        feas, degen, within, roll, pe, ae = K.solve_target(P, tip[b], d[b], br[b], p, bb, gg, rot, sec)
        fs.append(np.concatenate([bb, gg, p.reshape(-1), [roll, pe, ae]]))
        bs.append(np.concatenate([[feas, degen, within], sec]))
    return np.array(fs).reshape(-1, 5 * n + 6), np.array(bs, bool).reshape(-1, n + 1)


@settings(max_examples=40, deadline=None)
@given(n=st.sampled_from([3, 5, 12]), count=st.integers(0, 3 * K.BLOCK + 5), seed=st.integers(0, 2 ** 31))
def test_solve_batch_blocks_equal_solve_target_bit_for_bit(n, count, seed):
    """solve_batch's structure-of-arrays blocks (BLOCK lanes, a shorter last block) give every row exactly
    what solve_target gives it: feasible rows, rows whose spheres miss, rows out of the box, the straight
    arm (collinear centres, tangent intersections) and non-finite inputs (the kernel writes them anyway)."""
    c = Chain.paper() if n == 5 else Chain.uniform(n)
    P = K.chain_params(c)
    rng = np.random.default_rng(seed)
    beta, gamma = rng.uniform(-2 * LIM, 2 * LIM, (2, count, n))
    kind = rng.integers(0, 5, count)
    beta[kind == 3] = gamma[kind == 3] = 0.0           # the straight arm
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    d[kind == 1, 0] *= 0.3                             # spheres miss
    d[kind == 2] *= rng.uniform(0.9, 1.1, d[kind == 2].shape)
    tip = np.ascontiguousarray(F[:, -1].reshape(count, 16))
    tip[kind == 4, 3] = rng.choice([np.nan, np.inf], (kind == 4).sum()) if count else 0.0
    fout, bout = np.empty((count, 5 * n + 6)), np.empty((count, n + 1), bool)
    K.solve_batch(P, tip, d, br, fout, bout)
    want_f, want_b = _rows_of_solve_target(P, tip, d, br)
    np.testing.assert_array_equal(fout, want_f)
    np.testing.assert_array_equal(bout, want_b)


def test_solve_batch_vectorizes_across_targets(tmp_path):
    """The block loops compile to packed double-precision divisions and square roots (vectors of lanes),
    the point of the structure-of-arrays layout: a call to a non-inlined function or a conditional load
    in a lane loop (numba's builtin max, for one) silently turns them back into scalar code. Compiled
    afresh in a subprocess with an empty numba cache (numba shows no assembly for cached code)."""
    import os
    import subprocess
    import sys
    code = ("import numpy as np, gsj_core as G\n"
            "from gsj_core import kernels as K\n"
            "c = G.Chain.paper()\n"
            "K.solve_batch(K.chain_params(c), np.zeros((0, 16)), np.zeros((0, 5)), np.zeros((0, 3), bool),\n"
            "              np.empty((0, 31)), np.empty((0, 6), bool))\n"
            "asm = K.solve_batch.inspect_asm(K.solve_batch.signatures[0])\n"
            "print(asm.count('divpd'), asm.count('sqrtpd'))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    divpd, sqrtpd = map(int, out.stdout.split()[-2:])
    assert divpd > 0 and sqrtpd > 0, out.stdout


@settings(max_examples=60, deadline=None)
@given(count=st.integers(0, 3 * K.BLOCK + 5), seed=st.integers(0, 2 ** 31),
       faults=st.lists(st.tuples(st.sampled_from(["nan_pose", "last_row", "nan_dist", "zero_dist", "skew"]),
                                 st.floats(0, 1)), max_size=3))
def test_solve_batch_checks_block_by_block_as_check_inputs_does_at_once(count, seed, faults):
    """solve_batch runs check_inputs block by block and combines the codes: the same code as
    check_inputs on the whole batch (a non-finite pose anywhere first, then non-finite distances, a
    wrong last row, a distance <= 0), and when it is INPUT_OK the same worst deviation and det."""
    c = Chain.paper()
    P = K.chain_params(c)
    rng = np.random.default_rng(seed)
    beta, gamma = rng.uniform(-LIM, LIM, (2, count, 5))
    F = forward(c, beta, gamma)
    d, br = distances_from_joints(c, F[..., :3, 3])
    tip = np.ascontiguousarray(F[:, -1].reshape(count, 16))
    for kind, where in faults if count else []:
        r = min(int(where * count), count - 1)
        if kind == "nan_pose":
            tip[r, 5] = np.nan
        elif kind == "last_row":
            tip[r, 15] = 2.0
        elif kind == "nan_dist":
            d[r, 1] = np.inf
        elif kind == "zero_dist":
            d[r, 0] = 0.0
        else:
            tip[r, 0] *= 1.01
    fout, bout = np.empty((count, 31)), np.empty((count, 6), bool)
    got = K.solve_batch(P, tip, d, br, fout, bout)
    want = K.check_inputs(tip, d)
    assert got[0] == want[0]
    if want[0] == K.INPUT_OK:
        assert got[1] == want[1] and got[2] == want[2]
