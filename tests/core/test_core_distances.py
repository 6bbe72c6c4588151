import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import (Chain, distance_bounds, distance_index, distance_names, distances_from_joints, forward,
                      joint_centres, lO_interval, lv2_interval, solve)

LIM = np.deg2rad(25)


def test_paper_bounds():
    """Eq. (11) from the joint limits: 1.9086 for l_v and l_O,2, 2.643 for l_O,3 (MATH.md; the printed
    0.6282 for l_v is wrong)."""
    b = distance_bounds(Chain.paper())
    assert b.names == ("l_v4", "l_O3", "l_v3", "l_O2", "l_v2")
    np.testing.assert_allclose(b.lower, [1.9086, 2.643, 1.9086, 1.9086, 1.9086], atol=5e-4)
    np.testing.assert_allclose(b.upper, [2, 3, 2, 2, 2])


def test_bounds_are_minima_over_the_box():
    """No sampled in-limit configuration goes below a lower bound, and corners come within 1e-3 of it."""
    for n in (5, 7):
        c = Chain.uniform(n)
        b = distance_bounds(c)
        rng = np.random.default_rng(0)
        beta = rng.uniform(-LIM, LIM, (40000, n))
        gamma = rng.uniform(-LIM, LIM, (40000, n))
        corners = rng.choice([-LIM, LIM], (40000, 2, n))
        beta = np.r_[beta, corners[:, 0]]
        gamma = np.r_[gamma, corners[:, 1]]
        d, _ = distances_from_joints(c, joint_centres(c, beta, gamma))
        assert np.all(d >= b.lower - 1e-9) and np.all(d <= b.upper + 1e-9)
        assert np.all(d.min(axis=0) - b.lower < 2e-3)


def test_names_and_index():
    c = Chain.uniform(6)
    assert distance_names(c) == ["l_v5", "l_O4", "l_v4", "l_O3", "l_v3", "l_O2", "l_v2"]
    assert distance_index(c, 4) == (0, 1)
    assert distance_index(c, 1) == (6, None)
    with pytest.raises(ValueError, match="section"):
        distance_index(c, 5)
    with pytest.raises(ValueError, match="section"):
        distance_index(c, 0)


def test_distances_from_joints_bad_input():
    c = Chain.paper()
    J = joint_centres(c, np.zeros(5), np.zeros(5))
    with pytest.raises(ValueError, match="joints"):
        distances_from_joints(c, J[:5])
    with pytest.raises(ValueError, match="O_0"):
        distances_from_joints(c, J + 1)
    bad = J.copy()
    bad[3] *= 1.1
    with pytest.raises(ValueError, match="link lengths"):
        distances_from_joints(c, bad)
    bad[3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        distances_from_joints(c, bad)


@settings(max_examples=40, deadline=None)
@given(n=st.sampled_from([4, 5, 8]), seed=st.integers(0, 2 ** 31), u=st.floats(0, 1), w=st.floats(0, 1),
       side=st.booleans())
def test_any_action_in_the_admissible_intervals_never_misses(n, seed, u, w, side):
    """MATH.md "an equivalent view": an l_v in its Eq. (11) range and an l_O inside lO_interval always give
    Delta >= 0 (the section's intersection exists) and respect the bend cone at UJ i+2."""
    c = Chain.uniform(n)
    b = distance_bounds(c)
    rng = np.random.default_rng(seed)
    F = forward(c, *rng.uniform(-LIM, LIM, (2, n)))
    p = np.full((n + 1, 3), np.nan)
    p[0] = 0
    p[n] = F[-1, :3, 3]
    p[n - 1] = F[-1, :3, 3] - c.lengths[-1] * F[-1, :3, 2]
    dist = np.zeros(c.n_distances)
    branches = np.zeros(n - 2, bool)
    for i in range(n - 2, 0, -1):
        iv, io = distance_index(c, i)
        if i >= 2:
            lv = b.lv_min[i] + u * (b.lv_max[i] - b.lv_min[i])
            lo, hi, ok = lO_interval(c, i, p[i + 1], p[i + 2], lv, b)
            if not ok:
                return          # dead end (the remaining links cannot reach): not a miss
            dist[iv], dist[io] = lv, lo + w * (hi - lo)
        else:
            lo, hi, ok = lv2_interval(c, p[2], p[3], b)
            if not ok:
                return
            dist[iv] = lo + w * (hi - lo)
        branches[n - 2 - i] = side
        # place this joint with the partial distances: solve must find the section
        T = F[-1].copy()
        sol = solve(c, T, np.where(dist > 0, dist, 1.0), branches)
        k = n - 2 - i
        assert sol.section_feasible[: k + 1].all()
        p[i] = sol.joints[i] if sol.feasible else _place(c, i, p, dist, side)
        theta = np.arccos(np.clip((p[i + 1] - p[i]) @ (p[i + 2] - p[i + 1]) / (c.lengths[i] * c.lengths[i + 1]), -1, 1))
        assert theta <= c.max_bend[i + 1] + 1e-7
    sol = solve(c, F[-1], dist, branches)
    assert sol.feasible


def _place(c, i, p, dist, side):
    from gsj_core import sphere_intersection
    iv, io = distance_index(c, i)
    r0 = dist[io] if io is not None else c.lengths[0]
    hit = sphere_intersection(np.zeros(3), r0, p[i + 1], c.lengths[i], p[i + 2], dist[iv])
    assert hit.exists
    return hit.select(side)
