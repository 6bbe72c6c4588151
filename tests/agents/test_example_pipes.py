"""The example worlds of the README (examples/worlds/) are what examples/make_pipes.py writes, and each
pipe's target is solvable: its witness reaches it inside the joint box without touching the pipe."""

from __future__ import annotations

import importlib.util
import json
import os

import numpy as np
import pytest

from gsj_core import Chain, forward, joint_centres

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def make_pipes():
    spec = importlib.util.spec_from_file_location("make_pipes", os.path.join(ROOT, "examples", "make_pipes.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_shipped_files_are_the_scripts(make_pipes):
    for arm_file in make_pipes.ARMS:
        for name, text in make_pipes.pipes(arm_file).items():
            with open(os.path.join(ROOT, "examples", "worlds", name), encoding="utf-8") as fh:
                assert fh.read() == text, name


@pytest.mark.parametrize("n", [8, 12])
def test_every_pipe_holds_its_witness(make_pipes, n):
    from gsj_env import Problem
    from agents.evaluate import load_suite

    suite = load_suite(os.path.join(ROOT, "examples", "worlds", f"pipes{n}.json"))
    chain = Chain.from_file(os.path.join(ROOT, "examples", "arms", f"snake{n}.json"))
    assert suite.chain.same_as(chain) and len(suite.worlds) == make_pipes.PIPES
    for k, w in enumerate(suite.worlds):
        beta, gamma = make_pipes.witness(chain, k)
        assert bool(chain.within_limits(beta, gamma))
        tip = forward(chain, beta, gamma)[-1]
        assert np.allclose(w.target[:3, 3], tip[:3, 3], atol=1e-6)
        assert np.allclose(w.target[:3, 2], tip[:3, 2], atol=1e-5)
        with Problem(w) as prob:
            chk = prob.check(joint_centres(chain, beta, gamma))
        assert not chk.collides and chk.min_clearance > 0.05
