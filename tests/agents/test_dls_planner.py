"""The ``dls`` reach planner (agents/planners/dls.py): its answers verified independently (forward
kinematics for the target, gsj_env.worlds.boxgeom.capsule_clearance for the walls, the joint box), its
budget, its failures reported, reproducibility, its options."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain, forward
from gsj_env import Problem
from gsj_env.worlds import path_suite
from gsj_env.worlds.boxgeom import capsule_clearance

from agents.errors import UserError
from agents.planners import make_planner
from agents.planners.dls import DLS_INSET, inset_chain


@pytest.fixture(scope="module")
def hard_world():
    """A hard insertion path's world: its first waypoint bends the joints up to 98% of the box."""
    return path_suite("validation-hard")[0]


def _plan_first(planner, world, seed):
    with Problem(world) as prob:
        prob.use_tip(prob.tip_for(world.path[0]))
        return planner.plan(prob, seed=seed)


def _check_solution(world, pose, res, chain):
    F = forward(chain, res.beta, res.gamma)
    assert np.linalg.norm(F[-1, :3, 3] - pose[:3, 3]) < 1e-5
    assert np.linalg.norm(F[-1, :3, 2] - pose[:3, 2]) < 1e-5
    J = F[:, :3, 3].copy()
    J[0] = 0.0
    np.testing.assert_allclose(J, res.joints, atol=1e-6)
    assert bool(chain.within_limits(res.beta, res.gamma, tol=1e-9))
    assert capsule_clearance(J, world.boxes, chain.link_radius).min() > 0.0


def test_dls_solves_the_most_bent_waypoints_and_they_verify(hard_world):
    """On the first waypoints of five hard paths (where the oracle of the distances often runs out of
    budget) dls finds configurations that are solutions by an independent check."""
    planner = make_planner("dls")
    solved = 0
    for k in range(5):
        world = path_suite("validation-hard")[k]
        res = _plan_first(planner, world, seed=k)
        if res.success:
            solved += 1
            with Problem(world) as prob:
                _check_solution(world, world.path[0], res, prob.chain)
        else:
            assert res.reason
    assert solved >= 4


def test_same_seed_same_answer_and_the_budget_holds(hard_world):
    planner = make_planner("dls:seeds=64")
    a = _plan_first(planner, hard_world, seed=3)
    b = _plan_first(planner, hard_world, seed=3)
    assert a.success == b.success and a.queries == b.queries
    np.testing.assert_array_equal(a.joints, b.joints)
    for budget in (1, 7):
        res = _plan_first(make_planner(f"dls:budget={budget}"), hard_world, seed=0)
        assert res.queries <= budget + 1            # + link n, measured once per target


def test_failure_is_reported_not_faked(hard_world):
    """One seed, one DLS step: nothing converges, no configuration, the reason says so; with a query
    budget too small for any link check the first converged configuration is returned unverified and
    the verification rejects or accepts it on its own."""
    res = _plan_first(make_planner("dls:seeds=1:rounds=1:iters=1"), hard_world, seed=0)
    assert not res.success and not res.complete and res.dead_end
    assert "no clear configuration from 1 seeds (0 converged)" in res.reason
    res = _plan_first(make_planner("dls:budget=1"), hard_world, seed=0)
    assert res.complete and "in 1 queries" in res.reason and res.info["checked"] == 0


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_any_seed_gives_a_verified_solution_or_a_reason(hard_world, seed):
    res = _plan_first(make_planner("dls:seeds=64:rounds=2"), hard_world, seed=seed)
    if res.success:
        with Problem(hard_world) as prob:
            _check_solution(hard_world, hard_world.path[0], res, prob.chain)
        assert res.info["checked"] >= 1 and res.info["converged"] >= res.info["checked"]
    else:
        assert res.reason


@settings(max_examples=30, deadline=None)
@given(inset=st.floats(0.0, 0.1))
def test_inset_chain_shrinks_every_limit(inset):
    chain = Chain.paper()
    inner = inset_chain(chain, inset)
    np.testing.assert_allclose(inner.beta_lo, chain.beta_lo + inset)
    np.testing.assert_allclose(inner.beta_hi, chain.beta_hi - inset)
    np.testing.assert_allclose(inner.gamma_lo, chain.gamma_lo + inset)
    np.testing.assert_allclose(inner.gamma_hi, chain.gamma_hi - inset)
    np.testing.assert_array_equal(inner.lengths, chain.lengths)
    assert DLS_INSET > 0.0


@pytest.mark.parametrize("spec,word", [("dls:seeds=0", "seeds"), ("dls:rounds=0", "rounds"),
                                       ("dls:iters=0", "iters"), ("dls:max_step=0", "max_step"),
                                       ("dls:budget=0", "budget"), ("dls:min_clearance=-1", "min_clearance"),
                                       ("dls:bogus=1", "unknown option")])
def test_bad_options_are_one_error(spec, word):
    with pytest.raises(UserError, match=word):
        make_planner(spec)
