"""Fixtures of the paper reproduction's tests (gsj_paper): the paper's arm, its narrow space, the
Section 4.1 check of its pose, and one coarse ``gsj paper`` run."""

from __future__ import annotations

import time

import pytest

import gsj_paper as G
from agents.cli import main
from gsj_core import Chain
from gsj_core import paper as P


@pytest.fixture(scope="session")
def chain():
    return Chain.paper()


@pytest.fixture(scope="session")
def space():
    return G.Cylinder.paper()


@pytest.fixture(scope="session")
def section41(chain, space):
    """Section 4.1 for the pose projected onto SO(3), errors against the printed pose."""
    return G.section41_check(chain, P.tip_pose(), P.DISTANCES, space, reference=P.tip_pose(raw=True))


@pytest.fixture(scope="session")
def coarse_run(tmp_path_factory):
    """``gsj paper --out DIR --no-progress`` (the default, coarse step): (DIR, exit code, seconds)."""
    out = tmp_path_factory.mktemp("paper")
    t = time.perf_counter()
    code = main(["paper", "--out", str(out), "--no-progress"])
    return out, code, time.perf_counter() - t
