"""Section 4 of the paper, recomputed (agents.paper, `gsj paper`): the figures of MATH.md hold."""

from __future__ import annotations

import itertools
import json
import os
import time

import numpy as np
import pytest

from agents import paper as A
from agents.cli import main
from gsj_core import Chain, solve, sphere_intersection_paper
from gsj_core import paper as P


@pytest.fixture(scope="module")
def chain():
    return Chain.paper()


@pytest.fixture(scope="module")
def space():
    return A.Cylinder.paper()


@pytest.fixture(scope="module")
def pose_check(chain, space):
    return A.check_pose(chain, P.tip_pose(), P.DISTANCES, space, reference=P.tip_pose(raw=True))


# ------------------------------------------------------------------------------------ Section 4.1
def test_printed_pose_is_met_to_its_rounding(chain, space):
    raw = P.tip_pose(raw=True)
    pc = A.check_pose(chain, raw, P.DISTANCES, space, reference=raw)
    assert pc.solution.feasible.all()
    assert np.nanmax(pc.position_error) < 1e-12
    # the printed a5 has norm 1.0000159: that rounding is all that is left
    assert np.nanmax(pc.approach_error) == pytest.approx(np.linalg.norm(P.A5) - 1.0, rel=0.05)
    assert 1.5e-5 < np.nanmax(pc.approach_error) < 1.7e-5


def test_six_of_eight_branches_within_limits(pose_check):
    s = pose_check.solution
    assert s.feasible.all()
    assert int(s.within_limits.sum()) == 6
    inside = np.degrees(pose_check.max_angle[s.within_limits])
    outside = np.sort(np.degrees(pose_check.max_angle[~s.within_limits]))
    assert inside.min() == pytest.approx(21.4, abs=0.05)
    assert inside.max() == pytest.approx(24.1, abs=0.05)
    np.testing.assert_allclose(outside, [33.4, 34.2], atol=0.05)


def test_roll_is_left_free_by_3_to_8_degrees(pose_check):
    roll = np.degrees(np.abs(pose_check.solution.roll_error))
    assert roll.min() > 2.9 and roll.max() < 8.0
    assert np.all(roll[pose_check.solution.within_limits] > 3.5)


def test_paper_distances_clear_delta_but_not_two_delta(pose_check, chain):
    within = pose_check.solution.within_limits
    clear = pose_check.min_clearance[within]
    assert np.all(clear > chain.link_radius)            # the envelope test d_min > delta
    assert np.all(clear < 2 * chain.link_radius)        # Eq. (16) as printed fails
    assert clear.min() == pytest.approx(0.55 - 0.263, abs=0.002)


def test_eq8_denominator_small_and_paper_formula_agrees_at_the_pose(pose_check, chain):
    d = A.eq8_denominator(pose_check.solution.joints)
    assert np.all(np.abs(d) < 0.05) and np.all(np.abs(d) > 0.005)
    err, defined = A.paper_formula_error(chain, pose_check.solution.joints)
    assert defined.all() and np.nanmax(err) < 1e-10


def test_paper_labels_are_the_larger_z_root(pose_check, chain):
    j = pose_check.solution.joints
    labels = A.paper_labels(j)
    for k in range(len(j)):
        for c, i in enumerate(range(chain.n - 2, 0, -1)):
            lv = np.linalg.norm(j[k, i + 2] - j[k, i])
            plus, minus, exists, defined = sphere_intersection_paper(j[k, i + 1], 1.0, j[k, i + 2], lv,
                                                                     np.linalg.norm(j[k, i]))
            assert defined
            is_plus = np.linalg.norm(plus - j[k, i]) < np.linalg.norm(minus - j[k, i])
            assert is_plus == labels[k, c]
    # gsj_core's branch and the paper's sign differ exactly where D > 0 (m_z = -D < 0)
    d = A.eq8_denominator(j)
    np.testing.assert_array_equal(labels, pose_check.branches ^ (d > 0))


def test_eq11_printed_lv_bound_is_wrong(chain):
    e = A.eq11_check(chain, samples=20000)
    np.testing.assert_allclose(e["computed_lower"], [1.9086, 2.6430, 1.9086, 1.9086, 1.9086], atol=1e-4)
    assert e["printed_lower"][0] == 0.6282
    # sampled joint vectors never get below the computed bound and reach it (the bend is largest at a corner)
    assert np.all(np.array(e["sampled_min"]) >= np.array(e["computed_lower"]) - 1e-9)
    assert e["sampled_min"][0] == pytest.approx(1.9086, abs=1e-4)


# ------------------------------------------------------------------------------------ Eq. (12)-(16)
def test_segment_clearance_is_the_sampled_eq15_value(space):
    rng = np.random.default_rng(3)
    p0 = rng.normal(0, 0.3, (50, 3)) + np.array([0.2, -0.8, 2.0])
    p1 = p0 + rng.normal(0, 0.6, (50, 3))
    np.testing.assert_allclose(A.segment_clearance(space, p0, p1), A.segment_clearance_sampled(space, p0, p1),
                               atol=1e-12)


def test_point_clearance_is_signed(space):
    u = space.axis
    e = np.cross(u, [1.0, 0, 0])
    e /= np.linalg.norm(e)
    mid = 0.5 * (space.start + space.end)
    assert A.point_clearance(space, mid) == pytest.approx(space.radius)
    assert A.point_clearance(space, mid + 0.7 * e) == pytest.approx(space.radius - 0.7)
    assert A.point_clearance(space, space.start - 0.1 * u) == pytest.approx(-0.1)
    with pytest.raises(ValueError):
        A.Cylinder([0, 0, 0], [0, 0, 0], 1.0)
    with pytest.raises(ValueError):
        A.Cylinder([0, 0, 0], [0, 0, 1], -1.0)


def test_enclosing_cylinder_of_points_on_a_cylinder():
    t = np.linspace(0, 4 * np.pi, 40)
    axis = np.array([0.1, 0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0])
    e1 = np.cross(axis, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    pts = 0.3 * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2) + (t / 3)[:, None] * axis
    r, u = A.enclosing_cylinder(pts, guess=[0, 0, 1])
    assert r == pytest.approx(0.3, abs=1e-4)
    assert abs(u @ axis) == pytest.approx(1.0, abs=1e-6)


# ------------------------------------------------------------------------------------ Figure 8
def test_figure8_successive_narrowing_equals_the_full_grid(chain, space):
    tip = P.tip_pose()
    f8 = A.figure8(chain, tip, space, step=0.02)
    grid = np.array(list(itertools.product(*f8.grids)))
    br = A.branch_combinations(chain)
    s = solve(chain, tip, grid[:, None, :], br[None])
    ok = s.within_limits & (A.link_clearances(space, s.joints).min(axis=-1) > chain.link_radius)
    assert f8.full_grid == len(grid)
    assert f8.n_combinations == int(ok.any(axis=1).sum()) > 0
    assert f8.n_solutions == int(ok.sum())
    assert f8.per_branch == {A.branch_name(b): int(c) for b, c in zip(br, ok.sum(axis=0))}
    assert f8.evaluated < 2 * f8.full_grid * len(br) / 10           # the narrowing pays
    passing = grid[ok.any(axis=1)]
    np.testing.assert_allclose(f8.lower, passing.min(axis=0))
    np.testing.assert_allclose(f8.upper, passing.max(axis=0))
    for d in range(grid.shape[1]):
        vals, counts = np.unique(passing[:, d], return_counts=True)
        np.testing.assert_array_equal(f8.histograms[d][np.searchsorted(f8.grids[d], vals)], counts)
    # the sample is made of passing tuples
    assert len(f8.sample) == f8.n_combinations
    assert {tuple(r) for r in np.round(f8.sample, 9)} == {tuple(r) for r in np.round(passing, 9)}


def test_figure8_with_printed_eq16_is_empty(chain, space):
    f8 = A.figure8(chain, P.tip_pose(), space, step=0.02, clearance_factor=2.0)
    assert f8.last_link_clearance < 0.4
    assert f8.n_combinations == 0 and f8.n_solutions == 0


def test_figure8_rejects_bad_arguments(chain, space):
    with pytest.raises(ValueError, match="step"):
        A.figure8(chain, P.tip_pose(), space, step=0)
    with pytest.raises(ValueError, match="step"):
        A.figure8(chain, P.tip_pose(), space, step=0.3)         # no grid value inside [1.9086, 2]
    with pytest.raises(ValueError, match="tip_pose"):
        A.figure8(chain, np.eye(3), space, step=0.02)


# ------------------------------------------------------------------------------------ Figure 9
def test_figure9_sweep(chain, space):
    vals = np.unique(np.round(np.r_[P.FIG9_LV4, A.FIG9_LAST], 10))
    f9 = A.figure9(chain, P.tip_pose(), space, vals, P.DISTANCES[1:])
    assert f9.whole_sweep == ["+-+", "-++"]
    assert f9.last_link_motion < 1e-12                         # link 5 does not move
    assert not f9.solvable[-1] and f9.solvable[:-1].all()      # the printed end 1.9989 has no solution
    assert len(f9.edges) == 1 and 1.9983 < f9.edges[0] < 1.9989
    # a fixed all-'+' sign of Eq. (9) stays within the limits but switches configuration twice
    plus = f9.paper_choice["+++"]
    assert plus["within_limits"] == int(f9.solvable.sum())
    assert len(plus["jumps"]) == 2 and all(d > 0.2 for _, _, d in plus["jumps"])
    with pytest.raises(ValueError, match="others"):
        A.figure9(chain, P.tip_pose(), space, vals, P.DISTANCES)


# ------------------------------------------------------------------------------------ Figures 10-13
@pytest.mark.parametrize("axis, sign, far", [(0, "-", True), (1, "+", True), (2, "-", True),
                                              (0, "+", False), (1, "-", False)])
def test_path_directions(chain, space, axis, sign, far):
    d = P.DISTANCES.copy()
    if axis == 2:
        d[0] = P.Z_PATH_LV4
    path = A.straight_path(chain, P.tip_pose(), d, space, axis, step=0.001, max_travel=0.1)
    best = path.best[sign]
    if far:      # -x, +y, -z: some branch stays within the limits over the whole 0.1 tested here
        assert best["within_limits"] >= 0.1 - 1e-12
    else:        # +x, -y: the spheres miss (section 3) after at most 0.002
        assert best["solvable"] <= 0.002 + 1e-12
        assert all(leg.reason.startswith("spheres miss") for leg in path.legs[sign].values())


def test_path_extents_and_eq8_crossing(chain, space):
    d = P.DISTANCES.copy()
    d[0] = P.Z_PATH_LV4
    path = A.straight_path(chain, P.tip_pose(), d, space, 2, step=0.001, max_travel=0.2)
    assert path.best["-"]["within_limits"] == pytest.approx(0.118, abs=1e-9)
    assert path.best["+"]["within_limits"] == pytest.approx(0.006, abs=1e-9)
    cross = A.denominator_crossings(chain, path, P.tip_pose(), 2)
    inside = [c for c in cross if c["within_limits"]]
    assert inside and all(abs(c["relative_D"]) < 1e-12 for c in inside)
    assert any(not c["paper_formula_defined"] for c in inside)
    assert all(c["bend_deg"] > 5 for c in inside)              # D = 0 without parallel links


def test_circle_path(chain, space):
    path = A.circle_path(chain, P.tip_pose(), P.DISTANCES, space, step_deg=0.1, max_deg=40)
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
    chosen, last, reason = A.track_branch(joints, np.ones((11, 2), bool), 0)
    np.testing.assert_array_equal(chosen, [0] * 6 + [1] * 5)
    assert (last, reason) == (10, "end of path")
    ok = np.ones((11, 2), bool)
    ok[4:] = False
    chosen, last, reason = A.track_branch(joints, ok, 1)
    assert (last, reason) == (3, "spheres miss")
    with pytest.raises(ValueError, match="start"):
        A.track_branch(joints, ok, 5)


# ------------------------------------------------------------------------------------ the command
@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    t = time.perf_counter()
    code = main(["paper", "--out", str(out), "--no-progress"])
    return out, code, time.perf_counter() - t


def test_gsj_paper_coarse_writes_every_file(coarse_run):
    from agents.cmd_paper import OUTPUTS
    out, code, seconds = coarse_run
    assert code == 0
    assert seconds < 60
    for name in OUTPUTS:
        path = os.path.join(out, name)
        assert os.path.isfile(path) and os.path.getsize(path) > 0, name
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)                                  # strict JSON (no NaN)
    assert summary["section_4_1"]["within_limits"] == 6
    assert summary["figure8"]["step"] == A.DEFAULT_STEP and summary["figure8"]["n_combinations"] > 0
    assert summary["figure8_printed_eq16"]["n_combinations"] == 0
    assert {c["verdict"] for c in summary["claims"]} <= {"holds", "wrong", "partly", "unstated"}
    data = np.load(os.path.join(out, "data.npz"))
    assert data["fig9_beta"].shape[1:] == (8, 5)
    with open(os.path.join(out, "claims.md")) as fh:
        assert fh.read().startswith("| claim |")


@pytest.mark.parametrize("argv, message", [
    (["--step", "-1"], "--step"), (["--step", "0.2"], "--step"), (["--step", "nan"], "--step"),
    (["--path-step", "0"], "--path-step"), (["--circle-step", "20"], "--circle-step"),
    (["--path-step", "0.05", "--max-travel", "0.01"], "--path-step"), (["--dpi", "5"], "--dpi")])
def test_gsj_paper_bad_arguments(tmp_path, capsys, argv, message):
    assert main(["paper", "--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_gsj_paper_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["paper", "--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err


def test_gsj_paper_step_options_exclusive(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["paper", "--out", str(tmp_path), "--step", "0.01", "--paper-step"])
    assert exc.value.code == 2


def test_smallest_enclosing_circle_is_exact():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(200, 6, 2))
    best = np.full(200, np.inf)                       # brute force: every pair and triple circle
    for idx in itertools.chain(itertools.combinations(range(6), 2), itertools.combinations(range(6), 3)):
        pts = q[:, idx]
        if len(idx) == 2:
            c = pts.mean(axis=1)
        else:
            a, b, cc = pts[:, 0], pts[:, 1], pts[:, 2]
            c, _ = A._circumcircles(a, b, cc)
        r = np.linalg.norm(pts[:, 0] - c, axis=-1)
        inside = np.all(np.linalg.norm(q - c[:, None], axis=-1) <= r[:, None] + 1e-12, axis=-1)
        best = np.where(inside, np.minimum(best, r), best)
    np.testing.assert_allclose(A._mec(q), best, atol=1e-12)
