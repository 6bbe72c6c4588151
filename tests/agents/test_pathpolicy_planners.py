"""The learned path planners (agents/paths/policy.py, policy_search.py) on small path suites: the policy's
configurations are the env's, every waypoint is verified again independently, budgets and seeds hold."""

from __future__ import annotations

import numpy as np
import pytest

from gsj_core import angles_from_joints, forward
from gsj_env import COLLISION_TOL, Problem
from gsj_env.envs.tunnel_path import TunnelPathEnv
from gsj_env.worlds import path_suite

from agents.errors import UserError
from agents.model import load_policy
from agents.paths import make_path_planner
from agents.paths.base import joint_steps


def _follow(planner, world, seed=0):
    with Problem(world) as prob:
        return planner.follow(prob, world.path, seed=seed)


def test_policy_is_the_envs_rollout_and_asks_no_collision_query(path_model):
    """Waypoint by waypoint the planner's joints are what gsj/TunnelPath-v0 places for the same model's
    deterministic actions (the env computes its observations itself), until the env's episode ends (at
    a collision the env places the joints down to the colliding link only: those are compared)."""
    pol = load_policy(path_model)
    planner = make_path_planner("policy", model=path_model)
    compared = 0
    for name in ("validation", "paper"):
        suite = path_suite(name)
        env = TunnelPathEnv(suite=name, suite_order="cycle")
        try:
            for k in range(3):
                res = _follow(planner, suite[k])
                assert res.queries == 0 and res.rays > 0
                obs, _ = env.reset(seed=0, options={"index": k})
                for t in range(res.n_waypoints):
                    obs, _, term, _, info = env.step(pol.act(obs).astype(np.float32))
                    placed = info["placed"]
                    if info["termination_reason"] != "dead_end":
                        assert np.allclose(res.joints[t][placed], info["joints"][placed], atol=1e-9)
                        compared += 1
                    if term:
                        break
        finally:
            env.close()
    assert compared >= 6


@pytest.mark.parametrize("spec", ["policy", "policy-search:start=none:budget=60", "policy-search:samples=8"])
def test_every_waypoint_verifies_independently(path_model, spec):
    """A waypoint reported solved is, in a fresh Problem: collision-free (per-link pybullet check), in the
    joint box, at the waypoint's pose by forward kinematics; the joint steps are the angles' own."""
    planner = make_path_planner(spec, model=path_model)
    suite = path_suite("validation")
    solved = 0
    for k in range(3):
        world = suite[k]
        res = _follow(planner, world, seed=k)
        assert res.n_waypoints == len(world.path) and len(res.waypoint_reason) == res.n_waypoints
        with Problem(world) as prob:
            for t in np.flatnonzero(res.waypoint_success):
                J = res.joints[t]
                prob.set_target(world.path[t])
                chk = prob.check(J)
                assert np.min(chk.clearance) > COLLISION_TOL
                beta, gamma = angles_from_joints(prob.chain, J)
                c = prob.chain
                assert np.all(beta <= c.beta_hi + 1e-9) and np.all(beta >= c.beta_lo - 1e-9)
                assert np.all(gamma <= c.gamma_hi + 1e-9) and np.all(gamma >= c.gamma_lo - 1e-9)
                T = forward(c, beta, gamma)[-1]
                assert np.allclose(T[:3, 3], world.path[t][:3, 3], atol=1e-6)
                assert np.allclose(T[:3, 2], world.path[t][:3, 2], atol=1e-6)
                solved += 1
        steps = joint_steps(res.beta, res.gamma)
        assert np.allclose(steps, res.joint_steps_deg, equal_nan=True)
        if res.completed >= 2:
            assert res.max_joint_step_deg == pytest.approx(np.max(steps[:res.completed - 1]))
    if spec != "policy":
        assert solved >= 20          # the search solves most of the 30 waypoints even with a 256-step model


def test_policy_search_honours_its_budget_and_its_seed(path_model):
    world = path_suite("validation")[1]
    planner = make_path_planner("policy-search:start=none:budget=12:repair=none", model=path_model)
    res = _follow(planner, world, seed=5)
    assert res.queries <= res.n_waypoints * 12
    again = _follow(planner, world, seed=5)
    assert np.array_equal(res.joints, again.joints, equal_nan=True) and res.queries == again.queries
    full = _follow(make_path_planner("policy-search", model=path_model), world, seed=5)
    assert set(full.info) == {"searched", "candidates", "beyond_step", "restarts", "exhausted", "stopped"}


def test_policy_search_keeps_the_steps_small_where_a_continuous_path_exists(path_model):
    """Insertion paths have a witness whose joints move <= 2 deg a waypoint: the search (even around a
    barely trained policy) follows most of them within 5 deg."""
    planner = make_path_planner("policy-search", model=path_model)
    suite = path_suite("validation")
    res = [_follow(planner, suite[k], seed=k) for k in range(4)]
    assert sum(r.success for r in res) >= 3
    assert sum(r.followed() for r in res) >= 2


def test_policy_search_repairs_a_path_its_passes_do_not_follow(path_model):
    """A search too small to follow a hard path (4 queries a waypoint, no restart): without a repair the
    path is not followed; with the continuation repair it is, and the info says the repair's
    configurations were kept; a path the passes follow is not repaired."""
    world = path_suite("validation-hard")[2]
    base = "policy-search:start=none:budget=4:reverse=false"
    bare = _follow(make_path_planner(base + ":repair=none", model=path_model), world, seed=0)
    fixed = _follow(make_path_planner(base, model=path_model), world, seed=0)
    assert not bare.followed() and "repaired" not in bare.info
    assert fixed.info["repaired"] is True and fixed.followed()
    assert fixed.queries > bare.queries
    easy = _follow(make_path_planner("policy-search", model=path_model), path_suite("validation")[1], seed=5)
    assert easy.followed() and "repaired" not in easy.info


def test_bad_options_are_one_error(path_model):
    for spec, word in (("policy-search:budget=0", "budget"), ("policy-search:start=nope", "start"),
                       ("policy-search:max_step_deg=-1", "max_step_deg"), ("policy:samples=3", "samples"),
                       ("policy-search:repair=oracle", "repair")):
        with pytest.raises(UserError, match=word):
            make_path_planner(spec, model=path_model)


def test_policy_search_hands_its_first_waypoint_to_the_repair(path_model):
    """A hard path whose pass is restarted at waypoint 0 (by dls) and stops later: the repair starts from
    that configuration (``known_starts``) and follows the path. A restart that finds nothing (greedy at
    the most bent waypoint) stops the pass at once: one restart tried, not one at every later waypoint."""
    world = path_suite("validation-hard")[2]
    res = _follow(make_path_planner("policy-search:budget=4", model=path_model), world, seed=0)
    assert res.info["restarts"] == 1 and res.info["stopped"] == 1
    assert res.info["repaired"] is True and res.info["known_starts"] == 1 and res.followed()
    planner = make_path_planner("policy-search:budget=4:start=greedy", model=path_model)
    calls = []
    plan = planner.start.plan
    planner.start.plan = lambda *a, **k: calls.append(1) or plan(*a, **k)
    res = _follow(planner, world, seed=0)
    assert res.info["restarts"] == 0 and res.info["exhausted"] == 1 and res.info["stopped"] == 1
    assert len(calls) == 1 and res.info["known_starts"] == 0
    assert res.info["repaired"] is True and res.followed()
