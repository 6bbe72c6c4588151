"""Path planners (agents.paths): the joint-step helper by hand, followed paths verified independently
(gsj_core.forward for the tip, gsj_env.worlds.boxgeom.capsule_clearance for the walls, the joint box),
the query accounting, reproducibility, bad paths and the registry's errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gsj_core import forward
from gsj_env import Problem
from gsj_env.worlds import path_suite
from gsj_env.worlds.boxgeom import capsule_clearance

from agents.errors import UserError
from agents.paths import (MAX_STEP_DEG, PATH_PLANNERS, PathResult, build_path_planners, check_path, joint_steps,
                          make_path_planner)
from agents.paths.continuation import nearby_distances, start_index


@pytest.fixture(scope="module")
def path_world():
    return path_suite("heldout")[2]


@pytest.fixture(scope="module")
def paper_x():
    return path_suite("paper")[0]


def test_joint_steps_by_hand():
    """Two joints, three waypoints: the largest |change| of any beta or gamma, in degrees."""
    d = math.radians
    beta = np.array([[d(1.0), d(2.0)], [d(2.5), d(2.0)], [d(2.5), d(-1.0)]])
    gamma = np.array([[0.0, 0.0], [d(-0.5), 0.0], [d(-0.5), d(1.0)]])
    np.testing.assert_allclose(joint_steps(beta, gamma), [1.5, 3.0], atol=1e-12)
    # wrapped: from 179 to -179 deg is 2 deg
    np.testing.assert_allclose(joint_steps(np.array([[d(179.0)], [d(-179.0)]]), np.zeros((2, 1))), [2.0], atol=1e-9)
    # NaN where a waypoint has no configuration; leading axes kept
    b = np.stack([beta, beta])
    b[1, 1] = np.nan
    out = joint_steps(b, np.stack([gamma, gamma]))
    assert out.shape == (2, 2)
    np.testing.assert_allclose(out[0], [1.5, 3.0])
    assert np.isnan(out[1]).all()
    with pytest.raises(ValueError, match="beta, gamma"):
        joint_steps(np.zeros((3, 2)), np.zeros((3, 3)))


def _verify_independently(world, poses, res: PathResult):
    """Every waypoint the result calls solved: the angles' forward kinematics meets the pose (position and
    approach), its joints are the result's, inside the joint box, clear of the walls (numpy, exact)."""
    chain = world.chain
    assert res.waypoint_success.shape == (len(poses),)
    for t in np.flatnonzero(res.waypoint_success):
        F = forward(chain, res.beta[t], res.gamma[t])
        assert np.linalg.norm(F[-1, :3, 3] - poses[t][:3, 3]) < 1e-6
        assert np.linalg.norm(F[-1, :3, 2] - poses[t][:3, 2]) < 1e-6
        J = F[:, :3, 3].copy()
        J[0] = 0.0
        np.testing.assert_allclose(J, res.joints[t], atol=1e-6)
        assert bool(chain.within_limits(res.beta[t], res.gamma[t], tol=1e-7))
        assert capsule_clearance(J, world.boxes, chain.link_radius).min() > 0.0
    steps = joint_steps(res.beta, res.gamma)
    np.testing.assert_allclose(steps, res.joint_steps_deg, equal_nan=True)
    if res.completed >= 2:
        assert res.max_joint_step_deg == pytest.approx(np.max(steps[: res.completed - 1]))


@pytest.mark.parametrize("spec", ["continuation", "continuation:starts=1:budget=300", "independent:planner=greedy"])
def test_followed_paths_are_verified_independently(path_world, spec):
    planner = make_path_planner(spec)
    with Problem(path_world) as prob:
        q_before = prob.query_count
        res = planner.follow(prob, path_world.path, seed=0)
        # what follow counts is the decisions' queries; the verification (n a proposed waypoint) is not counted
        assert prob.query_count - q_before == res.queries + prob.n * int(res.complete.sum())
        assert prob.target is not None and np.allclose(prob.target, path_world.target)   # the tip restored
    _verify_independently(path_world, path_world.path, res)
    assert res.queries > 0 and res.solve_ms > 0
    if spec.startswith("continuation"):
        assert res.success and res.followed()
        assert res.max_joint_step_deg <= MAX_STEP_DEG


def test_continuation_beats_independent_on_the_paper_x_path(paper_x):
    """The paper's -x line in its cylinder: continuation follows it within 5 deg a step; the per-waypoint
    oracle solves waypoints but jumps between them."""
    with Problem(paper_x) as prob:
        cont = make_path_planner("continuation").follow(prob, paper_x.path, seed=0)
        ind = make_path_planner("independent").follow(prob, paper_x.path, seed=0)
    _verify_independently(paper_x, paper_x.path, cont)
    _verify_independently(paper_x, paper_x.path, ind)
    assert cont.followed()
    assert not ind.followed() and ind.max_joint_step_deg > cont.max_joint_step_deg


def test_continuation_keeps_distances_where_it_can(paper_x):
    """The paper's rule: along the -x line some waypoints keep the previous distances exactly, and the
    count in ``info`` is theirs. Without centring (``centre=0``): centring moves the start configuration
    towards the largest clearance, on purpose away from the distances the path was built from, and the kept
    distances then leave the joint box at every waypoint but the last few, or at all of them."""
    with Problem(paper_x) as prob:
        res = make_path_planner("continuation:centre=0").follow(prob, paper_x.path, seed=0)
    kept = [t for t in range(1, len(paper_x.path)) if np.allclose(res.distances[t], res.distances[t - 1], atol=1e-9)]
    assert len(kept) == res.info["kept"]
    assert res.info["kept"] >= 1


def test_same_seed_same_answer(path_world):
    planner = make_path_planner("continuation")
    with Problem(path_world) as prob:
        a = planner.follow(prob, path_world.path, seed=3)
        b = planner.follow(prob, path_world.path, seed=3)
    np.testing.assert_array_equal(a.joints, b.joints)
    assert a.queries == b.queries and a.seed == 3


def test_failure_is_reported_not_faked(path_world):
    """A step limit no path can meet: waypoint 0 solved, waypoint 1 not, the rest not attempted; to_json
    gives empty angle lists there and the exact keys."""
    planner = make_path_planner("continuation:max_step_deg=0.001:starts=1")
    with Problem(path_world) as prob:
        res = planner.follow(prob, path_world.path, seed=0)
    assert not res.success and res.completed == 1
    assert res.waypoint_success.tolist() == [True] + [False] * (len(path_world.path) - 1)
    assert "waypoint 1" in res.reason and "0.001 deg" in res.reason
    js = res.to_json()
    assert tuple(js) == PathResult.JSON_KEYS
    assert all(tuple(w) == PathResult.WAYPOINT_KEYS for w in js["waypoints"])
    assert js["waypoints"][1]["beta"] == [] and js["waypoints"][1]["gamma"] == []
    assert len(js["waypoints"][0]["beta"]) == path_world.chain.n
    assert js["waypoints"][2]["min_clearance"] is None and js["max_joint_step_deg"] == 0.0


def test_budget_is_honoured(path_world):
    """The nearby search spends at most ``budget`` queries a waypoint (plus link n once a waypoint and the
    start planner's own)."""
    planner = make_path_planner("continuation:budget=4:starts=1:start=greedy")
    with Problem(path_world) as prob:
        res = planner.follow(prob, path_world.path, seed=0)
    W = len(path_world.path)
    assert res.queries - res.info["start_queries"] <= (W - 1) * (4 + 1)


@pytest.mark.parametrize("path,msg", [
    (np.zeros((1, 4, 4)), "at least 2 waypoints"), (np.zeros((3, 4)), "shape"),
    (np.full((2, 4, 4), np.nan), "waypoint 0: expected finite"), ("abc", "path")])
def test_check_path_refuses(path, msg):
    with pytest.raises(ValueError, match=msg):
        check_path(path)


def test_follow_names_a_bad_waypoint(path_world):
    poses = np.array(path_world.path, copy=True)
    poses[1, :3, :3] *= 2.0                            # not a rotation
    with Problem(path_world) as prob, pytest.raises(ValueError, match="path: waypoint 1"):
        make_path_planner("continuation").follow(prob, poses, seed=0)


def test_registry_errors():
    assert {"independent", "continuation", "policy", "policy-search"} <= set(PATH_PLANNERS)
    with pytest.raises(UserError, match="unknown path method 'nope'"):
        make_path_planner("nope")
    with pytest.raises(UserError, match="budget: expected an integer >= 1"):
        make_path_planner("continuation:budget=0")
    with pytest.raises(UserError, match="unknown option"):
        make_path_planner("continuation:bogus=1")
    with pytest.raises(UserError, match="planner: expected one of"):
        make_path_planner("independent:planner=magic")
    with pytest.raises(UserError, match="takes no model file"):
        make_path_planner("continuation", model="x.zip")
    with pytest.raises(UserError, match="--methods: a method is listed twice"):
        build_path_planners("continuation,continuation")
    with pytest.raises(UserError, match="--model"):
        build_path_planners("continuation", model="m.zip")
    names = [p.name for p in build_path_planners("continuation,independent:planner=greedy")]
    assert names == ["continuation", "independent"]


def test_nearby_distances_and_start_order():
    rng = np.random.default_rng(0)
    prev = np.array([2.0, 2.8, 1.95])
    span = np.array([0.1, 0.4, 0.1])
    D = nearby_distances(prev, span, 0.2, 3, 5, rng)
    assert D.shape == (1 + 3 * (5 + 6), 3)
    np.testing.assert_array_equal(D[0], prev)
    r = np.linalg.norm((D[1:] - prev) / span, axis=1)
    np.testing.assert_allclose(np.sort(np.unique(np.round(r, 9))), [0.05, 0.1, 0.2])
    assert [start_index(a, 10) for a in range(4)] == [0, 9, 5, 0]
    # a start waypoint no start planner solved is passed over; None once all three have failed
    assert [start_index(a, 10, {0}) for a in range(4)] == [9, 9, 5, 9]
    assert start_index(1, 10, {9, 5}) == 0
    assert start_index(2, 10, {0, 9, 5}) is None


def test_fallback_solves_the_start_and_says_so(path_world):
    """An oracle with one query cannot solve waypoint 0: the fallback reach planner does, counted in the
    info; without a fallback the path fails at its start with the start planner's reason."""
    with Problem(path_world) as prob:
        fb = make_path_planner("continuation:start=oracle:start_budget=1:starts=1:fallback=random").follow(
            prob, path_world.path, seed=0)
        none = make_path_planner("continuation:start=oracle:start_budget=1:starts=1").follow(prob, path_world.path,
                                                                                            seed=0)
    assert fb.info["fallback_starts"] == 1 and fb.waypoint_success[0]
    _verify_independently(path_world, path_world.path, fb)
    assert not none.success and none.completed == 0 and none.info["fallback_starts"] == 0
    assert none.reason.startswith("waypoint 0: start (oracle): ") and "within 1 queries" in none.reason


def test_centring_raises_the_start_clearance(path_world):
    """The centred start is a solution of the same waypoint whose smallest link clearance (pybullet,
    measured here again) is the start planner's plus the gain the centring reports, which is > 0 in a
    narrow tunnel (a hard path's last waypoint, where links clear by 0.02-0.07)."""
    from gsj_core import distance_bounds

    from agents.planners.base import clearance_floor

    planner = make_path_planner("continuation:start=oracle")
    hard = path_suite("validation-hard")[24]
    with Problem(hard) as prob:
        prob.use_tip(prob.tip_for(hard.path[-1]))
        J0 = np.asarray(planner.start.plan(prob, seed=0).joints, float)
        b = distance_bounds(prob.chain)
        J1, gain = planner.centred(prob, prob.tip, J0, np.maximum(b.upper - b.lower, 1e-9), clearance_floor(0.0),
                                    np.random.default_rng(0))
        ev0, ev1 = prob.evaluate(J0), prob.evaluate(J1)
        c0, c1 = (prob.check(J).clearance[:-1].min() for J in (J0, J1))
    assert ev0.success and ev1.success
    assert gain >= 0.0 and c1 == pytest.approx(c0 + gain, abs=1e-9)
    assert gain > 0.0 and c1 < 0.25      # the oracle's first clear configuration is not the clearest nearby
    with Problem(path_world) as prob:
        res = make_path_planner("continuation:centre=0:starts=1").follow(prob, path_world.path, seed=0)
    assert res.info["centre_gain"] == 0.0


def test_known_start_is_centred_not_solved_again(path_world, monkeypatch):
    """A configuration handed in for waypoint 0 (``known``) is where the first attempt starts: without
    centring it is waypoint 0's answer exactly, no start planner runs (no start time, no start queries)
    and ``known_starts`` says so; a known configuration for a waypoint no attempt starts from is unused."""
    planner = make_path_planner("continuation:centre=0:starts=1")
    W = len(path_world.path)
    with Problem(path_world) as prob:
        ref = planner.follow(prob, path_world.path, seed=0)
        J0 = ref.joints[0].copy()
        tips = [prob.tip_for(T) for T in path_world.path]
        calls = []
        plan = planner.start.plan
        monkeypatch.setattr(planner.start, "plan", lambda *a, **k: calls.append(1) or plan(*a, **k))
        prop = planner.propose_path(prob, tips, np.random.default_rng(1), known={0: J0})
        assert calls == []
        other = planner.propose_path(prob, tips, np.random.default_rng(1), known={3: J0})
    assert ref.success and ref.info["known_starts"] == 0
    np.testing.assert_array_equal(prop.joints[0], J0)
    assert prop.info["known_starts"] == 1 and prop.info["start_queries"] == 0 and calls == [1]
    assert all(j is not None for j in prop.joints) and len(prop.joints) == W
    assert other.info["known_starts"] == 0 and other.info["start_queries"] > 0
