"""Fixtures shared by the gsj_env tests."""

import pytest

from gsj_core import Chain
from gsj_env import Problem
from gsj_env import worlds as W


@pytest.fixture(scope="module")
def chain():
    """The paper's arm (n = 5)."""
    return Chain.paper()


@pytest.fixture(scope="module")
def prob():
    """A Problem of held-out world 3 (margin 0.25, its own Sim), closed after the module."""
    p = Problem(W.suite("heldout")[3], margin=0.25)
    yield p
    p.close()
