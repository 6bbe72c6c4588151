"""Fixtures of the paper reproduction's tests (gsj_paper): the paper's arm, its narrow space and the
Section 4.1 check of its pose."""

from __future__ import annotations

import pytest

import gsj_paper as G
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
