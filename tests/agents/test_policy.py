"""The learned planners: numpy MLP == torch policy, the shipped model loads and solves reproducibly, a
model trained for something else is refused with a clear message."""

from __future__ import annotations

import json
import os
import types

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gsj_env
from agents import model as P
from agents.errors import ModelMismatch


class _BoxEnv(gym.Env):
    """A tiny env with the gsj action space (3,) in [-1, 1], for building PPO policies without gsj_env."""

    def __init__(self, dim=11):
        self.observation_space = gym.spaces.Box(-2.0, 2.0, (dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, True, False, {}


@pytest.mark.parametrize("act", ["Tanh", "ReLU"])
def test_numpy_policy_equals_torch(act, tmp_path):
    import torch
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", _BoxEnv(), seed=0, device="cpu",
                policy_kwargs=dict(net_arch=dict(pi=[32, 16], vf=[8]), activation_fn=getattr(torch.nn, act)))
    with torch.no_grad():        # move the mean away from 0 so clipping is exercised too
        model.policy.action_net.bias.add_(torch.tensor([0.9, -0.9, 0.0]))
    path = str(tmp_path / "m.zip")
    model.save(path)
    P.export_numpy(path)
    pol = P.load_policy(path)
    assert pol.activation == act.lower() and pol.obs_dim == 11 and pol.act_dim == 3
    obs = np.random.default_rng(1).uniform(-2, 2, size=(64, 11)).astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    assert np.allclose(pol.act(obs), want, atol=1e-5)
    assert np.allclose(pol.act(obs[0]), want[0], atol=1e-5)          # single observation
    with torch.no_grad():
        v = model.policy.predict_values(torch.as_tensor(obs)).numpy()[:, 0]
    assert np.allclose(pol.value(obs), v, atol=1e-5)
    assert np.allclose(pol.std, np.exp(model.policy.log_std.detach().numpy()))
    # a zip without the npz export loads through torch and gives the same actions
    os.remove(str(tmp_path / "m.npz"))
    assert np.allclose(P.load_policy(path).act(obs), want, atol=1e-5)
    with pytest.raises(ModelMismatch, match="size"):
        pol.act(np.zeros(12))


def test_missing_and_bad_model_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        P.load_policy(str(tmp_path / "none.zip"))
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    from agents.planners import make_planner
    from agents.errors import UserError
    with pytest.raises(UserError, match="bad.zip: not a loadable PPO model"):   # unreadable: not a mismatch
        P.load_policy(str(bad))
    with pytest.raises(UserError, match="model file not found"):
        make_planner("policy", model=str(tmp_path / "none.zip"))


def _fake_problem(chain):
    return types.SimpleNamespace(chain=chain, observe=lambda s, J: np.zeros(3))


def test_mismatched_model_is_refused(tmp_path):
    from gsj_core import Chain
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", _BoxEnv(), seed=0, device="cpu", policy_kwargs=dict(net_arch=[8]))
    path = str(tmp_path / "m.zip")
    model.save(path)
    meta = {"chain": {"n": 5, "lengths": [1.0] * 5, "twists": [float(np.deg2rad(9))] * 5,
                      "beta_lo": [float(-np.deg2rad(25))] * 5, "beta_hi": [float(np.deg2rad(25))] * 5,
                      "gamma_lo": [float(-np.deg2rad(25))] * 5, "gamma_hi": [float(np.deg2rad(25))] * 5,
                      "link_radius": 0.2}, "obs_version": "some-old-layout"}
    (tmp_path / "m.json").write_text(json.dumps(meta))
    pol = P.load_policy(path)
    with pytest.raises(ModelMismatch, match="n = 6"):
        P.check_model(pol, _fake_problem(Chain.uniform(6)))
    with pytest.raises(ModelMismatch, match="another arm"):
        P.check_model(pol, _fake_problem(Chain.uniform(5, length=1.2)))
    with pytest.raises(ModelMismatch, match="observation version"):
        P.check_model(pol, _fake_problem(Chain.paper()))


def test_multi_arm_model_is_not_tied_to_one_chain(tmp_path):
    from gsj_core import Chain
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", _BoxEnv(), seed=0, device="cpu", policy_kwargs=dict(net_arch=[8]))
    path = str(tmp_path / "m.zip")
    model.save(path)
    chain5 = P.chain_dict(Chain.paper())
    (tmp_path / "m.json").write_text(json.dumps({"chain": chain5, "obs_version": "2",
                                                 "env_kwargs": {"arms": "mixed"}}))
    pol = P.load_policy(path)
    assert P.multi_arm(pol) and P.model_obs_version(pol) == 2
    for n in (4, 8, 12, 16):
        P.check_model(pol, _fake_problem(Chain.uniform(n)))
    # the same model without arms: tied to its chain
    (tmp_path / "m.json").write_text(json.dumps({"chain": chain5, "obs_version": "2"}))
    pol = P.load_policy(path)
    assert not P.multi_arm(pol)
    with pytest.raises(ModelMismatch, match="n = 8"):
        P.check_model(pol, _fake_problem(Chain.uniform(8)))
    (tmp_path / "m.json").write_text(json.dumps({"obs_version": "7", "env_kwargs": {"arms": "mixed"}}))
    with pytest.raises(ModelMismatch, match="observation version '7'"):
        P.check_model(P.load_policy(path), _fake_problem(Chain.uniform(8)))
    (tmp_path / "m.json").unlink()
    assert P.model_obs_version(P.load_policy(path)) == gsj_env.OBS_VERSION   # no JSON: the env's default


def test_shipped_model_names_its_layout():
    _shipped_or_skip()
    pol = P.load_policy()
    assert P.model_obs_version(pol) == 1 and not P.multi_arm(pol)
    from agents.observer import Observer
    with pytest.raises(ValueError, match="version"):
        Observer(3)


def _shipped_or_skip():
    path = P.default_model_path()
    if not os.path.isfile(path):
        pytest.skip("no shipped model yet (agents/models/tunnelreach_ppo.zip)")
    return path


def test_shipped_policy_solves_a_world_reproducibly():
    pytest.importorskip("gsj_env")
    _shipped_or_skip()
    from gsj_env import Problem, worlds
    from agents.planners import make_planner

    planner = make_planner("policy")
    ws = worlds.suite("heldout")[:20]
    results = []
    for w in ws:
        with Problem(w) as prob:
            results.append(planner.plan(prob, seed=0))
    assert any(r.success for r in results), [r.reason for r in results]
    w = ws[[r.success for r in results].index(True)]
    with Problem(w) as prob:
        a = planner.plan(prob, seed=0)
        b = planner.plan(prob, seed=7)            # deterministic: the seed does not matter
        assert a.success and b.success and np.array_equal(a.joints, b.joints)
        assert prob.check(a.joints).collides is False
        # the policy sees rays; its only collision queries measure the last placed link, which the
        # observation holds (n-3 of them: the tip link's is measured once per target, before the clock)
        assert a.queries <= prob.n - 3


def test_policy_search_is_seeded_and_at_least_as_good():
    pytest.importorskip("gsj_env")
    _shipped_or_skip()
    from gsj_env import Problem, worlds
    from agents.planners import make_planner

    pol = make_planner("policy")
    ps = make_planner("policy-search")
    for w in worlds.suite("heldout")[:10]:
        with Problem(w) as prob:
            r0 = pol.plan(prob, seed=0)
            s1 = ps.plan(prob, seed=1)
            s2 = ps.plan(prob, seed=1)
            assert s1.success == s2.success and (not s1.success or np.array_equal(s1.joints, s2.joints))
            if r0.success:
                assert s1.success


def test_policy_search_repairs_the_last_section():
    """A policy arm that fails only at the last section (links 1-2 or the joint box) is repaired there:
    the earlier placements are kept, O_1 moves, the answer is verified collision-free and in the box,
    for a few queries; ``repair=0`` turns it off; a bad value is refused naming the option."""
    pytest.importorskip("gsj_env")
    _shipped_or_skip()
    from gsj_env import Problem, worlds
    from agents.planners import make_planner

    pol = make_planner("policy")
    ps = make_planner("policy-search")
    off = make_planner("policy-search", repair=0)
    repaired = 0
    for w in worlds.suite("heldout")[:40]:
        with Problem(w) as prob:
            r = pol.plan(prob, seed=0)
            if r.success:
                continue
            s = ps.plan(prob, seed=0)
            assert s.success
            assert off.plan(prob, seed=0).info["repaired"] is False
            if not s.info["repaired"]:
                continue
            repaired += 1
            assert np.array_equal(s.joints[2:], r.joints[2:]) and not np.array_equal(s.joints[1], r.joints[1])
            assert prob.check(s.joints).collides is False and s.within_limits
            assert s.queries <= prob.n - 2 + 2 * 32
    assert repaired >= 1
    from agents.errors import UserError

    with pytest.raises(UserError, match="repair: expected an integer >= 0"):
        make_planner("policy-search", repair=-1)


def test_policy_search_depth_first_variant():
    """``strategy=dfs``: its own defaults (beam 4, samples 16, budget 5000) unless given, seeded, within
    its query budget (plus one batch, the check that crosses it), and every answer verified."""
    pytest.importorskip("gsj_env")
    _shipped_or_skip()
    from gsj_env import Problem, worlds
    from agents.planners import make_planner
    from agents.planners.policy_search import STRATEGY_DEFAULTS

    dfs = make_planner("policy-search", strategy="dfs")
    opts = dfs.options()
    assert (opts["beam"], opts["samples"], opts["budget"]) == (4, 16, 5000) == (
        STRATEGY_DEFAULTS["dfs"]["beam"], STRATEGY_DEFAULTS["dfs"]["samples"], 5000)
    assert make_planner("policy-search", strategy="dfs", beam=6).options()["beam"] == 6
    assert make_planner("policy-search").options()["beam"] == STRATEGY_DEFAULTS["beam"]["beam"]
    tight = make_planner("policy-search", strategy="dfs", budget=40, repair=0, policy_first=False)
    solved = 0
    for w in worlds.suite("heldout-hard")[:6]:
        with Problem(w) as prob:
            a, b = dfs.plan(prob, seed=3), dfs.plan(prob, seed=3)
            assert a.success == b.success and (not a.success or np.array_equal(a.joints, b.joints))
            if a.success:
                solved += 1
                assert prob.check(a.joints).collides is False and a.within_limits
            t = tight.plan(prob, seed=0)
            assert t.queries <= 40 + 2 * tight.beam
    assert solved >= 3


def test_policy_box_repair_moves_the_last_bend_into_the_joint_box():
    """``policy``'s repair (default on): where the network's arm ends outside the joint box, the nearest
    last bend inside it is taken, with no collision query; an arm already inside is left as it is; a bad
    ``repair`` is one line naming it."""
    _shipped_or_skip()
    from gsj_core import angles_from_joints
    from gsj_env import Problem, worlds
    from agents.errors import UserError
    from agents.planners import make_planner
    from agents.planners.policy import REPAIR

    assert make_planner("policy").options()["repair"] == REPAIR > 0
    raw, rep = make_planner("policy", repair=0), make_planner("policy")
    suite = worlds.suite("heldout")
    for k in (4, 37, 0):                    # 4, 37: the network's arm leaves the box; 0: it does not
        with Problem(suite[k]) as prob:
            a, b = raw.plan(prob, seed=0), rep.plan(prob, seed=0)
            assert a.queries == 0 and b.queries == 0
            if k == 0:
                assert a.success and b.success and np.array_equal(a.joints, b.joints)
                assert b.info["box_repaired"] is False
                continue
            assert not a.success and "outside the joint box" in a.reason
            assert b.success and b.info["box_repaired"] is True
            np.testing.assert_array_equal(b.joints[2:], a.joints[2:])          # only O_1 moved
            beta, gamma = angles_from_joints(prob.chain, b.joints)
            assert prob.chain.within_limits(beta, gamma)                      # independent of the planner
            assert prob.check(b.joints).collides is False
    with pytest.raises(UserError, match="repair"):
        make_planner("policy", repair=-1)


def test_policy_search_defaults_follow_the_model_in_use():
    """beam / samples not given: STRATEGY_DEFAULTS while the paper's model serves, MULTI_ARM_DEFAULTS while
    the multi-arm model serves an 8-joint arm (and back); given values are kept whatever the model."""
    from gsj_core import Chain
    from gsj_env import Problem, worlds
    from agents.planners import make_planner
    from agents.planners.policy_search import MULTI_ARM_DEFAULTS, STRATEGY_DEFAULTS

    shipped = P.shipped_model_paths()
    if len(shipped) < 2:
        pytest.skip("no shipped multi-arm model")
    snake8 = Chain.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "arms", "snake8.json"))
    auto, given = make_planner("policy-search"), make_planner("policy-search", beam=7, samples=2)
    assert MULTI_ARM_DEFAULTS["beam"] != STRATEGY_DEFAULTS["beam"]
    assert STRATEGY_DEFAULTS["beam"]["value_weight"] > 0 == MULTI_ARM_DEFAULTS["beam"]["value_weight"]
    for chain, defaults in ((snake8, MULTI_ARM_DEFAULTS), (None, STRATEGY_DEFAULTS)):
        with Problem(worlds.suite("heldout", chain=chain)[0], chain) as prob:
            for planner in (auto, given):
                planner.check_problem(prob)
            assert auto.model_path == (shipped[1] if chain is not None else shipped[0])
            for key in ("beam", "samples", "value_weight", "oracle_budget"):
                assert auto.options()[key] == defaults["beam"][key], key
            assert (given.options()["beam"], given.options()["samples"]) == (7, 2)
            res = auto.plan(prob, seed=0)
            assert res.success and prob.check(res.joints).collides is False


def test_policy_search_repairs_the_last_section_of_a_failed_round():
    """Step 3's repair: on held-out world 193 of the 8-joint arm (seed 0) the first round's complete arms
    all fail, and one partial arm's last bend re-chosen inside the box clears: solved in that round
    (verified here apart from the planner), where ``repair=0`` (and no oracle between rounds) needs a second
    round."""
    from gsj_core import Chain, angles_from_joints
    from gsj_env import Problem, worlds
    from agents.planners import make_planner

    if len(P.shipped_model_paths()) < 2:
        pytest.skip("no shipped multi-arm model")
    snake8 = Chain.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "arms", "snake8.json"))
    with Problem(worlds.suite("heldout", chain=snake8)[193], snake8) as prob:
        res = make_planner("policy-search").plan(prob, seed=0)
        assert res.success and res.info["beam_repaired"] is True and res.info["rounds"] == 1
        assert not res.info["policy_arm"] and not res.info["repaired"]
        assert prob.check(res.joints).collides is False
        beta, gamma = angles_from_joints(snake8, res.joints)
        assert snake8.within_limits(beta, gamma)
        off = make_planner("policy-search", repair=0, oracle_budget=0).plan(prob, seed=0)   # the repair alone
        assert off.info["beam_repaired"] is False and off.info["rounds"] == 2


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 12), st.integers(0, 3), st.integers(0, 2**31 - 1))
def test_unique_rows_is_numpys_unique(k, decimals, seed):
    """unique_rows: np.unique(a, axis=0) (rows sorted, duplicates dropped), on rows with repeats."""
    from agents.planners.policy_search import unique_rows

    rng = np.random.default_rng(seed)
    a = np.round(rng.normal(size=(k, 3)), decimals)
    a = np.concatenate([a, a[rng.integers(0, k, size=rng.integers(0, 4))]])
    np.testing.assert_array_equal(unique_rows(a), np.unique(a, axis=0))


def test_policy_search_runs_the_oracle_between_rounds():
    """``oracle_budget`` runs the oracle's search after a failed beam round (module doc, step 4): on
    held-out world 104 of the 8-joint arm (seed 0) the first round fails and the oracle's 600 queries find
    the arm, which is verified here apart from the planner; with 0 the beam searches alone (a second beam
    round); the default (150 for a multi-arm model) runs the oracle once, which fails there, before the
    second round; the same seed gives the same arm; a bad budget is refused by name."""
    from gsj_core import Chain, angles_from_joints
    from gsj_env import Problem, worlds
    from agents.errors import UserError
    from agents.planners import make_planner

    if len(P.shipped_model_paths()) < 2:
        pytest.skip("no shipped multi-arm model")
    snake8 = Chain.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "arms", "snake8.json"))
    with Problem(worlds.suite("heldout", chain=snake8)[104], snake8) as prob:
        auto = make_planner("policy-search", oracle_budget=600)
        res = auto.plan(prob, seed=0)
        assert auto.options()["oracle_budget"] == 600
        assert res.success and res.info["oracle_runs"] == 1 and res.info["oracle_solved"] is True
        assert res.info["rounds"] == 1 and not res.info["policy_arm"] and not res.info["repaired"]
        assert prob.check(res.joints).collides is False
        beta, gamma = angles_from_joints(snake8, res.joints)
        assert snake8.within_limits(beta, gamma)
        np.testing.assert_array_equal(auto.plan(prob, seed=0).joints, res.joints)
        off = make_planner("policy-search", oracle_budget=0).plan(prob, seed=0)
        assert off.success and off.info["oracle_runs"] == 0 and off.info["rounds"] == 2
        default = make_planner("policy-search")
        res = default.plan(prob, seed=0)
        assert default.options()["oracle_budget"] == 150
        assert res.success and res.info["oracle_runs"] == 1 and res.info["oracle_solved"] is False
        assert res.info["rounds"] == 2
    with pytest.raises(UserError, match="oracle_budget"):
        make_planner("policy-search", oracle_budget=-1)


@pytest.mark.parametrize("kwargs, version", [({"suite": "heldout", "obs_version": 1}, 1), ({"suite": "heldout"}, 2),
                                             ({"arms": "mixed", "pool_size": 2, "refresh_every": 3}, 2)])
def test_observer_reproduces_the_env_observation(kwargs, version):
    gym_env = pytest.importorskip("gsj_env")
    import gymnasium as gym
    from agents.observer import Observer

    env = gym.make("gsj/TunnelReach-v0", **kwargs)
    u = env.unwrapped
    obs_fn = Observer(version)
    rng = np.random.default_rng(0)
    checked = 0
    for ep in range(8):
        o, info = env.reset(seed=ep)
        done = False
        while not done:
            J = np.array(u._rows, float)
            mine = obs_fn(u.problem, u._section, J)
            assert np.allclose(mine, o, atol=1e-6), np.flatnonzero(np.abs(mine - o) > 1e-6)
            checked += 1
            o, r, done, tr, info = env.step(rng.uniform(-0.5, 0.5, 3).astype(np.float32))
    env.close()
    assert checked >= 8


@pytest.mark.parametrize("version", [1, 2])
def test_observer_many_is_the_observer_row_by_row(version):
    """Observer.many of B states: the rows Observer gives one by one, to the bit (float64), with the same
    rays counted, with and without the intervals given."""
    from gsj_env import Problem, worlds
    from agents.observer import Observer

    world = worlds.suite("heldout-hard")[4]
    obs_fn = Observer(version)
    with Problem(world) as prob:
        J = prob.start()
        for i in prob.sections:
            Js = np.stack([J, J, J])
            Js[1, i + 1] += 0.1
            r0 = prob.ray_count
            got = obs_fn.many(prob, i, Js)
            r1 = prob.ray_count
            want = np.stack([obs_fn(prob, i, S) for S in Js])
            assert got.dtype == np.float64 and np.array_equal(got, want) and r1 - r0 == prob.ray_count - r1
            given = prob.consts.intervals_many(i, Js[:, i + 1], Js[:, i + 2])
            assert np.array_equal(obs_fn.many(prob, i, Js, given), want)
            J = prob.with_joint(J, i, world.witness[i])


def test_model_set_gives_each_problem_the_first_model_that_fits(tmp_path, monkeypatch):
    """The shipped models in order: the n = 5 model (layout 1) for the paper's arm, the multi-arm model
    (layout 2) for any other arm; with one given file, that file or its mismatch."""
    from gsj_core import Chain
    from gsj_env import Problem, worlds
    from stable_baselines3 import PPO

    paths = []
    for name, dim, meta in (("five", 58, {"chain": P.chain_dict(Chain.paper()), "obs_version": "1"}),
                            ("arms", 62, {"chain": P.chain_dict(Chain.paper()), "obs_version": "2",
                                          "env_kwargs": {"arms": "mixed"}})):
        model = PPO("MlpPolicy", _BoxEnv(dim), seed=0, device="cpu", policy_kwargs=dict(net_arch=[8]))
        path = str(tmp_path / f"{name}.zip")
        model.save(path)
        (tmp_path / f"{name}.json").write_text(json.dumps(meta))
        paths.append(path)
    monkeypatch.setattr(P, "shipped_model_paths", lambda: list(paths))
    ms = P.ModelSet()
    c8 = Chain.uniform(8)
    with Problem(worlds.paper_world()) as p5, Problem(worlds.generate("train", 0, "validation", c8), c8) as p8:
        path, pol, obs = ms.pick(p5)
        assert path == paths[0] and obs.version == 1 and obs.spec(p5).size == 58
        path, pol, obs = ms.pick(p8)
        assert path == paths[1] and obs.version == 2 and obs.spec(p8).size == 62
        with pytest.raises(ModelMismatch, match="n = 5 joints"):
            P.ModelSet(paths[0]).pick(p8)
        assert P.ModelSet(paths[1]).pick(p5)[0] == paths[1]


def test_policy_search_detours_only_add_solved_targets():
    """Step 1's detours on the 200 validation worlds of the 8-joint arm: some targets are solved by a detour of the
    policy's arm (verified by the plan like every answer), none is lost, and where the beam gave the answer
    with and without detours it is the same answer (the detours draw from their own generator)."""
    from gsj_core import Chain
    from gsj_env import Problem, worlds
    from agents.planners import make_planner

    if len(P.shipped_model_paths()) < 2:
        pytest.skip("no shipped multi-arm model")
    snake8 = Chain.from_file(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "arms", "snake8.json"))
    on, off = make_planner("policy-search"), make_planner("policy-search", detours=0)
    assert on.detours > 0
    detoured = same_beam = 0
    for world in worlds.suite("validation", chain=snake8):
        with Problem(world, snake8) as prob:
            a, b = on.plan(prob, seed=3), off.plan(prob, seed=3)
        assert a.success >= b.success and b.info["detours"] == 0
        if a.info["detours"] and a.success and not a.info["rounds"]:
            detoured += 1
        if a.info["rounds"] and b.info["rounds"]:
            same_beam += 1
            np.testing.assert_array_equal(a.joints, b.joints)
            assert a.info["rounds"] == b.info["rounds"]
    assert detoured >= 5 and same_beam >= 5, (detoured, same_beam)


def test_observation_probe_is_computed_once_per_process(monkeypatch):
    """The probe is a property of this gsj_env's code: the second call (a model loaded later, a forked
    worker) returns the same numbers without building the paper's world again; each layout its own."""
    import gsj_env.worlds

    first, other = P.observation_probe(None, 2), P.observation_probe(None, 1)
    monkeypatch.setattr(gsj_env.worlds, "paper_world", lambda chain=None: pytest.fail("built the world again"))
    again = P.observation_probe(None, 2)
    assert again == first and again is not P.observation_probe(None, 2)    # a copy each time
    assert (len(first), len(other)) == (62, 58) and P.observation_probe(None, 1) == other
    with pytest.raises(ValueError, match="version"):
        P.observation_probe(None, 99)
