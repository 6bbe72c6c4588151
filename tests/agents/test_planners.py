"""Planners: the registry, seeded determinism, independent verification of greedy/grid answers (gsj_core
solve of the returned distances, gsj_env check), the oracle on every witness world of a small suite, the
paper's grid on the paper's own world, budgets, dead ends."""

from __future__ import annotations

import json
import sys
import types
from types import SimpleNamespace

import numpy as np
import pytest

from gsj_core import Chain, angles_from_joints, solve

from agents.errors import UserError
from agents.planners import REGISTRY, ModelMismatch, Option, Planner, Proposal, available, make_planner, parse_spec
from agents.planners.base import Walk, make_rng
from agents.planners.grid import grid_points

gsj_env = pytest.importorskip("gsj_env")
from gsj_env import Problem, worlds  # noqa: E402

STOCHASTIC = ["random:budget=20", "greedy", "oracle:budget=3000"]


@pytest.fixture(scope="module")
def small_suite():
    """Three held-out worlds and two hard ones: each has a witness (solvable by construction)."""
    return worlds.suite("heldout")[:3] + worlds.suite("heldout-hard")[:2]


@pytest.fixture(scope="module")
def paper_world():
    return worlds.paper_world()


def _chain(world):
    return world.chain if world.chain is not None else Chain.paper()


# ------------------------------------------------------------------------------------------ registry
def test_registry_names():
    assert {"random", "greedy", "grid", "oracle", "policy", "policy-search"} <= set(available())
    assert REGISTRY["policy"].module == "agents.planners.policy"
    assert REGISTRY["policy-search"].module == "agents.planners.policy_search"


def test_parse_spec():
    assert parse_spec("grid:step=0.02:budget=500") == ("grid", {"step": 0.02, "budget": 500})
    assert parse_spec("greedy:prefer-limits=false") == ("greedy", {"prefer_limits": False})
    with pytest.raises(UserError, match="key=value"):
        parse_spec("grid:0.02")


@pytest.mark.parametrize("spec,word", [("astar", "unknown method"), ("greedy:k=0", "k"), ("greedy:k=2.5", "k"),
                                       ("grid:step=-1", "step"), ("oracle:depth=3", "unknown option"),
                                       ("random:budget=x", "budget"), ("", "method")])
def test_bad_specs(spec, word):
    with pytest.raises(UserError, match=word):
        make_planner(spec)


def test_classical_methods_take_no_model():
    with pytest.raises(UserError, match="no model"):
        make_planner("greedy", model="m.zip")


def test_missing_learned_module(monkeypatch):
    from agents.planners import Entry

    monkeypatch.setitem(REGISTRY, "policy", Entry("agents.planners._no_such_module", learned=True))
    with pytest.raises(UserError, match="not installed"):
        make_planner("policy")


def test_learned_module_contract(monkeypatch, tmp_path):
    """A learned module only defines make(model=None, ...): missing model -> UserError, mismatch -> UserError,
    and check_problem's ModelMismatch is raised by solve (the CLI turns it into one line)."""
    from agents.planners import Entry

    class Fake(Planner):
        name = "fake"
        stochastic = False

        def __init__(self, n):
            self.n = n

        def check_problem(self, problem):
            if problem.chain.n != self.n:
                raise ModelMismatch(f"trained for n = {self.n}, the problem has n = {problem.chain.n}")

        def propose(self, problem, rng):
            return Proposal(None, reason="fake")

    def make(model=None):
        if model is None or not (tmp_path / model).exists():
            raise FileNotFoundError(2, "No such file", str(model))
        n = json.loads((tmp_path / model).read_text())["n"]
        if n < 3:
            raise ModelMismatch("n < 3")
        return Fake(n)

    mod = types.ModuleType("agents.planners._fake_policy")
    mod.make = make
    mod.OPTIONS = {"model": Option("path", none_ok=True)}
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    monkeypatch.setitem(REGISTRY, "policy", Entry(mod.__name__, learned=True))
    with pytest.raises(UserError, match="model file not found"):
        make_planner("policy", model="missing.json")
    (tmp_path / "bad.json").write_text('{"n": 2}')
    with pytest.raises(UserError, match="does not match"):
        make_planner("policy", model="bad.json")
    (tmp_path / "n7.json").write_text('{"n": 7}')
    planner = make_planner("policy:model=n7.json")
    assert planner.name == "policy"
    with Problem(worlds.paper_world()) as prob, pytest.raises(ModelMismatch, match="n = 7"):
        planner.plan(prob)


def test_seed_required():
    with pytest.raises(ValueError, match="seed"):
        make_rng(None)
    assert isinstance(make_rng(3), np.random.Generator)


def test_grid_points():
    assert np.allclose(grid_points(1.0, 1.05, 0.01), [1.0, 1.01, 1.02, 1.03, 1.04, 1.05])
    assert grid_points(1.0, 0.9, 0.01).size == 0
    assert grid_points(1.0, 1.0, 0.01).size == 1


# ------------------------------------------------------------------------------------------ determinism
@pytest.mark.parametrize("spec", STOCHASTIC)
def test_same_seed_same_answer(small_suite, spec):
    world = small_suite[3]
    planner = make_planner(spec)
    with Problem(world) as prob:
        a = planner.plan(prob, seed=11)
        b = planner.plan(prob, seed=11)
        c = planner.plan(prob, seed=np.random.default_rng(11))
    for other in (b, c):
        assert other.success == a.success and other.queries == a.queries and other.reason == a.reason
        if a.joints is None:
            assert other.joints is None
        else:
            assert np.array_equal(other.joints, a.joints)


def test_random_depends_on_seed(small_suite):
    planner = make_planner("random:budget=1")
    with Problem(small_suite[0]) as prob:
        joints = [planner.plan(prob, seed=s).joints for s in range(4)]
    done = [j for j in joints if j is not None]
    assert len(done) >= 2 and any(not np.allclose(done[0], j) for j in done[1:])


def test_grid_ignores_seed(small_suite):
    planner = make_planner("grid:step=0.02")
    with Problem(small_suite[1]) as prob:
        a, b = planner.plan(prob, seed=0), planner.plan(prob, seed=99)
    assert a.success == b.success and a.queries == b.queries
    if a.joints is not None:
        assert np.array_equal(a.joints, b.joints)


# ------------------------------------------------------------------------------------------ verification
def _verify_independently(world, result):
    """gsj_core.solve of the returned distances/branches reproduces the joints and angles; gsj_env's
    check confirms the clearance; the joint box holds."""
    chain = _chain(world)
    sol = solve(chain, world.target, result.distances, result.branches)
    assert bool(sol.feasible)
    assert np.allclose(sol.joints, result.joints, atol=1e-6)
    assert np.allclose(sol.beta, result.beta, atol=1e-6) and np.allclose(sol.gamma, result.gamma, atol=1e-6)
    assert bool(sol.within_limits) == result.within_limits
    assert float(sol.position_error) < 1e-6 and float(sol.approach_error) < 1e-6
    beta, gamma = angles_from_joints(chain, result.joints)
    assert bool(chain.within_limits(beta, gamma)) == result.within_limits
    with Problem(world) as prob:
        chk = prob.check(result.joints)
    assert np.allclose(chk.clearance, result.clearance, atol=1e-9)
    assert chk.collides == (not result.collision_free)
    assert chk.min_clearance == pytest.approx(result.min_clearance, abs=1e-9)


@pytest.mark.parametrize("spec", ["greedy:k=32", "grid:step=0.01", "random:budget=50"])
def test_results_verified_independently(small_suite, spec):
    planner = make_planner(spec)
    solved = 0
    for t, world in enumerate(small_suite):
        with Problem(world) as prob:
            res = planner.plan(prob, seed=t)
        assert res.solve_ms > 0 and res.queries >= 0
        if res.success:
            solved += 1
            assert res.collision_free and res.within_limits and res.target_met and res.min_clearance > 0
            assert res.reason == ""
        else:
            assert res.reason
        if res.complete:
            _verify_independently(world, res)
        else:
            assert res.joints is None and res.dead_end and res.beta.size == 0
    if spec.startswith(("greedy", "grid")):
        assert solved >= 1


def test_oracle_solves_every_witness_world(small_suite):
    planner = make_planner("oracle")
    for t, world in enumerate(small_suite):
        assert world.witness is not None
        with Problem(world) as prob:
            res = planner.plan(prob, seed=t)
        assert res.success, (world.name, res.reason)
        _verify_independently(world, res)


def test_grid_on_the_paper_world(paper_world):
    """The paper's own case (Section 4.1 pose in the 0.55 cylinder): Figure 7's grid finds a solution, and
    its distances lie on the Eq. (14) grid anchored at the Eq. (11) lower bounds."""
    from gsj_core import distance_bounds

    step = 0.01
    with Problem(paper_world) as prob:
        res = make_planner(f"grid:step={step}").plan(prob, seed=0)
    assert res.success, res.reason
    b = distance_bounds(_chain(paper_world))
    k = (res.distances - b.lower) / step
    assert np.allclose(k, np.round(k), atol=1e-6)
    _verify_independently(paper_world, res)


def test_oracle_budget_is_respected(small_suite):
    world = small_suite[-1]
    planner = make_planner("oracle:budget=100:k=8")
    with Problem(world) as prob:
        res = planner.plan(prob, seed=0)
    assert res.queries <= 100                  # the budget holds inside a node too


def test_grid_budget_is_respected(small_suite):
    planner = make_planner("grid:step=0.002:budget=300")
    with Problem(small_suite[-1]) as prob:
        res = planner.plan(prob, seed=0)
    assert res.success or "budget" in res.reason or res.reason
    assert res.queries <= 300


def test_result_json(small_suite):
    with Problem(small_suite[0]) as prob:
        res = make_planner("greedy").plan(prob, seed=0)
    d = res.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)["method"] == "greedy"
    if res.success:
        assert len(d["beta"]) == prob.chain.n and len(d["joints"]) == prob.chain.n + 1


# ------------------------------------------------------------------------------------------ dead ends (stub)
class _DeadProblem:
    """A Problem whose first section has no admissible placement (pybullet-free stub)."""

    def __init__(self):
        self.chain = Chain.paper()
        self.n = 5
        self.sections = (3, 2, 1)
        self.query_count = 0
        self.ray_count = 0

    def start(self):
        J = np.full((6, 3), np.nan)
        J[0] = 0
        J[4], J[5] = [0, 0, 4.0], [0, 0, 5.0]
        return J

    def link_clearance(self, a, b):
        self.query_count += 1
        return 1.0

    def place(self, section, J, action):
        return SimpleNamespace(ok=False, joint=np.full(3, np.nan))

    def place_many(self, section, J, actions):
        k = len(actions)
        return SimpleNamespace(ok=np.zeros(k, bool), joints=np.full((k, 3), np.nan))

    def place_distances(self, section, J, l_v, l_O, branch):
        k = np.size(l_v)
        return SimpleNamespace(ok=np.zeros(k, bool), joints=np.full((k, 3), np.nan))


@pytest.mark.parametrize("spec", ["random:budget=3", "greedy", "oracle:budget=50"])
def test_dead_end(spec):
    res = make_planner(spec).plan(_DeadProblem(), seed=0)
    assert not res.success and not res.complete and res.dead_end and res.joints is None
    assert res.reason and res.queries <= 1            # at most the check of link n (fixed by the target)
    d = res.to_dict()
    assert d["beta"] == [] and d["gamma"] == [] and d["min_clearance"] is None


def test_walk_segments():
    J = np.zeros((6, 3))
    J[2] = [0, 0, 2.0]
    cand = np.array([[0, 0, 1.0], [0.1, 0, 1.0]])
    segs = Walk.fixed_links(None, 1, cand, J)
    assert len(segs) == 2 and np.allclose(segs[0][1], J[2]) and np.allclose(segs[1][0], 0)


def test_reason_names_every_link_within_the_collision_tolerance(small_suite, monkeypatch):
    """A link at clearance 0 < c <= COLLISION_TOL collides (gsj_env.sim): the reason must name it
    (it once listed only links at c <= 0, printing "collides (link ; ...)")."""
    import dataclasses

    from gsj_env.sim import COLLISION_TOL

    class Witness(Planner):
        name = "witness"
        stochastic = False

        def propose(self, problem, rng):
            return Proposal(np.asarray(problem.world.witness, float))

    world = small_suite[0]
    with Problem(world) as prob:
        real = prob.evaluate

        def grazing(J):
            ev = real(J)
            cl = np.array(ev.clearance, float)
            cl[1] = COLLISION_TOL / 2
            return dataclasses.replace(ev, clearance=cl, min_clearance=float(cl.min()), collision_free=False,
                                       success=False)

        monkeypatch.setattr(prob, "evaluate", grazing)
        res = Witness().plan(prob, seed=0)
    assert not res.success
    assert "collides (link 2;" in res.reason, res.reason


@pytest.mark.parametrize("spec", ["grid", "oracle", "policy-search"])
def test_searches_never_settle_on_a_graze(small_suite, monkeypatch, spec):
    """The verification counts a clearance <= COLLISION_TOL as a collision, so a search must not keep a
    link there: with every queried link reported at COLLISION_TOL / 2, no search may return an arm (it
    once did: 7 of the grid's 8 failures on heldout-hard were such grazes, rejected after the fact)."""
    from gsj_env.sim import COLLISION_TOL

    from agents.planners.base import clearance_floor

    assert clearance_floor(0.0) == COLLISION_TOL and clearance_floor(0.05) == 0.05
    if spec == "policy-search":
        pytest.importorskip("stable_baselines3")
    planner = make_planner(spec, **({"budget": 300} if spec != "policy-search" else {}))
    with Problem(small_suite[0]) as prob:
        # the policy's compiled walk (gsj_env.box_walk) queries the boxes' kernels itself, not the Problem
        # methods patched below: without it the planner asks them (tests/env/test_box_walk.py checks the
        # walk's collision test against the clearances)
        monkeypatch.setattr(prob.sim, "box_walls", lambda slot: None)
        assert planner.plan(prob, seed=0).success           # the world is solvable as it is
        asked = []

        def grazing(A, B, bound=None):
            asked.append(len(np.atleast_2d(A)))
            return np.full(asked[-1], COLLISION_TOL / 2)

        def grazing_verdict(A, B):                # the collision test of the same grazes
            return grazing(A, B) <= COLLISION_TOL

        monkeypatch.setattr(prob, "links_clearance", grazing)
        monkeypatch.setattr(prob, "links_collide", grazing_verdict)
        res = planner.plan(prob, seed=0)
    assert not res.success and sum(asked) > 0, res.reason



# ------------------------------------------------------------------------- the joint box before queries
def _record_last_section_queries(monkeypatch):
    """Every candidate of section 1 that gets a query (clearance or collision test), with its arm."""
    asked = []
    clearance, collides = Walk.candidate_clearance, Walk.candidate_collides

    def record(fn):
        def wrapped(problem, section, joints_batch, J, *args, **kw):
            if section == 1:
                asked.append(Walk.complete_many(problem, J, np.asarray(joints_batch, float)))
            return fn(problem, section, joints_batch, J, *args, **kw)
        return staticmethod(wrapped)

    monkeypatch.setattr(Walk, "candidate_clearance", record(clearance))
    monkeypatch.setattr(Walk, "candidate_collides", record(collides))
    return asked


@pytest.mark.parametrize("spec", ["oracle:budget=3000", "grid:budget=3000", "greedy", "policy-search",
                                  "policy-search:strategy=dfs"])
def test_no_query_for_an_arm_outside_the_joint_box(small_suite, monkeypatch, spec):
    """The last section's candidates are checked against the joint box first (no query): no search queries
    a complete arm outside it (greedy: unless none of its candidates is inside), and every answer
    verifies."""
    if spec.startswith("policy"):
        pytest.importorskip("stable_baselines3")
    planner = make_planner(spec)
    asked = _record_last_section_queries(monkeypatch)
    outside = 0
    for world in small_suite:
        with Problem(world) as prob:
            res = planner.plan(prob, seed=3)
            if spec != "greedy":
                assert res.success, (spec, res.reason)
            if res.success:
                _verify_independently(world, res)
            for arms in asked:
                inside = Walk.within_limits_many(prob, arms)
                allowed = ~inside.any() if spec == "greedy" else False
                assert inside.all() or allowed, f"{spec}: {int((~inside).sum())} of {len(arms)} queried arms outside the box"
                outside += int((~inside).sum())
        asked.clear()


def _query_everything(self, section, J, cand):
    """The last section as it was before the box came first: every candidate queried, then the box."""
    from agents.planners.base import clearance_floor

    cand = self.within_budget(section, cand)
    if cand.shape[0] == 0:
        return None
    self.candidates += cand.shape[0]
    clear = Walk.candidate_clearance(self.problem, section, cand, J)
    full = Walk.complete_many(self.problem, J, cand)
    within = Walk.within_limits_many(self.problem, full)
    good = within & (clear > clearance_floor(self.p.min_clearance))
    if good.any():
        return full[int(np.argmax(np.where(good, clear, -np.inf)))]
    return None


@pytest.mark.parametrize("spec", ["oracle", "grid:budget=20000"])
def test_box_first_gives_the_same_answer_for_fewer_queries(small_suite, monkeypatch, spec):
    """Against a reference that queries every candidate of the last section before the box: the same arm
    on every world (the tree below the last section is walked in the same order with the same samples),
    never more queries, and fewer wherever a candidate was outside the box."""
    from agents.planners.depth_first import DepthFirst

    planner = make_planner(spec)
    ours, saved = [], 0
    for world in small_suite:
        with Problem(world) as prob:
            ours.append(planner.plan(prob, seed=5))
    monkeypatch.setattr(DepthFirst, "last_section", _query_everything)
    for world, mine in zip(small_suite, ours):
        with Problem(world) as prob:
            ref = planner.plan(prob, seed=5)
        assert mine.success and ref.success, (mine.reason, ref.reason)
        assert np.array_equal(mine.joints, ref.joints)
        assert mine.queries <= ref.queries
        saved += ref.queries - mine.queries
        assert (mine.queries < ref.queries) == (mine.info["out_of_box"] > 0)
    assert saved > 0


@pytest.mark.parametrize("section", [3, 1])
def test_candidates_of_several_partial_arms_in_one_batch(section):
    """Walk.candidate_clearance / candidate_collides / complete_many with one partial arm per candidate
    ((K, n+1, 3)) give, row by row, what they give for each partial arm's candidates alone, with as many
    queries (the beam of policy-search batches its partial arms so)."""
    world = worlds.suite("heldout-hard")[2]
    rng = np.random.default_rng(section)
    with Problem(world) as prob:
        arms, cands = [], []
        for k in range(3):
            J = world.witness.copy()
            J[1:section + 1] = np.nan
            J[section + 1:-2] += 0.02 * k                  # three partial arms, shifted (not valid arms: a test)
            arms.append(J)
            cands.append(world.witness[section] + 0.05 * rng.normal(size=(4, 3)))
        want = np.concatenate([Walk.candidate_clearance(prob, section, c, J, bound=0.1) for c, J in zip(cands, arms)])
        q = prob.query_count
        Jc = np.repeat(np.stack(arms), 4, axis=0)
        C = np.concatenate(cands)
        got = Walk.candidate_clearance(prob, section, C, Jc, bound=0.1)
        assert np.array_equal(got, want) and prob.query_count - q == len(C) * (2 if section == 1 else 1)
        assert np.array_equal(Walk.candidate_collides(prob, section, C, Jc), want <= 0.001)
        full = Walk.complete_many(prob, Jc, C)
        assert np.array_equal(full[:, 1], C) and np.array_equal(full[:, 2:], Jc[:, 2:], equal_nan=True) and full is not Jc
        assert len(np.unique(want)) > 4                      # not all capped: the numbers are compared
