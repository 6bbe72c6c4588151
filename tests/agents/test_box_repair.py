"""The joint-box repairs of ``policy`` (agents.planners.box_repair): the offsets tried, the backtracking
into the box on an 8-joint arm's world, checked independently of the planner."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from agents import model as P
from agents.planners.box_repair import bend_offsets

SNAKE8 = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "arms", "snake8.json")


@settings(max_examples=200, deadline=None)
@given(a=st.floats(-1.5, 1.5, allow_nan=False), count=st.integers(1, 40))
def test_bend_offsets_are_the_nearest_other_values_first(a, count):
    values = bend_offsets(a, count)
    own = float(np.clip(a, -1.0, 1.0))
    assert len(values) <= count and len(np.unique(values)) == len(values)
    assert np.all((values >= -1.0) & (values <= 1.0)) and own not in values
    assert np.all(np.diff(np.abs(values - own)) >= 0)                  # nearest first
    expected = set(np.clip(own + np.linspace(-1.0, 1.0, count), -1.0, 1.0)) - {own}
    assert set(values) == expected


def test_policy_backtracks_an_earlier_bend_into_the_joint_box():
    """Validation world 42 of the 8-joint arm: the network's arm ends outside the box (and no last bend
    brings it inside); ``policy`` moves section 3's bend, replays sections 2 and 1 and solves it with no
    collision query. The angles are checked by gsj_core, the walls by pybullet; the rows the move did
    not touch are the network's; ``backtrack=0`` is the last-bend repair alone; a bad value is refused."""
    if len(P.shipped_model_paths()) < 2:
        pytest.skip("no shipped multi-arm model")
    from gsj_core import Chain, angles_from_joints
    from gsj_env import Problem, worlds
    from agents.errors import UserError
    from agents.planners import make_planner
    from agents.planners.policy import BACKTRACK

    chain = Chain.from_file(SNAKE8)
    assert make_planner("policy").options()["backtrack"] == BACKTRACK > 0
    raw, last, full = make_planner("policy", repair=0), make_planner("policy", backtrack=0), make_planner("policy")
    with Problem(worlds.suite("validation", chain=chain)[42], chain) as prob:
        a, b, c = raw.plan(prob, seed=0), last.plan(prob, seed=0), full.plan(prob, seed=0)
        assert a.queries == b.queries == c.queries == 0
        assert not a.success and "outside the joint box" in a.reason
        assert not b.success and b.info["box_repaired"] is False and b.info["backtracked"] is None
        assert c.success and c.info["box_repaired"] is True and c.info["backtracked"] == 3
        np.testing.assert_array_equal(c.joints[4:], a.joints[4:])            # O_4 .. O_8 as the network put them
        assert not np.allclose(c.joints[3], a.joints[3])
        beta, gamma = angles_from_joints(chain, c.joints)
        assert chain.within_limits(beta, gamma)
        assert np.allclose(np.linalg.norm(np.diff(c.joints, axis=0), axis=1), chain.lengths, atol=1e-9)
        assert prob.check(c.joints).collides is False
    with pytest.raises(UserError, match="backtrack"):
        make_planner("policy", backtrack=-1)


@settings(max_examples=25, deadline=None)
@given(world=st.integers(0, 199), seed=st.integers(0, 2 ** 31))
@example(world=82, seed=85)           # a nearly tangent section: a round trip of 1.1e-6, inside its tolerance
def test_backtracked_arms_are_arms_inside_the_box(roundtrip_tol, world, seed):
    """Random rollouts (uniform actions) of the 8-joint arm on validation worlds: whenever
    backtrack_into_box returns an arm, it is inside the joint box (gsj_core's angles), keeps every joint
    the move did not touch, keeps the link lengths, and is the closed form's configuration for its own
    distances and branches (gsj_core.solve), to the round trip's conditioning-aware tolerance (a section
    near tangent loses digits, MATH.md; tests/conftest.py)."""
    from gsj_core import Chain, angles_from_joints, distances_from_joints, solve
    from gsj_env import Problem, worlds
    from agents.planners.base import Walk
    from agents.planners.box_repair import backtrack_into_box, last_bends_in_box

    chain = Chain.from_file(SNAKE8)
    rng = np.random.default_rng(seed)
    with Problem(worlds.suite("validation", chain=chain)[world], chain) as prob:
        J, steps = prob.start(), []
        for section in prob.sections:
            a = rng.uniform(-1, 1, 3)
            pl = prob.place(section, J, a)
            if not pl.ok:
                return                                   # a dead end: nothing to repair
            steps.append((J, a))
            J = prob.with_joint(J, section, pl.joint)
        if Walk.within_limits_many(prob, J[None])[0] or len(last_bends_in_box(prob, steps[-1][0], steps[-1][1], 8)):
            return                                       # inside already, or the last bend suffices
        moved, back = backtrack_into_box(prob, steps, 8, 5)
        if moved is None:
            assert back is None
            return
        assert 2 <= back <= chain.n - 2
        beta, gamma = angles_from_joints(chain, moved)
        assert chain.within_limits(beta, gamma)
        np.testing.assert_array_equal(moved[back + 1:], J[back + 1:])
        assert np.allclose(np.linalg.norm(np.diff(moved, axis=0), axis=1), chain.lengths, atol=1e-9)
        d, br = distances_from_joints(chain, moved)
        sol = solve(chain, prob.target, d, br)
        assert sol.feasible and np.abs(sol.joints - moved).max() < roundtrip_tol(moved)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.sampled_from([5, 8, 12]))
def test_within_limits_many_is_the_checked_angles(seed, n):
    """Walk.within_limits_many (the compiled angles without input checks) gives the joint box verdict of
    gsj_core.angles_from_joints + Chain.within_limits on configurations inside, at and beyond the box."""
    from gsj_core import Chain, angles_from_joints, forward
    from gsj_env import Problem, worlds
    from agents.planners.base import Walk

    chain = Chain.paper() if n == 5 else Chain.from_dict({"n": n, "length": 1.0, "twist_deg": 9, "limit_deg": 25,
                                                          "link_radius": 0.2})
    rng = np.random.default_rng(seed)
    scale = rng.choice([0.5, 1.0, 1.2], size=(16, 1))
    beta = rng.uniform(chain.beta_lo, chain.beta_hi, (16, n)) * scale
    gamma = rng.uniform(chain.gamma_lo, chain.gamma_hi, (16, n)) * scale
    full = forward(chain, beta, gamma)[:, :, :3, 3].copy()
    full[:, 0] = 0.0
    with Problem(worlds.generate("train", 0, "heldout", chain=chain)) as prob:
        got = Walk.within_limits_many(prob, full)
    b, g = angles_from_joints(chain, full)
    assert np.array_equal(got, chain.within_limits(b, g))
