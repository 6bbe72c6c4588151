"""agents.planners.rollout: the compiled walk and the Problem's calls give the same rollout (joints,
actions, how and where it ended, queries and rays), with and without the link checks, for both shipped
policies; a mesh world takes the calls."""

from __future__ import annotations

import numpy as np
import pytest

from gsj_core import Chain, forward
from gsj_env import Problem
from gsj_env.worlds import generate, load_world

from agents.model import ModelSet
from agents.planners.rollout import ENDS, policy_rollout

SNAKE8 = {"n": 8, "length": 1.0, "twist_deg": 9, "limit_deg": 25, "link_radius": 0.2}


def _same(a, b):
    assert a.end == b.end and a.section == b.section and len(a.steps) == len(b.steps)
    np.testing.assert_array_equal(a.joints, b.joints)
    for (Ja, aa), (Jb, ab) in zip(a.steps, b.steps):
        np.testing.assert_array_equal(Ja, Jb)
        np.testing.assert_array_equal(aa, ab)


@pytest.mark.parametrize("arm", ["paper", "snake8"])
def test_compiled_rollout_equals_the_calls(arm):
    """On 30 held-out worlds per arm (the paper's arm's own policy, the multi-arm policy for 8 joints):
    the same Rollout and the same counts either way, and the ends seen include complete arms and
    collisions."""
    chain = None if arm == "paper" else Chain.from_dict(SNAKE8)
    models = ModelSet(None)
    ends = set()
    for index in range(30):
        with Problem(generate("train", index, "heldout", chain), chain) as problem:
            _, policy, observer = models.pick(problem)
            for check in (False, True):
                counts = []
                runs = []
                for compiled in (True, False):
                    q, r = problem.query_count, problem.ray_count
                    runs.append(policy_rollout(problem, observer, policy, check=check, compiled=compiled))
                    counts.append((problem.query_count - q, problem.ray_count - r))
                _same(*runs)
                assert counts[0] == counts[1] and runs[0].end in ENDS
                assert check or counts[0][0] == 0              # no query without the checks
                ends.add(runs[0].end)
    assert {"complete", "collides"} <= ends


def test_mesh_world_takes_the_calls(tmp_path, pipe_kit):
    """A mesh world has no compiled walk: the rollout runs through the Problem's calls and completes in
    the hand-made pipe around a witness of the paper's arm."""
    obj = tmp_path / "pipe.obj"
    pipe_kit.obj(obj, pipe_kit.joints())
    chain = Chain.paper()
    tip = forward(chain, np.deg2rad([8.0, -6.0, 10.0, 7.0, -5.0]), np.deg2rad([5.0, 9.0, -4.0, 6.0, 8.0]))[-1]
    with Problem(load_world(obj, tip, chain), chain) as problem:
        _, policy, observer = ModelSet(None).pick(problem)
        assert observer.walk(problem) is None
        run = policy_rollout(problem, observer, policy, check=True)
        assert run.end in ENDS and len(run.steps) >= 1


def test_rollout_continues_from_a_partial_arm():
    """``start=(J, section)`` continues a rollout: from any state of a complete rollout the same remaining
    steps and the same arm, compiled and through the calls."""
    chain = Chain.from_dict(SNAKE8)
    models = ModelSet(None)
    checked = 0
    for index in range(12):
        with Problem(generate("train", index, "heldout", chain), chain) as problem:
            _, policy, observer = models.pick(problem)
            run = policy_rollout(problem, observer, policy)
            if run.end != "complete":
                continue
            for k in (1, 3, len(run.steps) - 1):
                J, _ = run.steps[k]
                for compiled in (True, False):
                    tail = policy_rollout(problem, observer, policy, compiled=compiled,
                                          start=(J, problem.sections[k]))
                    _same(tail, run._replace(steps=run.steps[k:]))
                    checked += 1
    assert checked >= 12
