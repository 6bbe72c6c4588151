"""gsj_env.pathobs (TunnelPath's observation and action-to-joints map outside the env) and the env's
max_joint_step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gsj_core import Chain, angles_from_joints, forward
from gsj_env import Problem
from gsj_env.envs.tunnel_path import TunnelPathEnv
from gsj_env.pathobs import PathObservation, place_waypoint, previous_of
from gsj_env.worlds import path_suite

_WORLD = path_suite("validation")[0]
_PROB = Problem(_WORLD)
_TIPS = [_PROB.tip_for(T) for T in _WORLD.path]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=9, max_size=9), st.integers(0, len(_WORLD.path) - 1))
def test_placed_joints_reach_the_waypoint_with_the_links_lengths(acts, t):
    """Whatever the action, a complete placement is an arm of the chain's link lengths whose forward
    kinematics (Eq. 1-3 from its Eq. 17-19 angles) meets the waypoint's position and approach."""
    rows, dead = place_waypoint(_PROB.consts, _TIPS[t], acts)
    if dead:
        assert all(math.isnan(rows[i][0]) for i in range(1, dead + 1))
        return
    J = np.array(rows)
    assert np.allclose(np.linalg.norm(np.diff(J, axis=0), axis=1), _PROB.chain.lengths, atol=1e-9)
    beta, gamma = angles_from_joints(_PROB.chain, J)
    T = forward(_PROB.chain, beta, gamma)[-1]
    assert np.allclose(T[:3, 3], _WORLD.path[t][:3, 3], atol=1e-8)
    assert np.allclose(T[:3, 2], _WORLD.path[t][:3, 2], atol=1e-8)
    prev = previous_of(rows)
    again = place_waypoint(_PROB.consts, _TIPS[t], acts, prev.rows)[0]
    # with the previous joints its own, a branch component >= 0 keeps the root where it was (nearest the
    # previous joint), < 0 takes the mirror root; after that section the intervals differ
    for k, i in enumerate(range(_PROB.n - 2, 0, -1)):
        if acts[3 * k + 2] >= 0:
            assert np.allclose(again[i], rows[i], atol=1e-9)
        else:      # the mirror root of the same spheres (Eq. 9): the same distances to O_0, O_{i+1}, O_{i+2}
            for ref in (rows[0], rows[i + 1], rows[i + 2]):
                assert math.dist(again[i], ref) == pytest.approx(math.dist(rows[i], ref), abs=1e-9)
            break


def test_previous_of_reads_the_distances_and_branches_the_env_reports():
    env = TunnelPathEnv(world=_WORLD)
    try:
        env.reset(seed=0)
        for a in (np.zeros(9), np.full(9, 0.3), np.full(9, -0.4)):
            env.reset(seed=0)
            _, _, _, _, info = env.step(a.astype(np.float32))
            if info["beta"] is None:
                continue
            p = previous_of(info["joints"])
            assert np.allclose(p.distances, info["distances"])
            assert p.branches == [bool(b) for b in info["branches"]]
    finally:
        env.close()


def test_observation_builder_matches_the_env():
    env = TunnelPathEnv(world=_WORLD)
    try:
        obs, _ = env.reset(seed=0)
        builder = PathObservation(_PROB.consts)
        assert builder.size == env.observation_space.shape[0]
        assert np.array_equal(builder.build(_PROB, _TIPS, 0, None), obs)
    finally:
        env.close()


def test_max_joint_step_ends_the_episode():
    chain = Chain.paper()
    with pytest.raises(ValueError, match="max_joint_step"):
        TunnelPathEnv(max_joint_step=0.0)
    with pytest.raises(ValueError, match="max_joint_step"):
        TunnelPathEnv(max_joint_step=float("nan"))
    env = TunnelPathEnv(world=path_suite("paper", chain)[0], max_joint_step=1e-9)
    try:
        env.reset(seed=0)
        a = np.zeros(9, np.float32)
        _, _, term, _, info = env.step(a)
        if info["termination_reason"] == "":         # the first waypoint solved: any move is too large now
            _, r, term, _, info = env.step(np.full(9, 0.5, np.float32))
            assert term and info["termination_reason"] in ("joint_step", "collision", "joint_limits", "dead_end")
            if info["termination_reason"] == "joint_step":
                assert info["continuity"] > 1e-9 and info["reward_terms"]["failure"] < 0
    finally:
        env.close()
