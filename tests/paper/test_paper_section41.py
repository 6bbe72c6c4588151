"""Section 4.1 and Eq. (8)-(9), (11) recomputed (gsj_paper.section41, eq8, eq11): the figures of MATH.md."""

from __future__ import annotations

import numpy as np
import pytest

import gsj_paper as G
from gsj_core import sphere_intersection_paper
from gsj_core import paper as P


def test_printed_pose_is_met_to_its_rounding(chain, space):
    raw = P.tip_pose(raw=True)
    pc = G.section41_check(chain, raw, P.DISTANCES, space, reference=raw)
    assert pc.solution.feasible.all()
    assert np.nanmax(pc.position_error) < 1e-12
    # the printed a5 has norm 1.0000159: that rounding is all that is left
    assert np.nanmax(pc.approach_error) == pytest.approx(np.linalg.norm(P.A5) - 1.0, rel=0.05)
    assert 1.5e-5 < np.nanmax(pc.approach_error) < 1.7e-5


def test_six_of_eight_branches_within_limits(section41):
    s = section41.solution
    assert s.feasible.all()
    assert int(s.within_limits.sum()) == 6
    inside = np.degrees(section41.max_angle[s.within_limits])
    outside = np.sort(np.degrees(section41.max_angle[~s.within_limits]))
    assert inside.min() == pytest.approx(21.4, abs=0.05)
    assert inside.max() == pytest.approx(24.1, abs=0.05)
    np.testing.assert_allclose(outside, [33.4, 34.2], atol=0.05)


def test_roll_is_left_free_by_3_to_8_degrees(section41):
    roll = np.degrees(np.abs(section41.solution.roll_error))
    assert roll.min() > 2.9 and roll.max() < 8.0
    assert np.all(roll[section41.solution.within_limits] > 3.5)


def test_paper_distances_clear_delta_but_not_two_delta(section41, chain):
    within = section41.solution.within_limits
    clear = section41.min_clearance[within]
    assert np.all(clear > chain.link_radius)            # the envelope test d_min > delta
    assert np.all(clear < 2 * chain.link_radius)        # Eq. (16) as printed fails
    assert clear.min() == pytest.approx(0.55 - 0.263, abs=0.002)


def test_eq8_denominator_small_and_paper_formula_agrees_at_the_pose(section41, chain):
    d = G.eq8_denominator(section41.solution.joints)
    assert np.all(np.abs(d) < 0.05) and np.all(np.abs(d) > 0.005)
    err, defined = G.paper_formula_error(chain, section41.solution.joints)
    assert defined.all() and np.nanmax(err) < 1e-10


def test_paper_labels_are_the_larger_z_root(section41, chain):
    j = section41.solution.joints
    labels = G.paper_labels(j)
    for k in range(len(j)):
        for c, i in enumerate(range(chain.n - 2, 0, -1)):
            lv = np.linalg.norm(j[k, i + 2] - j[k, i])
            plus, minus, exists, defined = sphere_intersection_paper(j[k, i + 1], 1.0, j[k, i + 2], lv,
                                                                     np.linalg.norm(j[k, i]))
            assert defined
            is_plus = np.linalg.norm(plus - j[k, i]) < np.linalg.norm(minus - j[k, i])
            assert is_plus == labels[k, c]
    # gsj_core's branch and the paper's sign differ exactly where D > 0 (m_z = -D < 0)
    d = G.eq8_denominator(j)
    np.testing.assert_array_equal(labels, section41.branches ^ (d > 0))


def test_eq11_printed_lv_bound_is_wrong(chain):
    e = G.eq11_check(chain, samples=20000)
    np.testing.assert_allclose(e["computed_lower"], [1.9086, 2.6430, 1.9086, 1.9086, 1.9086], atol=1e-4)
    assert e["printed_lower"][0] == G.PAPER_EQ11_LOWER[0] == 0.6282
    # sampled joint vectors never get below the computed bound and reach it (the bend is largest at a corner)
    assert np.all(np.array(e["sampled_min"]) >= np.array(e["computed_lower"]) - 1e-9)
    assert e["sampled_min"][0] == pytest.approx(1.9086, abs=1e-4)


def test_branch_codes_and_names_follow_the_combination_order(chain):
    br = G.branch_combinations(chain)
    assert br.shape == (2 ** (chain.n - 2), chain.n - 2) and br[0].all() and not br[-1].any()
    np.testing.assert_array_equal(G.branch_code(br), np.arange(len(br)))
    names = [G.branch_name(b) for b in br]
    assert len(set(names)) == len(br) and names[0] == "+++" and names[5] == "-+-"
