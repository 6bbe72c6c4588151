"""Worlds: every suite solvable by its witness, reproducible, held-out seeds disjoint from training, user
worlds and their errors."""

import numpy as np
import pytest

from gsj_core import Chain, forward
from gsj_env import Problem
from gsj_env import worlds as W
from gsj_env.worlds.boxgeom import capsule_clearance


def _witness_ok(prob, world):
    """The witness reaches the target, is within the joint box and collision-free (pybullet), and the
    placement API reproduces it from its own actions."""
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


@pytest.mark.parametrize("name", ["heldout", "heldout-hard", "paper", "validation"])
def test_every_suite_world_is_solvable(name):
    suite = W.suite(name)
    assert len(suite) == {"heldout": 200, "heldout-hard": 200, "paper": 1, "validation": 200}[name]
    from gsj_env.sim import Sim
    chain = Chain.paper()
    sim = Sim(chain, margin=0.25)
    clear = []
    try:
        for k in range(len(suite)):
            w = suite[k]
            if k % 50 == 0:
                sim.clear()
            prob = Problem(w, chain, sim=sim)
            ev = _witness_ok(prob, w)
            clear.append(ev.min_clearance)
            assert abs(ev.min_clearance - min(w.difficulty["witness_clearance"], 0.25)) < 7.4e-4
    finally:
        sim.close()
    if name == "heldout-hard":       # the harder family: clearance down to ~0.03 beyond the envelope
        assert min(clear) < 0.035 and np.median(clear) < 0.05
    if name in ("heldout", "validation"):
        assert np.median(clear) > 0.05


@pytest.mark.parametrize("name", ["heldout", "heldout-hard", "paper", "validation", "validation-hard"])
def test_every_path_suite_waypoint_is_solvable(name):
    suite = W.path_suite(name)
    assert len(suite) >= (4 if name == "paper" else 50)
    chain = Chain.paper()
    for k in range(0, len(suite), max(1, len(suite) // 10)):
        w = suite[k]
        assert w.path is not None and len(w.path) == len(w.witness_path) >= 6
        with Problem(w, chain) as prob:
            for T, J in zip(w.path, w.witness_path):
                prob.set_target(T)
                ev = prob.evaluate(J)
                assert ev.success, (w.name, ev)
        steps = np.abs(np.diff(w.witness_path, axis=0)).max()
        assert steps < 0.2                   # a continuous witness path


def test_validation_hard_is_hard_and_not_heldout_hard():
    """The path suite settings are chosen on: family "hard" (its tunnels as narrow as heldout-hard's), and
    none of its worlds is a heldout-hard world."""
    val, test = W.path_suite("validation-hard"), W.path_suite("heldout-hard")
    assert len(val) == len(test) == 50
    assert W.PATH_SUITES["validation-hard"][0] == W.PATH_SUITES["heldout-hard"][0] == "hard"
    targets = [val[k].target for k in range(0, 50, 5)]
    assert all(not np.allclose(t, test[k].target) for t in targets for k in range(0, 50, 5))
    assert np.median([val[k].difficulty["design_clearance"] for k in range(0, 50, 5)]) < 0.05


def test_worlds_are_reproducible_and_distinct():
    a = W.generate("train", 7, "heldout")
    b = W.generate("train", 7, "heldout")
    assert np.array_equal(a.boxes, b.boxes) and np.array_equal(a.target, b.target)
    c = W.generate("train", 8, "heldout")
    assert not np.allclose(a.target, c.target)


def test_training_never_draws_a_heldout_world():
    """Training worlds come from split 'train', whose seed stream (SeedSequence entropy) differs from
    every suite's; no training target equals a held-out one, for any index range."""
    held = {tuple(np.round(W.suite("heldout")[k].target[:3, 3], 9)) for k in range(15)}
    held |= {tuple(np.round(W.suite("heldout-hard")[k].target[:3, 3], 9)) for k in range(15)}
    valid = {tuple(np.round(W.suite("validation")[k].target[:3, 3], 9)) for k in range(15)}
    assert not valid & held                  # model selection never sees a test world either
    held |= valid
    rng = np.random.default_rng(0)
    for k in list(range(15)) + [int(x) for x in rng.integers(0, W.TRAIN_INDEX_RANGE, 5)]:
        for fam in ("train", "hard"):
            w = W.generate(fam, k, "train")
            assert w.split == "train"
            assert tuple(np.round(w.target[:3, 3], 9)) not in held
    seeds = {tuple(W.world_seed(f, s, k).entropy) for f in ("train", "hard")
             for s in ("heldout", "heldout-hard", "validation") for k in range(3)}
    assert len(seeds) == 2 * 3 * 3
    assert not seeds & {tuple(W.world_seed(f, "train", k).entropy) for f in ("train", "hard") for k in range(3)}
    with pytest.raises(ValueError, match="split"):
        W.world_seed("train", "valid", 0)


def test_training_world_split():
    w = W.training_world(np.random.default_rng(1))
    assert w.split == "train" and w.family == "train"


def test_paper_world_placement():
    """The 0.55 cylinder on the axis O_0 -> p_5 extended 0.5 at both ends (gsj_core.paper.narrow_space);
    the witness is the paper's distances."""
    from gsj_core import paper as gp
    w = W.suite("paper")[0]
    assert np.allclose(w.target, gp.tip_pose())
    assert np.allclose(w.witness_distances, gp.DISTANCES)
    ns = gp.narrow_space()
    assert np.allclose(w.centreline, [ns["start"], ns["end"]])
    # rays from the axis reach the walls between the inscribed radius and the true radius 0.55
    from gsj_env.sim import Sim
    t = (ns["end"] - ns["start"]) / np.linalg.norm(ns["end"] - ns["start"])
    u = np.cross(t, [1.0, 0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(t, u)
    sim = Sim(Chain.paper())
    try:
        sim.load(w)
        origins, ends = [], []
        for s in np.linspace(0.2, 4.6, 7):
            for a in np.linspace(0, 2 * np.pi, 48, endpoint=False):
                o = ns["start"] + s * t
                origins.append(tuple(o))
                ends.append(tuple(o + (np.cos(a) * u + np.sin(a) * v)))
        hits = np.array(sim.rays(origins, ends))
    finally:
        sim.close()
    assert hits.min() >= 0.55 * np.cos(np.pi / 24) - 1e-9 and hits.max() <= 0.55 + 1e-9
    assert w.difficulty["witness_clearance"] > 0.08


def test_difficulty_keys():
    w = W.generate("hard", 0, "heldout-hard")
    for k in ("witness_clearance", "design_clearance", "max_angle_deg", "total_bend_deg", "n_obstacles",
              "length", "min_radius", "n_boxes"):
        assert k in w.difficulty
    assert w.difficulty["witness_clearance"] == pytest.approx(
        capsule_clearance(w.witness, w.boxes, 0.2).min())
    assert w.difficulty["max_angle_deg"] <= 25.0 + 1e-9


def test_other_chains():
    for chain in (Chain.uniform(3), Chain.uniform(7, length=0.7)):
        w = W.generate("train", 2, "heldout", chain)
        assert w.witness.shape == (chain.n + 1, 3)
        with Problem(w, chain) as prob:
            _witness_ok(prob, w)
        with pytest.raises(ValueError, match="chain"):
            Problem(w, Chain.paper())


# ------------------------------------------------------------------------------------- user worlds
def _pipe_obj(path, radius=0.55, sides=16, z0=-0.5, z1=5.5, cap=True):
    lines = []
    for z in (z0, z1):
        for j in range(sides):
            a = 2 * np.pi * j / sides
            lines.append(f"v {radius * np.cos(a):.9f} {radius * np.sin(a):.9f} {z}")
    faces = []
    for j in range(sides):
        a, b = j + 1, (j + 1) % sides + 1
        faces.append(f"f {a} {b} {b + sides} {a + sides}")       # quads, fanned by the reader
    if cap:
        faces.append("f " + " ".join(str(j + 1) for j in range(sides)))
        faces.append("f " + " ".join(str(j + 1 + sides) for j in range(sides)))
    path.write_text("# a pipe\n" + "\n".join(lines + faces) + "\n")
    return path


STRAIGHT = np.full(5, 0.01)


def _straight_target(chain, z=None):
    return forward(chain, np.zeros(chain.n), STRAIGHT)[-1]


def test_user_obj_world(tmp_path):
    chain = Chain.paper()
    T = _straight_target(chain)
    w = W.load_world(_pipe_obj(tmp_path / "pipe.obj"), T, chain)
    assert w.meshes and w.name == "user:pipe.obj"
    with Problem(w, chain) as prob:
        J = prob.start()
        assert prob.tip_clearance > 0.1
        # the witness of the straight target is within the pipe: clearance = 0.55 cos(pi/16) - offset - 0.2
        joints = forward(chain, np.zeros(5), STRAIGHT)[:, :3, 3]
        chk = prob.check(joints)
        apothem = 0.55 * np.cos(np.pi / 16)
        off = np.linalg.norm(joints[:, :2], axis=1)
        assert np.all(chk.clearance <= apothem - np.minimum(off[:-1], off[1:]) - 0.2 + 1e-6)
        assert chk.clearance.min() > 0
        assert J.shape == (6, 3)
    V, F = w.triangles()
    assert len(F) == 16 * 2 + 2 * 14


def test_user_urdf_world(tmp_path):
    chain = Chain.paper()
    T = _straight_target(chain)
    urdf = tmp_path / "walls.urdf"
    urdf.write_text("""<?xml version="1.0"?>
<robot name="walls"><link name="base">
<collision><origin xyz="0.6 0 2.5"/><geometry><box size="0.2 2 6"/></geometry></collision>
<collision><origin xyz="-0.6 0 2.5"/><geometry><box size="0.2 2 6"/></geometry></collision>
</link></robot>""")
    w = W.load_world(urdf, T, chain)
    with Problem(w, chain, margin=0.5) as prob:
        joints = forward(chain, np.zeros(5), STRAIGHT)[:, :3, 3]
        chk = prob.check(joints)
        # two slabs at x = +-0.5 (inner faces): clearance = 0.5 - |x| - 0.2 for links with x ~ 0
        xmax = np.maximum(np.abs(joints[:-1, 0]), np.abs(joints[1:, 0]))
        assert np.allclose(chk.clearance, 0.5 - xmax - 0.2, atol=7.4e-4)


def test_user_world_errors(tmp_path):
    chain = Chain.paper()
    T = _straight_target(chain)
    with pytest.raises(FileNotFoundError):
        W.load_world(tmp_path / "missing.obj", T, chain)
    (tmp_path / "empty.obj").write_text("# nothing\n")
    with pytest.raises(ValueError, match="no faces"):
        W.load_world(tmp_path / "empty.obj", T, chain)
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 zero\n")
    with pytest.raises(ValueError, match="bad.obj:2"):
        W.load_world(tmp_path / "bad.obj", T, chain)
    (tmp_path / "idx.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match="refers to no vertex"):
        W.load_world(tmp_path / "idx.obj", T, chain)
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="degenerate"):
        W.load_world(tmp_path / "flat.obj", T, chain)
    (tmp_path / "bin.obj").write_bytes(b"\xff\xfe\x00\x01binary")
    with pytest.raises(ValueError, match="not a text"):
        W.load_world(tmp_path / "bin.obj", T, chain)
    (tmp_path / "w.stl").write_text("solid x\n")
    with pytest.raises(ValueError, match=r"w\.stl"):
        W.load_world(tmp_path / "w.stl", T, chain)
    (tmp_path / "w.dxf").write_text("0\nSECTION\n")
    with pytest.raises(ValueError, match=r"\.gltf\) or a \.urdf"):
        W.load_world(tmp_path / "w.dxf", T, chain)
    (tmp_path / "broken.urdf").write_text("<robot><link")
    with pytest.raises(ValueError, match="URDF"):
        W.load_world(tmp_path / "broken.urdf", T, chain)
    pipe = _pipe_obj(tmp_path / "pipe.obj")
    far = T.copy()
    far[:3, 3] = [0.0, 0.0, 9.0]
    with pytest.raises(ValueError, match="out of reach"):
        W.load_world(pipe, far, chain)
    near = forward(chain, np.full(5, 0.4), np.full(5, -0.4))[-1]      # beyond the joint box... but reachable?
    near[:3, 3] = [0.0, 0.0, 0.3]
    near[:3, :3] = np.diag([1.0, -1.0, -1.0])                        # pointing back at the base
    with pytest.raises(ValueError, match="out of reach"):
        W.load_world(pipe, near, chain)
    wall = T.copy()
    wall[:3, 3] = [0.5, 0.0, 4.0]                                      # the last link crosses the pipe wall
    with pytest.raises(ValueError, match="touches a wall"):
        W.load_world(pipe, wall, chain)
    (tmp_path / "block.obj").write_text(
        "v -0.3 -0.3 3.6\nv 0.3 -0.3 3.6\nv 0.3 0.3 3.6\nv -0.3 0.3 3.6\n"
        "v -0.3 -0.3 4.4\nv 0.3 -0.3 4.4\nv 0.3 0.3 4.4\nv -0.3 0.3 4.4\n"
        "f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")
    inside = _straight_target(chain)
    inside[:3, 3] = [0.0, 0.0, 4.9]                                    # above the block, the last link in it
    with pytest.raises(ValueError, match="touches a wall"):
        W.load_world(tmp_path / "block.obj", inside, chain)
    for bad in (np.eye(3), np.full((4, 4), np.nan), np.diag([1.0, 1.0, -1.0, 1.0]), "x"):
        with pytest.raises(ValueError, match="target"):
            W.load_world(pipe, bad, chain)
    with pytest.raises(ValueError, match="suite"):
        W.suite("nope")
    with pytest.raises(ValueError, match="family"):
        W.generate("nope", 0)


def test_pose_from_approach():
    T = W.pose_from_approach([0.1, 0.2, 4.0], [0, 0, 2.0])
    assert np.allclose(T[:3, 2], [0, 0, 1]) and np.allclose(T[:3, 3], [0.1, 0.2, 4.0])
    assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3)) and np.linalg.det(T[:3, :3]) > 0
    with pytest.raises(ValueError, match="approach"):
        W.pose_from_approach([0, 0, 1], [0, 0, 0])
    with pytest.raises(ValueError, match="position"):
        W.pose_from_approach([0, np.nan, 1], [0, 0, 1])


def test_world_triangles_cover_the_boxes():
    w = W.generate("train", 0, "heldout")
    V, F = w.triangles()
    assert V.shape == (8 * len(w.boxes), 3) and F.shape == (12 * len(w.boxes), 3)
    lo, hi = w.bounds()
    assert np.all(lo <= w.witness.min(axis=0)) and np.all(hi >= w.witness.max(axis=0))

