"""Issue 13, item 3: ``load_world`` calls a target "out of reach" only with a proof.

A witness configuration inside the joint box (its forward kinematics, Eq. 3, gives the target) proves the
target reachable, so ``load_world`` must accept it, whatever the walls. The issue's arm: 10 joints,
links 0.6, limits 30 deg; the curled witnesses below were refused by the earlier random probe."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gsj_core import Chain, forward
from gsj_env.worlds import load_world, pose_from_approach

ARM = Chain.uniform(10, length=0.6, limit=np.deg2rad(30))


@pytest.fixture(scope="module")
def far_obj(tmp_path_factory):
    path = tmp_path_factory.mktemp("reach") / "far.obj"          # one triangle far from the arm
    path.write_text("v 20 0 0\nv 21 0 0\nv 20 1 0\nf 1 2 3\n")
    return str(path)


def _witness(beta, gamma):
    return forward(ARM, np.asarray(beta, float), np.asarray(gamma, float))[-1]


def test_curled_witnesses_are_loaded(far_obj):
    rng = np.random.default_rng(0)
    lim = np.deg2rad(30)
    for _ in range(6):
        b = np.full(10, rng.uniform(0.6, 1.0) * lim) * rng.choice([-1, 1])
        g = rng.uniform(-0.3, 0.3, 10) * lim
        world = load_world(far_obj, _witness(b, g), chain=ARM)      # raises "out of reach" if refused
        assert world.split == "user"


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=20, max_size=20))
def test_every_in_box_configuration_is_loaded(far_obj, u):
    q = np.asarray(u) * np.deg2rad(30)
    load_world(far_obj, _witness(q[:10], q[10:]), chain=ARM)


def test_beyond_the_links_is_refused(far_obj):
    with pytest.raises(ValueError, match="out of reach"):
        load_world(far_obj, pose_from_approach((0.0, 0.0, 6.5), (0, 0, 1)), chain=ARM)
    # O_(n-1) = p - l_n a beyond l_1 + ... + l_(n-1) = 5.4 although |p| = 5.5 is within the total reach 6
    with pytest.raises(ValueError, match="out of reach"):
        load_world(far_obj, pose_from_approach((0.0, 0.0, 5.5), (0, 0, -1)), chain=ARM)


def test_approach_beyond_the_summed_bend_cones_is_refused(far_obj):
    paper = Chain.paper()                                         # 5 x 34.8 deg = 174 deg < 180 deg
    with pytest.raises(ValueError, match="bend it"):
        load_world(far_obj, pose_from_approach((0.0, 0.0, 0.3), (0, 0, -1)), chain=paper)
    q = np.full(5, np.deg2rad(25.0))                              # the box's corner: the largest turn
    load_world(far_obj, forward(paper, q, q)[-1], chain=paper)
