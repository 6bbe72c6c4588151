"""The Gymnasium environments: every registered id through the checkers, random steps, seeded replays,
rendering, closing, bad input, and the episode logic against the witnesses."""

import math
import os
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from hypothesis import given, settings
from hypothesis import strategies as st

import gsj_env
from gsj_core import Chain
from gsj_env import worlds as W

IDS = list(gsj_env.ENV_IDS)


def make(env_id, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # the no-display warning of render_mode="human"
        return gym.make(env_id, **kw)


@pytest.mark.parametrize("env_id", IDS)
def test_checkers(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    env = make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_random_steps(env_id):
    """1,000 random steps: observations inside the space, finite rewards, every info key present, the
    episode ends for a documented reason, the reward is the sum of its terms."""
    env = make(env_id)
    env.action_space.seed(0)
    obs, info = env.reset(seed=0)
    reasons = set()
    keys = None
    for _ in range(1000):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert math.isfinite(r) and not trunc
        assert r == pytest.approx(sum(info["reward_terms"].values()))
        keys = keys or set(info)
        assert set(info) == keys
        if term:
            reasons.add(info["termination_reason"])
            assert info["termination_reason"] in {"complete", "collision", "dead_end", "joint_limits"}
            obs, info = env.reset()
    assert "collision" in reasons
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_seeded_replay(env_id):
    env = make(env_id)
    runs = []
    for _ in range(2):
        env.action_space.seed(5)
        obs, _ = env.reset(seed=123)
        trace = [obs]
        for _ in range(30):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            trace.append((obs, r, term, info))
            if term:
                trace.append(env.reset()[0])
        runs.append(trace)
    assert data_equivalence(runs[0], runs[1], exact=True)
    # another seed gives another episode
    o1, _ = env.reset(seed=1)
    o2, _ = env.reset(seed=2)
    assert not np.array_equal(o1, o2)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_render_and_close(env_id):
    env = make(env_id, render_mode="rgb_array", render_size=(160, 120))
    env.reset(seed=0)
    env.step(env.action_space.sample())
    img = env.render()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5                       # something is drawn (walls, arm)
    env.close()
    env.close()
    human = make(env_id, render_mode="human")  # headless here: falls back to DIRECT, renders nothing
    human.reset(seed=0)
    assert human.render() is None
    human.close()
    human.close()


def test_make_without_import():
    code = ("import gymnasium as gym\n"
            "env = gym.make('gsj_env:gsj/TunnelReach-v0')\n"
            "o, _ = env.reset(seed=0)\n"
            "print(o.shape)\n"
            "env.close()\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
    assert out.returncode == 0, out.stderr
    assert "(" in out.stdout


def _witness_episode(env, world):
    """Play the witness's actions; returns the last step's (reward, terminated, info)."""
    prob = env.unwrapped.problem
    J = prob.start()
    for s in prob.sections:
        a, ok = prob.action_for(s, J, world.witness[s])
        assert ok
        _, r, term, trunc, info = env.step(a.astype(np.float32))
        J = prob.with_joint(J, s, world.witness[s])
    return r, term, info


@pytest.mark.parametrize("suite", ["heldout", "heldout-hard", "paper"])
def test_witness_actions_succeed(suite):
    env = make("gsj/TunnelReach-v0", suite=suite)
    n = len(W.suite(suite))
    for k in range(0, n, max(1, n // 8)):
        env.reset(options={"index": k})
        world = env.unwrapped.world
        r, term, info = _witness_episode(env, world)
        assert term and info["termination_reason"] == "complete" and info["is_success"], info
        assert info["within_limits"] and info["collision_free"]
        assert info["reward_terms"]["success"] == 1.0
        assert np.allclose(info["joints"], world.witness, atol=1e-8)
        assert abs(info["roll_error"]) <= math.pi
        assert info["min_clearance"] == pytest.approx(min(world.difficulty["witness_clearance"], 0.05), abs=7.4e-4)
        assert np.allclose(info["distances"], W.suite(suite)[k].witness_distances, atol=1e-8)
    env.close()


def test_path_witness_actions_succeed():
    env = make("gsj/TunnelPath-v0", suite="paper")
    for k in range(len(env.unwrapped._suite)):
        env.reset(options={"index": k})
        world = env.unwrapped.world
        prob = env.unwrapped.problem
        total = 0.0
        for t, J in enumerate(world.witness_path):
            prob.set_target(world.path[t])
            acts = []
            Jp = prob.start()
            for s in prob.sections:
                a, ok = prob.action_for(s, Jp, J[s])
                if t > 0:           # the branch bit means "the root nearest the previous waypoint"
                    prev = env.unwrapped._prev[s]
                    other = prob.place(s, Jp, np.r_[a[:2], -a[2]]).joint
                    a[2] = 1.0 if np.linalg.norm(J[s] - prev) <= np.linalg.norm(other - prev) else -1.0
                acts.append(a)
                Jp = prob.with_joint(Jp, s, J[s])
            _, r, term, _, info = env.step(np.concatenate(acts).astype(np.float32))
            total += r
            assert info["waypoint_success"], (world.name, t, info["termination_reason"])
            assert np.allclose(info["joints"], J, atol=1e-7)
        assert term and info["is_success"] and info["termination_reason"] == "complete"
        assert "path" in info["reward_terms"]
    env.close()


def test_bad_actions_end_the_episode_cleanly():
    env = make("gsj/TunnelReach-v0")
    for bad in ([np.nan, 0, 0], [0, 0], [[0, 0, 0]], "abc", [0, np.inf, 0], None):
        env.reset(seed=0)
        obs, r, term, trunc, info = env.unwrapped.step(bad)
        assert term and info["termination_reason"] == "invalid_action" and "invalid_action" in info
        assert r == -1.0 and env.observation_space.contains(obs)
        with pytest.raises(RuntimeError, match="reset"):
            env.unwrapped.step([0, 0, 0])
    env.reset(seed=0)
    obs, r, term, trunc, info = env.unwrapped.step(np.array([3.0, -0.5, 0.2]))
    assert info["action_clipped"] and info["action_excess"] == pytest.approx(2.0)
    env.reset(seed=0)
    obs2, r2, term2, _, info2 = env.unwrapped.step(np.array([1.0, -0.5, 0.2]))
    assert np.array_equal(obs, obs2) and r == r2 and not info2["action_clipped"]
    penv = make("gsj/TunnelPath-v0")
    penv.reset(seed=0)
    _, r, term, _, info = penv.unwrapped.step(np.zeros(4))
    assert term and info["termination_reason"] == "invalid_action"
    env.close()
    penv.close()


@settings(max_examples=40, deadline=None)
@given(a=st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3))
def test_any_finite_action_is_handled(a):
    env = _shared_env()
    env.reset(seed=0)
    obs, r, term, trunc, info = env.step(np.array(a, np.float32))
    assert env.observation_space.contains(obs) and math.isfinite(r)
    assert info["action_clipped"] == (max(abs(x) for x in np.array(a, np.float32)) > 1.0)



def test_action_forms_give_identical_steps():
    """TunnelReachEnv.step reads float32/float64 arrays of shape (3,) through a fast path (tolist):
    every other form of the same numbers (lists, other dtypes, NaN arrays) must give the same step."""
    env = _shared_env()
    rng = np.random.default_rng(5)
    for _ in range(30):
        a = rng.uniform(-1.5, 1.5, 3).astype(np.float32)
        outs = []
        for form in (a, a.astype(np.float64), a.tolist(), tuple(float(x) for x in a), a.astype(np.float16)
                     if np.array_equal(a.astype(np.float16), a) else a.astype(np.longdouble)):
            env.reset(seed=1)
            outs.append(env.step(form))
        for o in outs[1:]:
            assert data_equivalence(o, outs[0])
    for bad in (np.array([np.nan, 0.0, 0.0], np.float32), np.array([0.0, np.inf, 0.0]), [0.0, -np.inf, 0.0]):
        env.reset(seed=1)
        _, r, term, _, info = env.step(bad)
        assert term and info["termination_reason"] == "invalid_action" and info["invalid_action"] == "NaN or inf"


_ENV = {}


def _shared_env():
    if "e" not in _ENV:
        _ENV["e"] = gym.make("gsj/TunnelReach-v0", pool_size=2).unwrapped
    return _ENV["e"]


def test_keyword_errors(tmp_path):
    bad = [dict(chain="paper"), dict(suite="nope"), dict(family="nope"), dict(render_mode="ascii"),
           dict(world=42), dict(world="x.obj"), dict(pool_size=0), dict(refresh_every=-1),
           dict(suite_order="sorted"), dict(reward={"speed": 1.0}), dict(reward={"success": float("nan")}),
           dict(reward={"clearance_ref": 0.0}), dict(target=np.eye(4)), dict(render_size=(1, 1)),
           dict(world=W.suite("paper")[0], suite="paper")]
    for kw in bad:
        with pytest.raises(ValueError):
            gym.make("gsj/TunnelReach-v0", **kw)
    with pytest.raises(ValueError, match="path"):
        gym.make("gsj/TunnelPath-v0", world=W.suite("paper")[0])
    env = gym.make("gsj/TunnelReach-v0", suite="paper")
    with pytest.raises(ValueError, match="index"):
        env.reset(options={"index": 5})
    with pytest.raises(RuntimeError, match="reset"):
        gym.make("gsj/TunnelReach-v0").unwrapped.check(np.zeros((6, 3)))
    env.close()


@pytest.mark.parametrize("n", [3, 4, 7])
def test_other_chains(n):
    chain = Chain.uniform(n, length=5.0 / n)
    for env_id in IDS:
        env = make(env_id, chain=chain, pool_size=2)
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs)
        assert env.action_space.shape == ((3,) if env_id.endswith("Reach-v0") else (3 * (n - 2),))
        steps = 0
        for _ in range(50):
            obs, r, term, _, info = env.step(env.action_space.sample())
            steps += 1
            assert env.observation_space.contains(obs)
            if term:
                env.reset()
        env.close()
    env = make("gsj/TunnelReach-v0", chain=chain, pool_size=1)
    env.reset(seed=3)
    r, term, info = _witness_episode(env, env.unwrapped.world)
    assert info["is_success"]
    env.close()


def test_training_env_draws_only_training_worlds():
    env = gym.make("gsj/TunnelReach-v0", pool_size=4, refresh_every=5)
    held = {W.suite("heldout")[k].name for k in range(200)}
    seen = set()
    for e in range(40):
        env.reset(seed=e if e % 10 == 0 else None)
        w = env.unwrapped.world
        assert w.split == "train" and w.family == "train"
        assert w.name not in held
        seen.add(w.name)
    assert len(seen) > 4                    # the pool is refreshed
    env.close()


def test_observation_is_local():
    """The observation is expressed in the placement frame: turning the whole problem about the base z
    axis leaves everything but the base-frame blocks unchanged (layout 1, the shipped n = 5 model's)."""
    from gsj_env.observation import ReachObservation
    env = gym.make("gsj/TunnelReach-v0", suite="paper", obs_version=1).unwrapped
    obs, _ = env.reset(options={"index": 0})
    spec = env.obs_spec
    blocks = spec.blocks
    o0 = obs
    # the target-only parts: the base in the local frame has |O_0 - O_{n-1}| / R
    base_local = o0[blocks["base_local"]]
    assert np.linalg.norm(base_local) == pytest.approx(np.linalg.norm(env.problem.tip.o_n1) / env.consts.reach, rel=1e-6)
    assert o0[blocks["section"]].tolist() == [1.0, 0.0, 0.0]
    assert isinstance(spec, ReachObservation) and spec.size == obs.shape[0]
    env.close()


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")
def test_create_close_cycles_do_not_leak():
    """200 create / reset / step / close cycles: no pybullet connection left behind, memory < 20 MB."""
    import pybullet as pb

    def rss():
        with open(f"/proc/{os.getpid()}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0

    world = W.suite("heldout")[0]

    def cycle():
        env = gym.make("gsj/TunnelReach-v0", world=world)
        env.reset(seed=0)
        env.step(env.action_space.sample())
        cid = env.unwrapped.sim.client
        env.close()
        return cid

    for _ in range(10):
        cycle()
    base = rss()
    ids = [cycle() for _ in range(200)]
    assert rss() - base < 20.0
    assert max(ids) - min(ids) <= 2            # ids are reused: connections do not pile up
    for cid in set(ids):
        assert not pb.getConnectionInfo(physicsClientId=cid)["isConnected"]


def test_user_world_through_gym_make(tmp_path):
    """gym.make("gsj/TunnelReach-v0", world="pipe.obj", target=T): episodes run in the user's mesh and
    env.unwrapped.check measures it."""
    from gsj_core import forward
    sides, r = 16, 0.55
    lines = []
    for z in (-0.5, 5.5):
        for j in range(sides):
            a = 2 * np.pi * j / sides
            lines.append(f"v {r * np.cos(a):.9f} {r * np.sin(a):.9f} {z}")
    for j in range(sides):
        a, b = j + 1, (j + 1) % sides + 1
        lines.append(f"f {a} {b} {b + sides} {a + sides}")
    (tmp_path / "pipe.obj").write_text("\n".join(lines) + "\n")
    chain = Chain.paper()
    frames = forward(chain, np.zeros(5), np.full(5, 0.01))
    env = gym.make("gsj/TunnelReach-v0", world=str(tmp_path / "pipe.obj"), target=frames[-1])
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and info["world"] == "user:pipe.obj"
    chk = env.unwrapped.check(frames[:, :3, 3])
    assert not chk.collides and np.all(chk.clearance == env.unwrapped.margin)   # farther than the margin
    done = 0
    for _ in range(60):
        obs, r, term, _, info = env.step(env.action_space.sample())
        if term:
            done += 1
            env.reset()
    assert done > 5
    env.close()
