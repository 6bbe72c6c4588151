"""gsj_env.worlds.witness_clearance: the compiled witness test against the golden-section search it
replaces (boxgeom.capsule_clearance, the numpy reference), its error bound, the band that leaves every
decision to the golden-section values, and the worlds it builds (the same as before, box for box)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain
from gsj_env.worlds import boxgeom, generate, tunnel
from gsj_env.worlds.witness_clearance import BAND, clearances_against, links_clearance


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_links_clearance_is_the_golden_search_within_its_error(seed, random_boxes):
    rng = np.random.default_rng(seed)
    boxes = random_boxes(rng, int(rng.integers(1, 12)))
    joints = np.cumsum(rng.uniform(-0.8, 0.8, (int(rng.integers(2, 7)), 3)), axis=0)
    radius = float(rng.uniform(0.0, 0.2))
    fast = links_clearance(joints, boxes, radius)
    ref = boxgeom.capsule_clearance(joints, boxes, radius)
    assert fast.shape == ref.shape
    assert np.array_equal(np.isinf(fast), np.isinf(ref))          # the same boxes measured (or none)
    fin = np.isfinite(ref)
    # the golden-section search finds a point of the segment: never below the exact distance
    assert np.all(ref[fin] >= fast[fin] - 1e-12)
    assert np.all(ref[fin] - fast[fin] < 1e-7) and 1e-7 < BAND


def test_penetrating_link_gets_the_golden_value():
    box = np.array([[0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    joints = np.array([[-1.0, 0.1, 0.0], [1.0, 0.1, 0.0], [1.0, 2.0, 0.0]])   # through the box, then beside it
    fast = links_clearance(joints, box, 0.1)
    ref = boxgeom.capsule_clearance(joints, box, 0.1)
    assert fast[0] == ref[0] == pytest.approx(-0.4 - 0.1, abs=1e-9)   # the deepest point: 0.4 inside
    assert fast[1] == pytest.approx(0.5 - 0.1, abs=1e-15)


def test_analytic_distance_to_an_axis_aligned_box():
    box = np.array([[0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    # a link parallel to the x face at distance 0.3, and one crossing the corner region diagonally
    joints = np.array([[0.8, -1.0, 0.0], [0.8, 1.0, 0.0], [0.8 + 0.3, 1.0 + 0.3, 0.2]])
    got = links_clearance(joints, box, 0.05)
    assert got[0] == pytest.approx(0.3 - 0.05, abs=1e-15)
    corner = np.linalg.norm(np.maximum(np.abs(joints[1]) - 0.5, 0.0))   # the nearest point is its start
    assert got[1] == pytest.approx(corner - 0.05, abs=1e-15)


def test_band_leaves_the_decision_to_the_golden_search(random_boxes):
    rng = np.random.default_rng(3)
    boxes = random_boxes(rng, 6)
    configs = [np.cumsum(rng.uniform(-0.8, 0.8, (5, 3)), axis=0) for _ in range(3)]
    exact = clearances_against(configs, boxes, 0.1, threshold=-10.0)
    smallest = min(float(c.min()) for c in exact)
    near = clearances_against(configs, boxes, 0.1, threshold=smallest + 0.5 * BAND)
    golden = [boxgeom.capsule_clearance(q, boxes, 0.1) for q in configs]
    for a, b in zip(near, golden):
        assert np.array_equal(a, b)
    for a, b in zip(exact, [links_clearance(q, boxes, 0.1) for q in configs]):
        assert np.array_equal(a, b)


def test_bad_shapes_are_named():
    with pytest.raises(ValueError, match="joints"):
        links_clearance(np.zeros((1, 3)), np.zeros((1, 10)), 0.1)
    with pytest.raises(ValueError, match="boxes"):
        links_clearance(np.zeros((3, 3)), np.zeros((1, 9)), 0.1)
    assert np.all(np.isinf(links_clearance(np.zeros((3, 3)) + [[0, 0, 0], [0, 0, 1], [0, 0, 2]], np.zeros((0, 10)), 0.1)))


@pytest.mark.parametrize("arm", [None, "examples/arms/snake8.json"])
def test_worlds_are_those_the_golden_search_built(monkeypatch, arm):
    """The same boxes, witness and target as with the numpy golden-section search deciding every attempt."""
    chain = Chain.from_file(arm) if arm else None
    keys = [(fam, split, i) for fam in ("train", "hard") for split in ("train", "heldout") for i in range(4)]
    fast = {k: generate(k[0], k[2], k[1], chain=chain) for k in keys}
    monkeypatch.setattr(tunnel, "clearances_against",
                        lambda configs, boxes, r, thr: [boxgeom.capsule_clearance(q, boxes, r) for q in configs])
    for k in keys:
        ref = generate(k[0], k[2], k[1], chain=chain)
        w = fast[k]
        assert np.array_equal(w.boxes, ref.boxes) and np.array_equal(w.witness, ref.witness)
        assert np.array_equal(w.target, ref.target)
        assert w.difficulty["witness_clearance"] == pytest.approx(ref.difficulty["witness_clearance"], abs=1e-7)
