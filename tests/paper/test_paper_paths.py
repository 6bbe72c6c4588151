"""Figures 10-13, paths with constant distances (gsj_paper.paths, gsj_paper.fig10_13), and the Eq. (8)
denominator crossings along them (gsj_paper.eq8)."""

from __future__ import annotations

import numpy as np
import pytest

import gsj_paper as G
from gsj_core import paper as P


@pytest.mark.parametrize("axis, sign, far", [(0, "-", True), (1, "+", True), (2, "-", True),
                                              (0, "+", False), (1, "-", False)])
def test_path_directions(chain, space, axis, sign, far):
    d = P.DISTANCES.copy()
    if axis == 2:
        d[0] = P.Z_PATH_LV4
    path = G.straight_path(chain, P.tip_pose(), d, space, axis, step=0.001, max_travel=0.1)
    best = path.best[sign]
    if far:      # -x, +y, -z: some branch stays within the limits over the whole 0.1 tested here
        assert best["within_limits"] >= 0.1 - 1e-12
    else:        # +x, -y: the spheres miss (section 3) after at most 0.002
        assert best["solvable"] <= 0.002 + 1e-12
        assert all(leg.reason.startswith("spheres miss") for leg in path.legs[sign].values())


def test_path_extents_and_eq8_crossing(chain, space):
    d = P.DISTANCES.copy()
    d[0] = P.Z_PATH_LV4
    path = G.straight_path(chain, P.tip_pose(), d, space, 2, step=0.001, max_travel=0.2)
    assert path.best["-"]["within_limits"] == pytest.approx(0.118, abs=1e-9)
    assert path.best["+"]["within_limits"] == pytest.approx(0.006, abs=1e-9)
    cross = G.denominator_crossings(chain, path, P.tip_pose(), 2)
    inside = [c for c in cross if c["within_limits"]]
    assert inside and all(abs(c["relative_D"]) < 1e-12 for c in inside)
    assert any(not c["paper_formula_defined"] for c in inside)
    assert all(c["bend_deg"] > 5 for c in inside)              # D = 0 without parallel links


def test_circle_path(chain, space):
    path = G.circle_path(chain, P.tip_pose(), P.DISTANCES, space, step_deg=0.1, max_deg=40)
    assert path.best["+"]["within_limits"] == pytest.approx(1.1, abs=1e-9)
    assert path.best["-"]["within_limits"] == pytest.approx(5.8, abs=1e-9)
    np.testing.assert_allclose(path.solvable_intervals, [[-5.8, 1.1], [24.6, 31.6]], atol=1e-9)
    leg = path.legs["+"][path.shown]
    r = np.hypot(leg.joints[:, -1, 0], leg.joints[:, -1, 1])
    np.testing.assert_allclose(r, np.hypot(*P.P5[:2]), atol=1e-12)
    np.testing.assert_allclose(leg.joints[:, -1, 2], P.P5[2], atol=1e-12)


def test_track_branch_follows_a_swapped_label():
    s = np.linspace(0, 0.1, 11)
    a = np.stack([np.zeros((11, 3)), np.c_[s, np.zeros(11), np.ones(11)]], axis=1)    # (S, 2, 3) "joints"
    b = np.stack([np.zeros((11, 3)), np.c_[-s, np.zeros(11), np.ones(11)]], axis=1)
    joints = np.stack([a, b], axis=1)                                                 # (S, K=2, 2, 3)
    joints[6:] = joints[6:, ::-1]                                                     # the labels swap
    chosen, last, reason = G.track_branch(joints, np.ones((11, 2), bool), 0)
    np.testing.assert_array_equal(chosen, [0] * 6 + [1] * 5)
    assert (last, reason) == (10, "end of path")
    ok = np.ones((11, 2), bool)
    ok[4:] = False
    chosen, last, reason = G.track_branch(joints, ok, 1)
    assert (last, reason) == (3, "spheres miss")
    with pytest.raises(ValueError, match="start"):
        G.track_branch(joints, ok, 5)
