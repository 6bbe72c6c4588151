"""The public seams between Sim, Problem and the environments: Problem.tip (a Tip), tip_for / use_tip and
the per-target memo, Problem.segment_clearance (counted, on its own world), Problem.evaluate_rows,
Sim.activate, and the constants gsj_env exports."""

import math

import gymnasium as gym
import numpy as np
import pytest

import gsj_env
from gsj_core import Chain, forward
from gsj_env import Problem, Sim, Tip
from gsj_env import worlds as W


def _shifted(T, d):
    out = np.array(T, float)
    out[:3, 3] += d
    return out


def test_tip_fields_are_the_target(prob):
    """p_n, a_n, n_n are the pose's translation, z and x axes; O_{n-1} = p_n - l_n a_n (Eq. 4), which is
    the witness's O_{n-1} (its forward kinematics reach the target)."""
    tip = prob.tip
    T = prob.target
    assert isinstance(tip, Tip) and tip.pose is T
    assert np.array_equal(tip.p_n, T[:3, 3]) and np.array_equal(tip.a_n, T[:3, 2])
    assert np.array_equal(tip.n_n, T[:3, 0])
    assert all(type(x) is float for x in tip.p_n + tip.a_n + tip.n_n + tip.o_n1)
    l_n = prob.chain.lengths[-1]
    assert np.allclose(tip.o_n1, T[:3, 3] - l_n * T[:3, 2], atol=1e-12)
    W_ = prob.world.witness
    assert np.allclose(tip.o_n1, W_[prob.n - 1], atol=1e-6) and np.allclose(tip.p_n, W_[prob.n], atol=1e-6)


def test_tip_for_does_not_switch_and_use_tip_does(prob):
    T0 = prob.target
    other = prob.tip_for(_shifted(T0, (0.0, 0.0, -0.1)))
    assert prob.target is T0                         # tip_for leaves the current target alone
    assert other.memo == {} and other.p_n[2] == pytest.approx(T0[2, 3] - 0.1)
    old = prob.tip
    try:
        prob.use_tip(other)
        assert prob.tip is other and prob.target is other.pose
        J = prob.start()
        assert np.array_equal(J[prob.n], other.p_n) and np.array_equal(J[prob.n - 1], other.o_n1)
    finally:
        prob.use_tip(old)
    with pytest.raises(ValueError, match="tip: expected a gsj_env.problem.Tip"):
        prob.use_tip(tuple(old))
    with pytest.raises(ValueError, match="target"):
        prob.tip_for(np.eye(3))


def test_memo_counts_the_tip_link_once_per_target(prob):
    """tip_clearance is queried once per Tip and kept in its memo across use_tip switches;
    reset_target_cache empties the memo of the current one."""
    old = prob.tip
    a = prob.tip_for(old.pose)
    b = prob.tip_for(_shifted(old.pose, (0.0, 0.0, -0.05)))
    try:
        q = prob.query_count
        prob.use_tip(a)
        ca = prob.tip_clearance
        prob.use_tip(b)
        cb = prob.tip_clearance
        assert prob.query_count == q + 2
        prob.use_tip(a)
        assert prob.tip_clearance == ca and prob.query_count == q + 2       # from a's memo
        assert a.memo["tip_clearance"] == ca and b.memo["tip_clearance"] == cb
        prob.reset_target_cache()
        assert a.memo == {}
        assert prob.tip_clearance == ca and prob.query_count == q + 3
        # the same number as an uncached query of link n
        assert ca == prob.link_clearance(a.o_n1, a.p_n)
    finally:
        prob.use_tip(old)


def test_segment_clearance_is_counted_and_agrees(prob):
    """segment_clearance of every witness link equals Problem.check's per-link clearance and
    link_clearance's (one query each, counted)."""
    Wt = prob.world.witness
    rows = Wt.tolist()
    chk = prob.check(Wt)
    q = prob.query_count
    got = [prob.segment_clearance(rows[k - 1], rows[k], k) for k in range(1, prob.n + 1)]
    assert prob.query_count == q + prob.n
    assert got == chk.clearance.tolist()
    assert got == [prob.link_clearance(Wt[k - 1], Wt[k]) for k in range(1, prob.n + 1)]


def test_segment_clearance_activates_its_own_world(chain):
    """Two Problems in one Sim: each query goes to the Problem's own world whatever was active."""
    sim = Sim(chain, 0.25)
    try:
        a = Problem(W.suite("heldout")[0], chain, sim=sim)
        b = Problem(W.suite("heldout-hard")[1], chain, sim=sim)
        ra, rb = a.world.witness.tolist(), b.world.witness.tolist()
        alone_a = [a.segment_clearance(ra[k - 1], ra[k], k) for k in range(1, 6)]
        assert sim.active_slot == a.slot
        alone_b = [b.segment_clearance(rb[k - 1], rb[k], k) for k in range(1, 6)]
        assert sim.active_slot == b.slot
        assert alone_a != alone_b
        assert [a.segment_clearance(ra[k - 1], ra[k], k) for k in range(1, 6)] == alone_a
        sim.activate(b.slot)
        assert a.check(a.world.witness).clearance.tolist() == alone_a
        assert a.rays([(0.0, 0.0, 0.5)], [(0.0, 0.0, 0.6)]) == [1.0] and sim.active_slot == a.slot
    finally:
        sim.close()


def test_sim_activate_validates(chain):
    sim = Sim(chain, 0.25)
    try:
        assert sim.active_slot is None
        with pytest.raises(ValueError, match="slot: no world is loaded"):
            sim.activate(0)
        s0 = sim.load(W.paper_world())
        s1 = sim.load(W.suite("heldout")[0])
        assert sim.active_slot == s0            # the first load becomes active
        sim.activate(s1)
        assert sim.active_slot == s1
        with pytest.raises(ValueError, match=r"slot: expected a loaded world's slot in \[0, 1\], got 2"):
            sim.activate(2)
        with pytest.raises(ValueError, match="got -1"):
            sim.activate(-1)
        sim.clear()
        assert sim.active_slot is None
    finally:
        sim.close()


def test_evaluate_rows_is_evaluate_without_queries(prob):
    """evaluate_rows on rows with their clearances gives evaluate's verdict, field by field, and makes
    no query."""
    Wt = prob.world.witness
    full = prob.evaluate(Wt)
    q = prob.query_count
    ev = prob.evaluate_rows(Wt.tolist(), full.clearance)
    assert prob.query_count == q
    assert ev.success and full.success
    for name in ev.__dataclass_fields__:
        x, y = getattr(ev, name), getattr(full, name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y), name
        else:
            assert x == y or (x != x and y != y), name
    # a clearance list with a collision makes it not collision-free, the rest unchanged
    cl = full.clearance.tolist()
    cl[2] = 0.0
    bad = prob.evaluate_rows(Wt.tolist(), cl)
    assert not bad.collision_free and not bad.success and bad.min_clearance == 0.0 and bad.target_met


def test_target_met_follows_the_public_tolerances(prob):
    """Evaluation.target_met: the position error against POSITION_TOL * max(1, reach) (the exported
    constant, not a copy)."""
    old = prob.tip
    tol = gsj_env.POSITION_TOL * max(1.0, prob.chain.reach)
    rows = prob.world.witness.tolist()
    cl = [1.0] * prob.n
    try:
        for frac, met in ((0.5, True), (2.0, False)):
            prob.set_target(_shifted(old.pose, (frac * tol, 0.0, 0.0)))
            ev = prob.evaluate_rows(rows, cl)
            assert ev.target_met is met
            assert ev.position_error == pytest.approx(frac * tol, rel=1e-3)
    finally:
        prob.use_tip(old)


def test_exported_constants():
    assert gsj_env.ENV_IDS == (gsj_env.REACH_ID, gsj_env.PATH_ID)
    for env_id in gsj_env.ENV_IDS:
        assert env_id in gym.registry
    assert gsj_env.COLLISION_TOL == gsj_env.sim.COLLISION_TOL
    assert gsj_env.POSITION_TOL == gsj_env.problem.POSITION_TOL
    assert gsj_env.APPROACH_TOL == gsj_env.problem.APPROACH_TOL
    assert isinstance(gsj_env.OBS_VERSION, int)


def test_validate_pose_names_the_argument():
    T = forward(Chain.paper(), np.full(5, 0.1), np.full(5, -0.1))[-1]
    assert np.array_equal(W.validate_pose("target", T), T)
    with pytest.raises(ValueError, match="my_pose: expected a 4x4 homogeneous transform"):
        W.validate_pose("my_pose", np.eye(3))
    R = np.eye(4)
    R[0, 0] = -1.0
    with pytest.raises(ValueError, match="my_pose: expected a proper rotation"):
        W.validate_pose("my_pose", R)
    S = np.eye(4)
    S[3, 3] = 2.0
    with pytest.raises(ValueError, match=r"my_pose: expected the last row \[0, 0, 0, 1\]"):
        W.validate_pose("my_pose", S)
    N = np.eye(4)
    N[0, 3] = math.nan
    with pytest.raises(ValueError, match="my_pose: expected finite values"):
        W.validate_pose("my_pose", N)
