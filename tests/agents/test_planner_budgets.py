"""Budgets inside a node's expansion (issue 13): a search never spends more collision queries than its
budget, and a grid too fine for memory is a one-line error before any query."""

import numpy as np
import pytest

from gsj_core import Chain, distance_bounds
from gsj_env import Problem
from gsj_env import worlds

from agents.planners import make_planner
from agents.planners.grid import MAX_GRID_PAIRS, grid_pairs, grid_points


@pytest.fixture(scope="module")
def hard_world():
    """A hard held-out world (the budgets bite there)."""
    return worlds.suite("heldout-hard")[1]


@pytest.mark.parametrize("spec,budget", [("grid:step=0.001:budget=100", 100), ("grid:step=0.002:budget=7", 7),
                                         ("oracle:budget=20:k=64", 20), ("oracle:budget=3:k=8", 3)])
def test_budget_holds_inside_a_node(hard_world, spec, budget):
    with Problem(hard_world) as prob:
        res = make_planner(spec).plan(prob, seed=0)
    assert res.queries <= budget, (spec, res.queries)
    assert res.success or "budget" in res.reason or res.dead_end


def test_grid_pairs_counts_the_largest_node():
    chain = Chain.paper()
    b = distance_bounds(chain)
    for step in (0.01, 0.005, 0.001):
        want = max(grid_points(b.lv_min[s], b.lv_max[s], step).size
                   * (grid_points(b.lO_min[s], b.lO_max[s], step).size if s in b.lO_min else 1) for s in b.lv_min)
        assert grid_pairs(b, step) == want
    assert grid_pairs(b, 1e-9) > 10 ** 16          # a Python int: no overflow


@pytest.mark.parametrize("step", [1e-5, 1e-6, 1e-9])
def test_too_fine_a_grid_fails_before_any_query(hard_world, step):
    with Problem(hard_world) as prob:
        q0 = prob.query_count
        with pytest.raises(ValueError, match=r"^step: .* more than .* use step >= "):
            make_planner(f"grid:step={step}").plan(prob, seed=0)
        assert prob.query_count == q0


def test_the_suggested_step_fits():
    b = distance_bounds(Chain.paper())
    step = 1e-6
    pairs = grid_pairs(b, step)
    finest = step * (pairs / MAX_GRID_PAIRS) ** 0.5
    assert grid_pairs(b, float(f"{finest:.2g}") * 1.01) <= MAX_GRID_PAIRS
    assert np.isfinite(finest)
