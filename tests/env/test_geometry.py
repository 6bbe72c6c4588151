"""gsj_env.geometry (the float hot path) against gsj_core's batched functions, the independent reference."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from gsj_core import (Chain, angles_from_joints, distances_from_joints, forward, joint_centres, lO_interval,
                      lv2_interval, solve)
from gsj_env import geometry as geo
from gsj_env import geometry_batch as gb
from gsj_env.problem import ChainConstants

CHAINS = {5: Chain.paper(), 4: Chain.uniform(4, length=0.8, limit=np.deg2rad(30)),
          7: Chain(7, [1.0, 0.8, 1.2, 0.9, 1.1, 0.7, 1.0], np.deg2rad([9, -5, 0, 12, 3, 7, -9]),
                   np.deg2rad([-25, -20, -30, -25, -15, -25, -20]), np.deg2rad([25, 30, 20, 25, 15, 25, 20]),
                   np.deg2rad([-25, -25, -25, -20, -30, -25, -25]), np.deg2rad([25, 25, 20, 30, 25, 25, 25]))}
CONSTS = {n: ChainConstants(c) for n, c in CHAINS.items()}

actions = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3)


def random_config(chain, rng, scale=1.0):
    beta = rng.uniform(chain.beta_lo, chain.beta_hi) * scale
    gamma = rng.uniform(chain.gamma_lo, chain.gamma_hi) * scale
    return beta, gamma


def place_all(consts, target, acts):
    """Place every section with the float kernel; returns joints (n+1, 3) or None (dead end)."""
    n = consts.n
    a = target[:3, 2]
    rows = [None] * (n + 1)
    rows[0] = (0.0, 0.0, 0.0)
    rows[n] = tuple(target[:3, 3])
    rows[n - 1] = tuple(target[:3, 3] - consts.lengths[-1] * a)
    for k, i in enumerate(consts.sections):
        iv = consts.interval(i, rows[i + 1], rows[i + 2])
        if not iv.ok:
            return None
        rows[i] = geo.place(iv, *acts[k])[0]
    return np.array(rows)


@pytest.mark.parametrize("n", sorted(CHAINS))
def test_placements_are_the_closed_form(n):
    """Every placement is what gsj_core.solve returns for the distances and branches it realises, the
    link lengths hold, and the bends stay inside the Eq. (11) bend cone."""
    chain, consts = CHAINS[n], CONSTS[n]
    rng = np.random.default_rng(n)
    done = 0
    for _ in range(60):
        beta, gamma = random_config(chain, rng)
        target = forward(chain, beta, gamma)[-1]
        J = place_all(consts, target, rng.uniform(-1, 1, (n - 2, 3)))
        if J is None:
            continue
        done += 1
        assert np.allclose(np.linalg.norm(np.diff(J, axis=0), axis=1), chain.lengths, atol=1e-12)
        d, br = distances_from_joints(chain, J)
        sol = solve(chain, target, d, br)
        assert sol.feasible
        assert np.abs(sol.joints - J).max() < 1e-7
        assert sol.position_error < 1e-9 and sol.approach_error < 1e-9
        for k in range(1, n):          # bends at O_1..O_{n-1} (UJ 2..n) inside their cones
            u, v = J[k] - J[k - 1], J[k + 1] - J[k]
            bend = math.acos(np.clip(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)), -1, 1))
            assert bend <= chain.max_bend[k] + 1e-9
    assert done >= 40


@settings(max_examples=150, deadline=None)
@given(a=actions, seed=st.integers(0, 2 ** 31))
def test_no_action_misses_the_spheres(a, seed):
    """For a random (reachable) first section, any action in [-1, 1]^3 lands inside gsj_core's
    admissible l_O interval (lO_interval) for the l_v it picks: Delta >= 0 in Eq. (9)."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(seed)
    beta, gamma = random_config(chain, rng)
    J = joint_centres(chain, beta, gamma)
    i = 3
    iv = consts.interval(i, tuple(J[4]), tuple(J[5]))
    assert iv.ok                       # the true O_3 is admissible, so the interval is not empty
    joint, theta, phi, branch = geo.place(iv, *a)
    lv = np.linalg.norm(np.array(joint) - J[5])
    lo, hi, ok = lO_interval(chain, i, J[4], J[5], lv, consts.bounds)
    assert bool(ok) or lo - hi < 1e-9          # at an end of the interval: empty only by rounding
    lO = np.linalg.norm(joint)
    assert lo - 1e-9 <= lO <= hi + 1e-9
    nrm = np.cross(J[4], J[5])
    side = np.dot(joint, nrm) / np.linalg.norm(nrm)
    assert (side >= 0) == branch or abs(side) < 1e-9      # in the plane both branches coincide


@settings(max_examples=150, deadline=None)
@given(a=actions, seed=st.integers(0, 2 ** 31))
def test_section1_inside_lv2_interval(a, seed):
    """Section 1: the l_v2 an action realises lies in gsj_core.lv2_interval, and |O_1| = l_1."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(seed)
    J = joint_centres(chain, *random_config(chain, rng))
    iv = consts.interval(1, tuple(J[2]), tuple(J[3]))
    assert iv.ok
    joint = np.array(geo.place(iv, *a)[0])
    assert abs(np.linalg.norm(joint) - chain.lengths[0]) < 1e-9
    lo, hi, ok = lv2_interval(chain, J[2], J[3], consts.bounds)
    assert (bool(ok) or lo - hi < 1e-9) and lo - 1e-9 <= np.linalg.norm(joint - J[3]) <= hi + 1e-9


def test_interval_is_exact_at_its_ends():
    """Just outside [theta_lo, theta_hi] there is no admissible l_O (gsj_core.lO_interval empty) unless
    the end is the cone itself: the interval is the admissible set, not a subset of it."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(200):
        J = joint_centres(chain, *random_config(chain, rng))
        iv = consts.interval(3, tuple(J[4]), tuple(J[5]))
        L, l2 = chain.lengths[3], chain.lengths[4]
        if iv.theta_hi - iv.theta_lo < 1e-5:
            continue
        for theta, is_cone in ((iv.theta_lo, iv.theta_lo <= 1e-12), (iv.theta_hi, abs(iv.theta_hi - chain.max_bend[4]) < 1e-12)):
            step = 1e-4 if theta == iv.theta_hi else -1e-4
            inside = math.sqrt(L * L + l2 * l2 + 2 * L * l2 * math.cos(theta - 1e-6 * math.copysign(1, step)))
            assert bool(lO_interval(chain, 3, J[4], J[5], inside, consts.bounds)[2])
            if is_cone:
                continue
            out = math.sqrt(L * L + l2 * l2 + 2 * L * l2 * math.cos(theta + step))
            assert not bool(lO_interval(chain, 3, J[4], J[5], out, consts.bounds)[2])
            checked += 1
    assert checked > 20


@pytest.mark.parametrize("n", sorted(CHAINS))
def test_angles_and_tool_match_gsj_core(n):
    chain, consts = CHAINS[n], CONSTS[n]
    rng = np.random.default_rng(10 + n)
    for _ in range(20):
        beta, gamma = random_config(chain, rng)
        frames = forward(chain, beta, gamma)
        J = frames[:, :3, 3]
        b, g, r, p = geo.angles_and_tool(consts.lengths, consts.twists_cs, J.tolist())
        rb, rg = angles_from_joints(chain, J)
        assert np.allclose(b, rb, atol=1e-12) and np.allclose(g, rg, atol=1e-12)
        assert np.allclose(b, beta, atol=1e-9) and np.allclose(g, gamma, atol=1e-9)
        assert np.allclose(np.array(r), frames[-1, :3, :3], atol=1e-9)
        assert np.allclose(p, frames[-1, :3, 3], atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(a=actions, seed=st.integers(0, 2 ** 31), section=st.sampled_from([3, 2, 1]))
@example(a=(-1.0, 0.0, 0.0), seed=223, section=2)      # theta at its lower end, the phi range one point wide
def test_action_of_inverts_place(a, seed, section):
    chain, consts = CHAINS[5], CONSTS[5]
    J = joint_centres(chain, *random_config(chain, np.random.default_rng(seed)))
    iv = consts.interval(section, tuple(J[section + 1]), tuple(J[section + 2]))
    joint = geo.place(iv, *a)[0]
    back, ok = geo.action_of(iv, joint)
    assert ok
    again = geo.place(iv, *back)[0]
    assert np.abs(np.array(again) - np.array(joint)).max() < 1e-7


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2 ** 31), section=st.sampled_from([3, 2, 1]), scale=st.sampled_from([1.0, 0.0]))
def test_place_batch_is_place(seed, section, scale):
    """place_batch gives place's joint, bend and branch for every action, to the bit (the same arithmetic,
    compiled; the actions' ends and 0 too; scale 0: the straight arm, where the placing circle
    degenerates), and with ``p2`` the distances of each joint to O_{i+2} and O_0."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(seed)
    J = joint_centres(chain, *random_config(chain, rng, scale))
    iv = consts.interval(section, tuple(J[section + 1]), tuple(J[section + 2]))
    assert iv.ok
    acts = np.concatenate([rng.uniform(-1, 1, (32, 3)), [[-1, -1, -1], [1, 1, 1], [0, 0, 0], [-1, 1, 0]]])
    joints, theta, branch = gb.place_batch(iv, acts)
    for k, a in enumerate(acts):
        joint, th, _, br = geo.place(iv, *a)
        assert tuple(joints[k]) == joint
        assert theta[k] == th and branch[k] == br
    again, _, _, lv, lO = gb.place_batch(iv, acts, p2=tuple(J[section + 2]))
    assert np.array_equal(again, joints)
    np.testing.assert_allclose(lv, np.linalg.norm(joints - J[section + 2], axis=1), rtol=0, atol=1e-14)
    np.testing.assert_allclose(lO, np.linalg.norm(joints, axis=1), rtol=0, atol=1e-14)


def test_placement_frame_and_branch_side():
    """e1, e2, e3 orthonormal, right-handed; branch True is the e3 <= 0 side (module doc)."""
    rng = np.random.default_rng(0)
    for _ in range(100):
        p1 = rng.normal(size=3) * 2
        p2 = p1 + rng.normal(size=3)
        e1, e2, e3, Q, cA, sA = geo.placement_frame(tuple(p1), tuple(p2))
        m = np.array([e1, e2, e3])
        assert np.allclose(m @ m.T, np.eye(3), atol=1e-12) and np.linalg.det(m) > 0
        assert np.dot(e2, -p1) >= -1e-12
        q = p1 + rng.normal(size=3)
        side = np.dot(q - p1, e3)
        assert (np.dot(q, np.cross(p1, p2)) >= 0) == (side <= 0) or abs(side) < 1e-9


def test_straight_arm_is_well_conditioned():
    """The straight arm (every angle 0) is the collinear singularity of the distances (MATH.md); the
    action still picks a definite point, continuously."""
    chain, consts = CHAINS[5], CONSTS[5]
    J = joint_centres(chain, np.zeros(5), np.zeros(5))
    iv = consts.interval(3, tuple(J[4]), tuple(J[5]))
    assert iv.ok and iv.theta_lo == 0.0
    pts = [np.array(geo.place(iv, a0, 0.3, 1.0)[0]) for a0 in np.linspace(-1, -0.99, 5)]
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.all(np.isfinite(pts)) and steps.max() < 0.01


def test_link_quaternion_turns_z_onto_u():
    from gsj_env.worlds.boxgeom import quat_to_matrix
    rng = np.random.default_rng(1)
    for u in list(rng.normal(size=(50, 3))) + [np.array([0, 0, -1.0]), np.array([0, 0, 1.0])]:
        u = u / np.linalg.norm(u)
        m = quat_to_matrix(np.array(geo.link_quaternion(*u)))
        assert np.allclose(m[:, 2], u, atol=1e-9)


def test_section_distances_match_gsj_core():
    """The float port used by the env's info and Problem's evaluation: same distances (paper order) and
    branches as gsj_core.distances_from_joints."""
    c = Chain.uniform(7)
    rng = np.random.default_rng(21)
    beta, gamma = rng.uniform(-0.4, 0.4, (2, 40, 7))
    J = forward(c, beta, gamma)[..., :3, 3]
    want_d, want_b = distances_from_joints(c, J)
    for k in range(40):
        rows = J[k].tolist()
        dist, br = [], []
        for i in range(c.n - 2, 0, -1):
            l_v, l_O, branch = geo.section_distances(rows[i], rows[i + 1], rows[i + 2])
            dist += [l_v] if i == 1 else [l_v, l_O]
            br.append(branch)
        np.testing.assert_allclose(dist, want_d[k], rtol=0, atol=1e-12)
        assert br == want_b[k].tolist()


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2 ** 31), section=st.sampled_from([3, 2, 1]))
def test_place_distances_batch_recovers_points_from_their_distances(seed, section):
    """Eq. 7-9 independently: points O_i built on the sphere of radius l_{i+1} around O_{i+1} (random
    directions, numpy), their distances l_v = |O_i - O_{i+2}| and l_O = |O_i| and their side of the frame
    (branch True: e3 <= 0) give them back; distances whose spheres cannot meet (l_v beyond l_{i+1} + l_{i+2},
    or l_O beyond |O_{i+1}| + l_{i+1}) miss, with NaN joints and bends."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(seed)
    J = joint_centres(chain, *random_config(chain, rng))
    iv = consts.interval(section, tuple(J[section + 1]), tuple(J[section + 2]))
    p1, p2 = J[section + 1], J[section + 2]
    e3 = np.asarray(iv.frame[2])
    u = rng.normal(size=(64, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    q = p1 + iv.L * u
    side = (q - p1) @ e3
    keep = np.abs(side) > 1e-6                                 # off the frame's plane: one root per side
    q = q[keep]
    lv, lO, br = np.linalg.norm(q - p2, axis=1), np.linalg.norm(q, axis=1), side[keep] <= 0
    ok, joints, theta = gb.place_distances_batch(iv, lv, lO, br)
    assert ok.all()
    np.testing.assert_allclose(joints, q, rtol=0, atol=1e-9)
    bend = np.arccos(np.clip(((q - p1) @ (p1 - p2)) / (iv.L * np.linalg.norm(p1 - p2)), -1, 1))
    np.testing.assert_allclose(theta, bend, rtol=0, atol=1e-7)
    miss_ok, miss_joints, miss_theta = gb.place_distances_batch(
        iv, np.array([iv.L + iv.l2 + 0.05, lv[0]]), np.array([lO[0], np.linalg.norm(p1) + iv.L + 0.05]),
        np.array([True, False]))
    assert not miss_ok.any() and np.isnan(miss_joints).all() and np.isnan(miss_theta).all()


def _states(chain, consts, rng, section):
    """(P1, P2) of section: in-limit arms first (8), then random points (many dead ends), O_{i+1} at the
    base (2), and O_0 on the line of the last link (2: the frame's fallback perpendicular)."""
    arms = [joint_centres(chain, *random_config(chain, rng)) for _ in range(8)]
    P1 = np.concatenate([[J[section + 1] for J in arms], rng.normal(scale=2.0, size=(40, 3)), np.zeros((2, 3)),
                         [[0.0, 0.0, 1.5], [0.0, 0.0, -0.7]]])
    P2 = np.concatenate([[J[section + 2] for J in arms], rng.normal(scale=2.0, size=(40, 3)),
                         rng.normal(size=(2, 3)), [[0.0, 0.0, 2.5], [0.0, 0.0, -1.9]]])
    return P1, P2


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 31), n=st.sampled_from(sorted(CHAINS)))
def test_intervals_batch_is_section_interval(seed, n):
    """intervals_batch gives section_interval's ok row by row and, where ok, every number of the Interval
    (bends, psi bounds, frame, Q, cos A, sin A, P1) to the bit, for every section; sections_ok its ok."""
    chain, consts = CHAINS[n], CONSTS[n]
    rng = np.random.default_rng(seed)
    for section in consts.sections:
        P1, P2 = _states(chain, consts, rng, section)
        ok, table = consts.intervals_many(section, P1, P2)
        assert ok.dtype == bool and table.shape == (len(P1), len(gb.BATCH_COLUMNS))
        for k, (a, b) in enumerate(zip(P1.tolist(), P2.tolist())):
            iv = consts.interval(section, tuple(a), tuple(b))
            assert ok[k] == iv.ok
            if iv.ok:
                (e1, e2, e3, Q, cosA, sinA) = iv.frame
                want = (iv.theta_lo, iv.theta_hi, iv.psi_a, iv.psi_b, *e1, *e2, *e3, Q, cosA, sinA, *iv.p1)
                assert tuple(table[k].tolist()) == want
        assert ok[:8].all() and not ok.all()
        assert np.array_equal(consts.sections_ok(section, P1, P2), ok)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31), section=st.sampled_from([3, 2, 1]))
def test_place_rows_is_place_batch(seed, section):
    """place_rows places row b's actions in interval b: place_batch's joints in each, to the bit."""
    chain, consts = CHAINS[5], CONSTS[5]
    rng = np.random.default_rng(seed)
    P1, P2 = _states(chain, consts, rng, section)
    ok, table = consts.intervals_many(section, P1, P2)
    acts = np.clip(rng.normal(size=(int(ok.sum()), 5, 3)), -1, 1)
    got = gb.place_rows(section, table[ok], acts, consts.lengths[section], consts.lengths[section + 1])
    for b, k in enumerate(np.flatnonzero(ok)):
        iv = consts.interval(section, tuple(P1[k]), tuple(P2[k]))
        assert np.array_equal(got[b], gb.place_batch(iv, acts[b])[0])
