"""gsj_env.Problem: the non-Gym API of the planners (one implementation with the environments)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain, solve
from gsj_env import Problem
from gsj_env import worlds as W


def test_start_and_sections(prob):
    J = prob.start()
    n = prob.n
    assert prob.sections == tuple(range(n - 2, 0, -1))
    assert np.all(J[0] == 0) and np.all(np.isnan(J[1:n - 1]))
    T = prob.target
    assert np.allclose(J[n], T[:3, 3]) and np.allclose(J[n - 1], T[:3, 3] - prob.chain.lengths[-1] * T[:3, 2])
    assert prob.new_links(3) == (4,) and prob.new_links(1) == (2, 1)


def test_place_many_equals_place(prob):
    J = prob.start()
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1.2, 1.2, (32, 3))
    pls = prob.place_many(3, J, acts)
    assert len(pls) == 32
    for k in range(32):
        one = prob.place(3, J, acts[k])
        assert np.allclose(one.joint, pls.joints[k]) and one.branch == pls.branch[k]
        assert one.clipped == pls.clipped[k] == bool(np.any(np.abs(acts[k]) > 1))
        assert one.l_v == pytest.approx(pls.l_v[k]) and one.l_O == pytest.approx(pls.l_O[k])


def test_place_distances_roundtrip(prob):
    """place -> its distances -> place_distances gives the same joint (scalar and batched), and the full
    closed form (gsj_core.solve) agrees."""
    rng = np.random.default_rng(1)
    J = prob.start()
    for s in prob.sections:
        pls = prob.place_many(s, J, rng.uniform(-1, 1, (16, 3)))
        back = prob.place_distances(s, J, pls.l_v, pls.l_O, pls.branch)
        assert np.all(back.ok) and np.all(back.admissible)
        assert np.abs(back.joints - pls.joints).max() < 1e-7
        one = prob.place_distances(s, J, float(pls.l_v[0]), float(pls.l_O[0]), bool(pls.branch[0]))
        assert one.ok and np.allclose(one.joint, pls.joints[0], atol=1e-7)
        J = prob.with_joint(J, s, pls.joints[0])
    ev = prob.evaluate(J)
    sol = solve(prob.chain, prob.target, ev.distances, ev.branches)
    assert np.abs(sol.joints - J).max() < 1e-7
    assert np.allclose(sol.beta, ev.beta, atol=1e-9) and np.allclose(sol.gamma, ev.gamma, atol=1e-9)
    assert sol.roll_error == pytest.approx(ev.roll_error, abs=1e-9)
    assert bool(sol.within_limits) == ev.within_limits
    ev2 = prob.evaluate_distances(ev.distances, ev.branches)
    assert np.allclose(ev2.joints, J, atol=1e-7) and ev2.success == ev.success


def test_place_distances_that_miss(prob):
    J = prob.start()
    pl = prob.place_distances(3, J, 5.0, 2.9, True)           # l_v beyond l_4 + l_5: the spheres miss
    assert not pl.ok and np.all(np.isnan(pl.joint))
    pl = prob.place_distances(3, J, 1.99, 0.1, True)           # l_O far too small
    assert not pl.ok
    ev = prob.evaluate_distances([5.0, 2.9, 1.97, 1.97, 1.97], [True] * 3)
    assert not ev.complete and not ev.success


def test_clearance_api_and_counters(prob):
    w = prob.world
    prob.reset_counts()
    c = prob.check(w.witness)
    assert prob.query_count == prob.n
    cs = prob.links_clearance(w.witness[:-1], w.witness[1:])
    assert prob.query_count == 2 * prob.n
    assert np.allclose(cs, c.clearance)
    one = prob.link_clearance(w.witness[0], w.witness[1])
    assert one == pytest.approx(c.clearance[0]) and prob.query_count == 2 * prob.n + 1
    ev = prob.evaluate(w.witness)
    assert ev.success and ev.target_met and ev.collision_free and ev.within_limits
    assert ev.limit_excess == 0.0 and ev.min_clearance == pytest.approx(c.min_clearance)
    obs = prob.observe(3, prob.start())
    assert obs.dtype == np.float32 and prob.ray_count > 0


def test_links_collide_is_the_clearance_verdict(prob):
    """links_collide: links_clearance <= COLLISION_TOL link by link (the witness clear, the same links
    pushed into the walls colliding), K queries, bad input named."""
    from gsj_env.sim import COLLISION_TOL

    w = prob.world
    rng = np.random.default_rng(0)
    A = np.concatenate([w.witness[:-1], w.witness[:-1] + rng.normal(size=(prob.n, 3)) * 0.5])
    B = np.concatenate([w.witness[1:], w.witness[1:] + rng.normal(size=(prob.n, 3)) * 0.5])
    prob.reset_counts()
    hit = prob.links_collide(A, B)
    assert hit.dtype == bool and prob.query_count == 2 * prob.n
    np.testing.assert_array_equal(hit, prob.links_clearance(A, B) <= COLLISION_TOL)
    assert not hit[:prob.n].any() and hit[prob.n:].any()
    with pytest.raises(ValueError, match="A, B"):
        prob.links_collide(A[:, :2], B[:, :2])
    with pytest.raises(ValueError, match="finite"):
        prob.links_collide(np.full((1, 3), np.nan), B[:1])


def test_bounded_clearance_is_the_clearance_capped(prob):
    """links_clearance(bound=b): min(clearance, b) link by link (pybullet's query bounded by b), the same
    count of queries; a bound not above COLLISION_TOL is refused by name."""
    w = prob.world
    rng = np.random.default_rng(2)
    A = np.concatenate([w.witness[:-1], w.witness[:-1] + rng.normal(size=(prob.n, 3)) * 0.3])
    B = np.concatenate([w.witness[1:], w.witness[1:] + rng.normal(size=(prob.n, 3)) * 0.3])
    full = prob.links_clearance(A, B)
    for bound in (0.1, 0.02, 0.0011):
        q = prob.query_count
        got = prob.links_clearance(A, B, bound=bound)
        assert prob.query_count == q + len(A)
        np.testing.assert_array_equal(got, np.minimum(full, bound))
    assert (full > 0.1).any() and (full < 0.02).any()
    for bad in (0.0, 0.001, "x"):
        with pytest.raises(ValueError, match="bound"):
            prob.links_clearance(A, B, bound=bad)


def test_interval_is_remembered_for_the_same_state(prob):
    """The constants keep the last interval: the same arguments give the same object, equal to a fresh
    computation; other arguments a new one."""
    from gsj_env import geometry as geo

    c = prob.consts
    J = prob.start()
    p1, p2 = tuple(J[prob.n - 1].tolist()), tuple(J[prob.n].tolist())
    s = prob.n - 2
    a = c.interval(s, p1, p2)
    assert c.interval(s, list(p1), list(p2)) is a and prob.interval(s, J) is a
    fresh = geo.section_interval(s, p1, p2, c.lengths[s], c.lengths[s + 1], c.max_bend[s + 1],
                                 c.lO_min.get(s, 0.0), c.lO_max.get(s, 0.0), c.lengths[0])
    assert (fresh.ok, fresh.theta_lo, fresh.theta_hi, fresh.psi_a, fresh.psi_b) == (a.ok, a.theta_lo, a.theta_hi, a.psi_a, a.psi_b)
    moved = (p1[0] + 1e-3, p1[1], p1[2])
    assert c.interval(s, moved, p2) is not a


def test_evaluate_verdicts(prob):
    """A configuration outside the joint box or into a wall is not a success, with the reason visible."""
    from gsj_core import forward
    chain = prob.chain
    beta = np.full(chain.n, np.deg2rad(24.0))
    gamma = np.full(chain.n, np.deg2rad(-24.0))   # inside the box, but the arm curls into the walls
    frames = forward(chain, beta, gamma)
    J = frames[:, :3, 3]
    ev = prob.evaluate(J)
    assert ev.within_limits and not ev.collision_free and not ev.success
    assert not ev.target_met                     # it is not this world's target
    beta[2] = np.deg2rad(30.0)
    J2 = forward(chain, beta, gamma)[:, :3, 3]
    ev2 = prob.evaluate(J2)
    assert not ev2.within_limits and ev2.limit_excess == pytest.approx(np.deg2rad(5.0), abs=1e-9)


def test_errors(prob):
    J = prob.start()
    for bad in ([np.nan, 0, 0], [0, 0], "x"):
        with pytest.raises(ValueError, match="action"):
            prob.place(3, J, bad)
    with pytest.raises(ValueError, match="section"):
        prob.place(4, J, [0, 0, 0])
    with pytest.raises(ValueError, match="section"):
        prob.place(True, J, [0, 0, 0])
    with pytest.raises(ValueError, match="J"):
        prob.place(2, J, [0, 0, 0])                 # O_3 not placed yet
    with pytest.raises(ValueError, match="J"):
        prob.place(3, J[:-1], [0, 0, 0])
    with pytest.raises(ValueError, match="actions"):
        prob.place_many(3, J, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="J"):
        prob.evaluate(J)                            # incomplete
    W_ = prob.world.witness.copy()
    W_[2] += 0.1
    with pytest.raises(ValueError, match="link lengths"):
        prob.evaluate(W_)
    with pytest.raises(ValueError, match="branch"):
        prob.place_distances(3, J, 1.95, 2.9, 0.5)
    with pytest.raises(ValueError, match="target"):
        prob.set_target(np.eye(3))
    with pytest.raises(ValueError, match="margin"):
        Problem(prob.world, sim=prob.sim, margin=0.1)
    with pytest.raises(ValueError, match="chain"):
        Problem(prob.world, chain="paper")


def test_shared_sim_problems_do_not_mix():
    """Two Problems in one Sim query their own worlds."""
    from gsj_env.sim import Sim
    chain = Chain.paper()
    sim = Sim(chain, margin=0.25)
    try:
        a = Problem(W.suite("heldout")[0], chain, sim=sim)
        b = Problem(W.suite("heldout-hard")[0], chain, sim=sim)
        ca = a.check(a.world.witness).clearance
        cb = b.check(b.world.witness).clearance
        assert np.allclose(a.check(a.world.witness).clearance, ca)
        assert np.allclose(cb.min(), min(b.world.difficulty["witness_clearance"], 0.25), atol=7.4e-4)
        assert a.query_count == 2 * chain.n and b.query_count == chain.n
    finally:
        sim.close()


def _consts_fields(c):
    return (c.lengths, c.twists_cs, c.beta_lo, c.beta_hi, c.gamma_lo, c.gamma_hi, c.max_bend, c.inscribed,
            c.lO_min, c.lO_max, c.reach, c.prefix_reach, c.sections, c.bounds.lower.tolist(), c.bounds.upper.tolist())


@settings(max_examples=15, deadline=None)
@given(n=st.integers(4, 7), length=st.floats(0.5, 1.5), twist=st.floats(-0.3, 0.3), limit=st.floats(0.2, 0.6))
def test_shared_constants_are_those_computed_afresh(n, length, twist, limit):
    """ChainConstants.shared: the numbers of ChainConstants(chain), one object for equal chains, another for
    a chain one length away."""
    from gsj_env.problem import ChainConstants

    chain = Chain.uniform(n, length=length, twist=twist, limit=limit)
    shared = ChainConstants.shared(chain)
    assert _consts_fields(shared) == _consts_fields(ChainConstants(chain))
    assert ChainConstants.shared(Chain.uniform(n, length=length, twist=twist, limit=limit)) is shared
    lengths = chain.lengths.copy()
    lengths[1] += 0.1
    other = Chain(n, lengths, chain.twists, chain.beta_lo, chain.beta_hi, chain.gamma_lo, chain.gamma_hi)
    assert ChainConstants.shared(other) is not shared
    assert _consts_fields(ChainConstants.shared(other)) == _consts_fields(ChainConstants(other))


def test_problems_share_their_chain_constants():
    """Problems built without constants take the shared ones; SHARED_CHAINS bounds how many are kept."""
    from gsj_env.chainconsts import SHARED_CHAINS
    from gsj_env.problem import ChainConstants

    worlds = W.suite("heldout")
    with Problem(worlds[0]) as a, Problem(worlds[1]) as b:
        assert a.consts is b.consts is ChainConstants.shared(a.chain)
    first = ChainConstants.shared(Chain.uniform(4, length=0.61))
    for k in range(SHARED_CHAINS):
        ChainConstants.shared(Chain.uniform(4, length=0.62 + 0.01 * k))
    assert ChainConstants.shared(Chain.uniform(4, length=0.61)) is not first      # dropped, computed again
    with pytest.raises(ValueError, match="chain: expected a gsj_core.Chain"):
        ChainConstants.shared("paper")
