"""Observation layout 1 (ReachObservation, the paper's arm's model) from its definition in numpy, and the
ended observations of both layouts (``build(..., done=True)``) against ``ended`` of the live one.
Layout 2's values are checked against numpy in test_arms.py."""

import math

import numpy as np
import pytest

import gsj_env.observation as obsmod
from gsj_core import Chain
from gsj_env import Problem
from gsj_env import worlds as W
from gsj_env.observation import FAN_A, RAY_A, RAY_B, layout


def _independent_v1(prob, chain, section, J, fan_b, frame_np, fan_np):
    """ReachObservation from the module doc's table, in numpy: the frame from J alone."""
    n, i = chain.n, section
    O = np.asarray(J, float)
    p1, e1, e2, e3, q = frame_np(J, i)
    F = np.stack([e1, e2, e3])
    R = chain.lengths.sum()
    tip = prob.tip
    an, pn = np.asarray(tip.a_n), np.asarray(tip.p_n)
    out = [0.0] * (n - 2)
    out[n - 2 - i] = 1.0
    out += list(F @ q / R) + list(F @ an)
    placed = np.isfinite(O[1:, 0])
    for k in range(1, n + 1):
        out += list(F @ (O[k] - p1) / R) if placed[k - 1] else [0.0, 0.0, 0.0]
    out += placed.astype(float).tolist()
    iv = prob.interval(i, J)
    tmax = chain.max_bend[i + 1]
    out += [iv.theta_lo / tmax, iv.theta_hi / tmax]
    Q = np.linalg.norm(p1)
    A = math.acos(np.clip(e1 @ q / Q, -1, 1))
    out += [Q / chain.lengths[: i + 1].sum(), A / math.pi]
    out += list(pn / R) + list(an) + list(e1) + list(e2)
    L = chain.lengths[i]
    ends = [tuple(p1 + RAY_A * L * d) for d in fan_np(FAN_A, e1, e2, e3)]
    origins = [tuple(p1)] * len(ends)
    qb = p1 + L * e1
    for d in fan_np(fan_b, e1, e2, e3):
        origins.append(tuple(qb))
        ends.append(tuple(qb + RAY_B * L * d))
    out += prob.rays(origins, ends)
    spec = layout(1, prob.consts)
    return np.clip(np.asarray(out, float), spec.low, spec.high)


@pytest.mark.parametrize("n, fan_b", [(5, ()), (8, ()), (5, ((0.0, 1), (30.0, 4)))])
def test_reach_observation_against_numpy(n, fan_b, monkeypatch, frame_np, fan_np):
    """Every value of layout 1 from its definition along the witness of a world (also with rays from the
    straight-ahead point, ``FAN_B``, which the shipped layout leaves empty)."""
    monkeypatch.setattr(obsmod, "FAN_B", fan_b)
    chain = Chain.paper() if n == 5 else Chain.uniform(n)
    world = W.generate("train", 3, "heldout", None if n == 5 else chain)
    with Problem(world, chain) as prob:
        spec = layout(1, prob.consts)
        assert spec.size == (n - 2) + 4 * n + 22 + 13 + sum(c for _, c in fan_b)
        J = prob.start()
        for i in prob.sections:
            got = spec.build(prob, i, J.tolist())
            want = _independent_v1(prob, chain, i, J, fan_b, frame_np, fan_np)
            assert got.dtype == np.float32 and got.shape == want.shape == (spec.size,)
            np.testing.assert_allclose(got, want, atol=2e-6, err_msg=f"section {i}")
            J = prob.with_joint(J, i, world.witness[i])


@pytest.mark.parametrize("version", [1, 2])
def test_ended_observation_is_ended_of_the_live_one(version):
    """``build(..., done=True)`` casts no ray and equals ``ended`` of the live observation (section /
    progress and interval blocks 0, rays 1, the rest the same), for every section of a witness."""
    chain = Chain.uniform(7)
    world = W.generate("train", 5, "heldout", chain)
    with Problem(world, chain) as prob:
        spec = layout(version, prob.consts)
        J = prob.start()
        for i in prob.sections:
            live = spec.build(prob, i, J.tolist())
            rays = prob.ray_count
            done = spec.build(prob, i, J.tolist(), done=True)
            assert prob.ray_count == rays
            assert np.array_equal(done, spec.ended(live)) and not np.array_equal(done, live)
            J = prob.with_joint(J, i, world.witness[i])


@pytest.mark.parametrize("version", [1, 2])
def test_build_many_is_build_row_by_row(version):
    """``build_many`` of B states equals ``build`` of each, to the bit, with as many rays counted: partial
    arms along a witness and the same shifted off it (some dead ends: the interval block 0)."""
    chain = Chain.uniform(8)
    world = W.generate("train", 2, "heldout", chain)
    rng = np.random.default_rng(version)
    with Problem(world, chain) as prob:
        spec = layout(version, prob.consts)
        J = prob.start()
        dead = 0
        for i in prob.sections:
            Js = np.repeat(J[None], 6, axis=0)
            Js[1:, i + 1] += rng.normal(scale=0.6, size=(5, 3))
            ok, table = prob.consts.intervals_many(i, Js[:, i + 1], Js[:, i + 2])
            dead += int((~ok).sum())
            r0 = prob.ray_count
            got = spec.build_many(prob, i, Js, ok, table)
            r1 = prob.ray_count
            want = np.stack([spec.build(prob, i, S.tolist()) for S in Js])
            assert got.dtype == np.float32 and np.array_equal(got, want)
            assert r1 - r0 == prob.ray_count - r1 == 6 * spec.n_rays
            J = prob.with_joint(J, i, world.witness[i])
        assert dead > 0
