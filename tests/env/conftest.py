"""Fixtures shared by the gsj_env tests."""

import numpy as np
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


def _random_boxes(rng, k):
    q = rng.normal(size=(k, 4))
    q /= (q ** 2).sum(axis=1, keepdims=True) ** 0.5
    half = rng.uniform(0.05, 0.6, (k, 3))
    centre = rng.uniform(-1.5, 1.5, (k, 3))
    return np.concatenate([half, centre, q], axis=1)


@pytest.fixture(scope="module")
def random_boxes():
    """``random_boxes(rng, k)``: k oriented boxes (half extents 0.05-0.6, centres in [-1.5, 1.5]^3, random
    unit quaternions) as ``World.boxes`` rows."""
    return _random_boxes


def _frame_np(J, i):
    """The placement frame of section i from the joints alone, in numpy (gsj_env.observation's module doc):
    (P1, e1, e2, e3, q = O_0 - P1)."""
    O = np.asarray(J, float)
    p1, p2 = O[i + 1], O[i + 2]
    e1 = (p1 - p2) / np.linalg.norm(p1 - p2)
    q = -p1
    e2 = q - (q @ e1) * e1
    e2 /= np.linalg.norm(e2)
    return p1, e1, e2, np.cross(e1, e2), q


@pytest.fixture(scope="module")
def frame_np():
    """``frame_np(J, i)``: the placement frame of section i in numpy, (P1, e1, e2, e3, O_0 - P1)."""
    return _frame_np


def _fan_np(fan, e1, e2, e3):
    """Unit directions of a ray fan ((polar deg, azimuths), ...) about e1, azimuth 0 along e2, in numpy."""
    out = []
    for polar, count in fan:
        a = np.radians(polar)
        for k in range(count):
            w = 2 * np.pi * k / count
            out.append(np.cos(a) * e1 + np.sin(a) * (np.cos(w) * e2 + np.sin(w) * e3))
    return out


@pytest.fixture(scope="module")
def fan_np():
    """``fan_np(fan, e1, e2, e3)``: the directions of a ray fan in numpy (gsj_env.observation's module doc)."""
    return _fan_np
