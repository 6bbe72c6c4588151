"""One policy for many arms: the arm sampler, the env's ``arms=`` kwarg, and observation version 2
(ArmObservation) whose size does not depend on n, checked against an independent numpy computation."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gsj_env
from gsj_core import Chain
from gsj_env import Problem
from gsj_env import worlds as W
from gsj_env.arms import MIXED, ArmSampler, arm_sampler
from gsj_env.chainconsts import ChainConstants
from gsj_env.observation import FAN_A, RAY_A, WINDOW, ArmObservation, ReachObservation, layout


def make(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gym.make("gsj/TunnelReach-v0", **kw)


# ------------------------------------------------------------------------------ the sampler
@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_sampler_draws_inside_the_ranges(seed):
    c = ArmSampler().sample(np.random.default_rng(seed))
    r = MIXED
    assert r["n"][0] <= c.n <= r["n"][1]
    assert np.all((c.lengths >= r["length"][0]) & (c.lengths <= r["length"][1]))
    assert np.allclose(c.twists, c.twists[0]) and 0.0 <= math.degrees(c.twists[0]) <= r["twist_deg"][1]
    lim = math.degrees(c.beta_hi[0])
    assert r["limit_deg"][0] <= lim <= r["limit_deg"][1]
    for a in (c.beta_hi, c.gamma_hi, -c.beta_lo, -c.gamma_lo):
        assert np.allclose(np.degrees(a), lim)
    frac = c.link_radius / c.lengths.mean()
    assert r["radius_frac"][0] - 1e-12 <= frac <= r["radius_frac"][1] + 1e-12


def test_sampler_is_deterministic_and_fixed_ranges_fix_the_arm():
    a = ArmSampler().sample(np.random.default_rng(7))
    b = ArmSampler().sample(np.random.default_rng(7))
    assert a.n == b.n and np.array_equal(a.lengths, b.lengths) and a.link_radius == b.link_radius
    c = ArmSampler(n=(8, 8), length=(1.0, 1.0), twist_deg=(9, 9), limit_deg=(25, 25), radius_frac=(0.2, 0.2))
    c = c.sample(np.random.default_rng(0))
    p = Chain.uniform(8)
    assert c.n == 8 and np.allclose(c.lengths, 1.0) and np.allclose(c.twists, p.twists)
    assert np.allclose(c.beta_hi, p.beta_hi) and c.link_radius == pytest.approx(0.2)


@pytest.mark.parametrize("arms, match", [
    ("many", "arms: expected 'mixed'"),
    ({"m": (4, 8)}, "arms: unknown key 'm'"),
    ({"n": (3, 8)}, r"arms\['n'\]"),
    ({"n": (4.5, 8)}, r"arms\['n'\]: expected integers"),
    ({"length": (1.5, 0.5)}, r"arms\['length'\]"),
    ({"twist_deg": (0, float("nan"))}, r"arms\['twist_deg'\]"),
    ({"radius_frac": 0.2}, r"arms\['radius_frac'\]: expected a pair"),
    (3, "arms: expected"),
])
def test_sampler_errors_name_the_key(arms, match):
    with pytest.raises(ValueError, match=match):
        arm_sampler(arms)


# ------------------------------------------------------------------------------ the env
def test_env_arms_keyword_errors():
    with pytest.raises(ValueError, match="arms: only with a training family"):
        make(arms="mixed", suite="heldout")
    with pytest.raises(ValueError, match="obs_version"):
        make(arms="mixed", obs_version=1)
    with pytest.raises(ValueError, match="obs_version"):
        make(obs_version=3)


def _episode(env, seed, steps=40):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        out.append(obs)
        if term:
            obs, _ = env.reset()
            out.append(obs)
    return out, env.unwrapped.chain


def test_env_arms_are_deterministic_per_seed_and_change_with_the_pool():
    kw = dict(arms="mixed", pool_size=2, refresh_every=3)
    e1, e2 = make(**kw), make(**kw)
    try:
        o1, c1 = _episode(e1, 11)
        o2, c2 = _episode(e2, 11)
        assert c1.n == c2.n and np.array_equal(c1.lengths, c2.lengths)
        assert len(o1) == len(o2) and all(np.array_equal(a, b) for a, b in zip(o1, o2))
        ns = set()
        for s in range(6):
            e1.reset(seed=100 + s)
            ns.add((e1.unwrapped.chain.n, float(e1.unwrapped.chain.lengths[0])))
        assert len(ns) > 1                     # other seeds, other arms
        # a new pool every 3 episodes draws a new arm, and the world is built for it
        e1.reset(seed=5)
        seen = []
        for _ in range(7):
            seen.append(e1.unwrapped.chain)
            assert e1.unwrapped.world.chain is e1.unwrapped.chain
            assert e1.unwrapped.world.witness.shape == (e1.unwrapped.chain.n + 1, 3)
            e1.reset()
        assert seen[0] is seen[2] and seen[3] is not seen[2] and seen[3] is seen[5] and seen[6] is not seen[5]
        assert all(e1.observation_space.contains(o) for o in o1)
    finally:
        e1.close()
        e2.close()


def test_witness_actions_succeed_on_drawn_arms():
    """The witness's own actions (Problem.action_for) complete every drawn arm's world: the env places
    joints of any arm exactly."""
    env = make(arms="mixed", pool_size=2, refresh_every=2).unwrapped
    try:
        for s in range(4):
            env.reset(seed=s)
            prob, wit = env.problem, env.world.witness
            J = prob.start()
            for i in prob.sections:
                a, ok = prob.action_for(i, J, wit[i])
                assert ok
                obs, r, term, trunc, info = env.step(np.asarray(a, np.float32))
                J = prob.with_joint(J, i, wit[i])
            assert term and info["is_success"], (s, env.chain.n, info["termination_reason"])
    finally:
        env.close()


# ------------------------------------------------------------------------------ observation 2
@pytest.mark.parametrize("n", range(4, 17))
def test_same_observation_size_for_every_n(n):
    size = ArmObservation(ChainConstants(Chain.uniform(n))).size
    assert size == ArmObservation(ChainConstants(Chain.paper())).size == 4 + 3 + 3 + 4 * WINDOW + 2 + 3 + 6 + 6 + 10 + 13
    assert ReachObservation(ChainConstants(Chain.uniform(n))).size == (n - 2) + 4 * n + 22 + 13   # layout 1 grows


def _independent(prob, chain, section, J, frame_np, fan_np):
    """ArmObservation from its definition (docstring), in numpy: the frame from J alone."""
    n, i = chain.n, section
    O = np.asarray(J, float)
    p1, e1, e2, e3, q = frame_np(J, i)
    F = np.stack([e1, e2, e3])
    L = chain.lengths[i]
    r_left = chain.lengths[: i + 1].sum()
    tip = prob.tip
    an, pn = np.asarray(tip.a_n), np.asarray(tip.p_n)
    out = [min(i, 16) / 16, i == 1, i == 2, i == 3]
    out += list(F @ q / r_left) + list(F @ an)
    win, mask = [], []
    for k in range(i + 3, i + 3 + WINDOW):
        if k <= n:
            win += list(F @ (O[k] - p1) / L)
            mask.append(1.0)
        else:
            win += [0.0, 0.0, 0.0]
            mask.append(0.0)
    out += win + mask
    iv = prob.interval(i, J)
    tmax = chain.max_bend[i + 1]
    out += [iv.theta_lo / tmax, iv.theta_hi / tmax]
    Q = np.linalg.norm(p1)
    A = math.acos(np.clip(e1 @ q / Q, -1, 1))
    out += [Q / r_left, A / math.pi, Q / L / 16]
    out += list(pn / chain.lengths.sum()) + list(an) + list(e1) + list(e2)
    lims = np.stack([-chain.beta_lo, chain.beta_hi, -chain.gamma_lo, chain.gamma_hi, chain.max_bend]).min(axis=0)
    out += [chain.lengths[i + 1] / L, chain.lengths[i - 1] / L, chain.lengths[:i].mean() / L,
            chain.link_radius / L, chain.max_bend[i + 1], chain.max_bend[i], lims[i + 1], lims[i], lims[0],
            abs(chain.twists[i])]
    ends = [tuple(p1 + RAY_A * L * d) for d in fan_np(FAN_A, e1, e2, e3)]
    out += prob.rays([tuple(p1)] * len(ends), ends)
    return np.clip(np.asarray(out, float), ArmObservation(prob.consts).low, ArmObservation(prob.consts).high)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_arm_observation_against_numpy(seed, frame_np, fan_np):
    """Every value of the layout from its definition, along the witness of a drawn arm's world."""
    chain = ArmSampler().sample(np.random.default_rng(seed))
    world = W.generate("train", seed, "validation", chain)
    with Problem(world, chain) as prob:
        spec = layout(2, prob.consts)
        J = prob.start()
        for i in prob.sections:
            got = prob.observe(i, J, spec=spec)
            want = _independent(prob, chain, i, J, frame_np, fan_np)
            assert got.shape == want.shape == (spec.size,)
            np.testing.assert_allclose(got, want, atol=2e-6, err_msg=f"section {i}, n {chain.n}")
            J = prob.with_joint(J, i, world.witness[i])


def test_env_observation_equals_problem_observe_for_any_arm():
    env = make(arms="mixed", pool_size=2, refresh_every=2).unwrapped
    try:
        for s in range(3):
            obs, _ = env.reset(seed=s)
            prob = env.problem
            assert obs.shape == env.observation_space.shape
            np.testing.assert_array_equal(obs, prob.observe(prob.sections[0], prob.start(), spec=env.obs_spec))
    finally:
        env.close()


def test_default_layout_is_version_2():
    assert gsj_env.OBS_VERSION == 2
    env = make(suite="paper")
    try:
        assert env.unwrapped.obs_spec.version == 2 and env.observation_space.shape == (62,)
    finally:
        env.close()
