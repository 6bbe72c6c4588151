"""Worlds for the user's arm (issue 11): every world carries its arm, Problem solves for it and refuses
another, the suites and training worlds of other arms keep the witness test and the disjoint seeds."""

import numpy as np
import pytest

from gsj_core import Chain, forward
from gsj_env import Problem
from gsj_env import worlds as W
from gsj_env.sim import Sim
from gsj_env.worlds.world import World

SNAKE8 = Chain.uniform(8)
TAPERED = Chain.uniform(10, length=np.linspace(1.0, 0.6, 10), limit=np.deg2rad(30.0), link_radius=0.12)
#: worlds checked per suite and arm (the paper's arm has all of every suite in test_worlds.py)
PER_SUITE = 8


def _witness_ok(prob, world):
    """The witness reaches the target, is within the joint box and collision-free, and the placement API
    reproduces it from its own actions."""
    ev = prob.evaluate(world.witness)
    assert ev.target_met and ev.within_limits and ev.collision_free, (world.name, ev)
    J = prob.start()
    for s in prob.sections:
        a, ok = prob.action_for(s, J, world.witness[s])
        assert ok, (world.name, s)
        pl = prob.place(s, J, a)
        assert np.abs(pl.joint - world.witness[s]).max() < 1e-8
        J = prob.with_joint(J, s, pl.joint)
    return ev


@pytest.mark.parametrize("chain", [SNAKE8, TAPERED], ids=["n8", "tapered10"])
@pytest.mark.parametrize("name", ["heldout", "heldout-hard", "validation"])
def test_every_suite_is_solvable_for_other_arms(name, chain):
    suite = W.suite(name, chain)
    assert len(suite) == W.SUITES[name][2]
    sim = Sim(chain, margin=0.25)
    try:
        for k in range(PER_SUITE):
            w = suite[k]
            assert w.chain is chain and w.witness.shape == (chain.n + 1, 3)
            prob = Problem(w, sim=sim)                 # the world's own arm
            assert prob.chain is chain
            ev = _witness_ok(prob, w)
            assert abs(ev.min_clearance - min(w.difficulty["witness_clearance"], 0.25)) < 7.4e-4
    finally:
        sim.close()


@pytest.mark.parametrize("name", ["heldout", "heldout-hard", "validation"])
def test_every_path_suite_is_solvable_for_another_arm(name):
    suite = W.path_suite(name, SNAKE8)
    for k in range(0, 4):
        w = suite[k]
        assert w.chain is SNAKE8
        with Problem(w) as prob:
            for T, J in zip(w.path, w.witness_path):
                prob.set_target(T)
                ev = prob.evaluate(J)
                assert ev.target_met and ev.within_limits and ev.collision_free, (w.name, ev)


def test_suites_for_another_arm_keep_the_seed_streams():
    """Same seed streams as the paper's arm (world_seed does not see the chain): the held-out, hard and
    validation targets of an arm are distinct from each other and from its training worlds."""
    held = {tuple(np.round(W.suite(s, SNAKE8)[k].target[:3, 3], 9)) for s in ("heldout", "heldout-hard")
            for k in range(6)}
    valid = {tuple(np.round(W.suite("validation", SNAKE8)[k].target[:3, 3], 9)) for k in range(6)}
    assert len(held) == 12 and len(valid) == 6 and not held & valid
    rng = np.random.default_rng(3)
    for _ in range(6):
        w = W.training_world(rng, chain=SNAKE8)
        assert w.split == "train" and w.chain is SNAKE8 and w.witness.shape == (9, 3)
        assert tuple(np.round(w.target[:3, 3], 9)) not in held | valid
        with Problem(w) as prob:
            _witness_ok(prob, w)
    # a world is a function of (family, split, index, chain): same index, another arm, another world
    assert not np.allclose(W.generate("train", 0, "heldout", SNAKE8).target,
                           W.generate("train", 0, "heldout").target)


def test_paper_suite_is_for_the_paper_arm_only():
    with pytest.raises(ValueError, match="n = 5"):
        W.suite("paper", SNAKE8)[0]


# ------------------------------------------------------------------------------------- user worlds
def _pipe(path, centres, radius):
    """A straight-ish tube (open ends) of ``radius`` around ``centres``: rings of 16 at each centre."""
    lines, faces = [], []
    P = np.asarray(centres, float)
    P = np.vstack([P[0] - 0.5 * (P[1] - P[0]), P, P[-1] + 0.5 * (P[-1] - P[-2])])
    for c in P:
        for j in range(16):
            a = 2 * np.pi * j / 16
            lines.append(f"v {c[0] + radius * np.cos(a):.9f} {c[1] + radius * np.sin(a):.9f} {c[2]:.9f}")
    for r in range(len(P) - 1):
        for j in range(16):
            a, b = r * 16 + j + 1, r * 16 + (j + 1) % 16 + 1
            faces.append(f"f {a} {b} {b + 16} {a + 16}")
    path.write_text("\n".join(lines + faces) + "\n")
    return path


def _straight(chain):
    """A nearly straight configuration along z: its joint centres and tip pose."""
    frames = forward(chain, np.zeros(chain.n), np.full(chain.n, 0.01))
    return frames[:, :3, 3], frames[-1]


def test_load_world_carries_the_arm(tmp_path):
    centres, tip = _straight(SNAKE8)
    pipe = _pipe(tmp_path / "pipe8.obj", centres, 0.5)
    w = W.load_world(pipe, tip, SNAKE8)
    assert w.chain is SNAKE8
    with Problem(w) as prob:                        # no chain passed a second time
        assert prob.chain is SNAKE8 and prob.n == 8
        J = centres.copy()
        J[0] = 0.0
        ev = prob.evaluate(J)
        assert ev.target_met and ev.within_limits and ev.collision_free
    with pytest.raises(ValueError, match="another arm"):
        Problem(w, Chain.paper())
    with pytest.raises(ValueError, match="another arm"):
        Problem(w, Chain.uniform(8, length=1.0, link_radius=0.15))   # same n, another arm
    assert Problem(w, Chain.uniform(8)).chain.same_as(SNAKE8)         # an equal arm is that arm
    # the target of the 8-joint arm is out of reach of the paper's 5-joint arm
    with pytest.raises(ValueError, match="out of reach"):
        W.load_world(pipe, tip)


def test_load_world_default_is_the_paper_arm(tmp_path):
    centres, tip = _straight(Chain.paper())
    w = W.load_world(_pipe(tmp_path / "pipe5.obj", centres, 0.5), tip)
    assert isinstance(w.chain, Chain) and w.chain.same_as(Chain.paper())
    assert w.with_target(tip).chain is w.chain


def test_problem_of_a_world_without_chain_is_the_paper_arm():
    w = W.suite("heldout")[0]
    from dataclasses import replace
    bare = replace(w, chain=None)
    with Problem(bare) as prob:
        assert prob.chain.same_as(Chain.paper())
    with pytest.raises(ValueError, match="n = 5"):            # the witness still tells its n
        Problem(bare, SNAKE8)
    assert isinstance(World(name="x", target=np.eye(4)).chain, type(None))
