"""agents.evaluate's per-thread Sims and BLAS limit: the targets of an evaluation share one Sim per arm
(emptied for each) with the answers of a Problem that owns its Sim; a Sim of another arm is refused."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from agents.cli_args import build_planners
from agents.evaluate import load_suite, one_blas_thread, solve_target, target_sim
from gsj_core import Chain
from gsj_env import Problem

METHODS = "greedy,oracle:budget=2000"


def test_targets_share_one_sim_per_arm_with_the_answers_of_their_own():
    suite = load_suite("heldout-hard", limit=4)
    planners = build_planners(METHODS)
    arm = Chain.paper()
    first = target_sim(arm)
    for index in range(len(suite.worlds)):
        run = solve_target(suite.worlds, index, planners, seed=3)
        assert target_sim(arm) is first                      # the same Sim, emptied
        with Problem(suite.worlds[index]) as own:            # a Problem with a pybullet client of its own
            for p in planners:
                ref = p.plan(own, seed=run.seed)
                got = run.results[p.name]
                assert (got.success, got.reason, got.queries) == (ref.success, ref.reason, ref.queries)
                if ref.joints is not None:
                    np.testing.assert_array_equal(got.joints, ref.joints)
    other = Chain.uniform(5, link_radius=0.15)
    assert target_sim(other) is not first and target_sim(other).chain.same_as(other)
    seen = []
    worker = threading.Thread(target=lambda: seen.append(target_sim(arm)))
    worker.start()
    worker.join()
    assert seen[0] is not first                              # each thread its own


def test_a_sim_of_another_arm_is_refused():
    suite = load_suite("heldout-hard", limit=1)
    other = Chain.uniform(5, link_radius=0.15)
    with pytest.raises(ValueError, match="sim: a shared Sim holds the capsules of another arm"):
        Problem(suite.worlds[0], sim=target_sim(other))


def test_one_blas_thread():
    with one_blas_thread():
        blas = [i for i in threadpool_info() if i["user_api"] == "blas"]
        assert blas and all(i["num_threads"] == 1 for i in blas)
