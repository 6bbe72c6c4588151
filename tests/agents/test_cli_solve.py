"""``gsj solve``: a hand-made pipe mesh (``pipe_kit`` in conftest.py) solved end to end, and every bad input
(one-line error, exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gsj_core import Chain, joint_centres

from agents.cli import main


@pytest.fixture(scope="module")
def pipe(tmp_path_factory, pipe_kit):
    path = tmp_path_factory.mktemp("pipe") / "pipe.obj"
    pipe_kit.obj(path, pipe_kit.joints())
    return str(path)


def _target_args(pipe_kit):
    return ["--target"] + [repr(v) for v in pipe_kit.target()]


def test_solve_pipe_json_is_confirmed_by_check(pipe, capsys, tmp_path, pipe_kit):
    png = tmp_path / "arm.png"
    code = main(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "oracle", "--json", "--png", str(png)])
    out = capsys.readouterr().out
    assert code == 0, out
    data = json.loads(out)
    for key in ("beta", "gamma", "distances", "branches", "joints", "collision_free", "within_limits",
                "min_clearance", "roll_error", "solve_ms"):
        assert key in data, key
    assert data["success"] and data["collision_free"] and data["within_limits"]
    chain = Chain.paper()
    assert len(data["beta"]) == len(data["gamma"]) == chain.n
    assert len(data["distances"]) == chain.n_distances and len(data["branches"]) == chain.n_sections
    assert data["min_clearance"] > 0 and data["solve_ms"] > 0
    assert png.exists() and png.stat().st_size > 10000

    # independent confirmation: gsj_env's check on the same world, gsj_core's solve of the distances
    from gsj_core import solve
    from gsj_env import Problem
    from agents.evaluate import load_user_world, parse_target

    pose = parse_target([str(v) for v in pipe_kit.target()])
    world = load_user_world(pipe, pose)
    joints = np.array(data["joints"])
    with Problem(world, chain) as prob:
        chk = prob.check(joints)
    assert not chk.collides and chk.min_clearance == pytest.approx(data["min_clearance"], abs=1e-6)
    sol = solve(chain, pose, np.array(data["distances"]), np.array(data["branches"]))
    assert bool(sol.within_limits)
    assert np.allclose(sol.joints, joints, atol=1e-6)
    assert np.allclose(sol.beta, data["beta"], atol=1e-6) and np.allclose(sol.gamma, data["gamma"], atol=1e-6)


def test_solve_pipe_text(pipe, capsys, pipe_kit):
    code = main(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "greedy:k=32"])
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "method" in out and "solve" in out


def test_solve_no_solution_json_has_empty_angles(pipe, capsys, pipe_kit):
    # a target far outside the pipe's reach: the arm cannot get there
    tgt = pipe_kit.target()
    tgt[0] += 0.9            # tip pushed into the wall of the pipe
    code = main(["solve", "--world", pipe, "--target", *map(str, tgt), "--method", "random:budget=5", "--json"])
    captured = capsys.readouterr()
    if code == 2:            # gsj_env may reject a target inside a wall up front: a one-line error
        assert "Traceback" not in captured.err and captured.err.count("\n") == 1
        return
    assert code == 1
    data = json.loads(captured.out)
    assert data["success"] is False and data["beta"] == [] and data["gamma"] == [] and data["reason"]


# ------------------------------------------------------------------------------------------ bad input
def test_missing_world(capsys, tmp_path, bad, pipe_kit):
    bad(["solve", "--world", str(tmp_path / "nope.obj"), *_target_args(pipe_kit)], "--world", "not found")


def test_world_wrong_suffix(capsys, tmp_path, bad, pipe_kit):
    p = tmp_path / "w.step"
    p.write_text("ISO-10303-21;\n")
    bad(["solve", "--world", str(p), *_target_args(pipe_kit)], "--world", ".obj", ".stl", ".urdf")


def test_world_empty_stl(capsys, tmp_path, bad, pipe_kit):
    p = tmp_path / "w.stl"                       # .stl is read (trimesh): an empty one names the file
    p.write_text("solid x\nendsolid x\n")
    bad(["solve", "--world", str(p), *_target_args(pipe_kit)], "--world", "w.stl", "no triangles")


@pytest.mark.parametrize("text", ["this is not an obj file\n", "", "v 0 0 0\nv 1 0 0\n", "v 0 0 0\nf 1 2 3\n",
                                  "v a b c\nf 1 1 1\n"])
def test_malformed_world(capsys, tmp_path, text, bad, pipe_kit):
    p = tmp_path / "bad.obj"
    p.write_text(text)
    bad(["solve", "--world", str(p), *_target_args(pipe_kit)], "--world")


def test_malformed_urdf(capsys, tmp_path, bad, pipe_kit):
    p = tmp_path / "bad.urdf"
    p.write_text("<robot name='x'><link name='a'>")
    bad(["solve", "--world", str(p), *_target_args(pipe_kit)], "--world")


@pytest.mark.parametrize("target,word", [
    (["1", "2", "3"], "6 numbers"),
    (["1", "2", "3", "0", "0", "1", "5"], "6 numbers"),
    (["1", "2", "x", "0", "0", "1"], "not a number"),
    (["1", "nan", "3", "0", "0", "1"], "finite"),
    (["1", "2", "3", "inf", "0", "1"], "finite"),
    (["0.5", "0", "4", "0", "0", "0"], "zero"),
])
def test_malformed_target(capsys, pipe, target, word, bad):
    bad(["solve", "--world", pipe, "--target", *target], "--target", word)


def test_unknown_method(capsys, pipe, bad, pipe_kit):
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "astar"], "astar", "unknown")


def test_bad_method_option(capsys, pipe, bad, pipe_kit):
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "greedy:k=0"], "greedy", "k")
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "greedy:depth=3"], "greedy", "depth")
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "greedy:k"], "key=value")


def test_bad_seed(capsys, pipe, bad, pipe_kit):
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--seed", "abc"], "--seed")


def test_missing_learned_model(capsys, pipe, tmp_path, bad, pipe_kit):
    # the policy module may not exist yet (a UserError about the module) or the model file is missing
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "policy",
                  "--model", str(tmp_path / "missing.zip")], "policy")


def test_mismatched_model(capsys, pipe, tmp_path, bad, pipe_kit):
    # a file that is not a model of this environment
    bogus = tmp_path / "model.zip"
    bogus.write_bytes(b"not a model")
    bad(["solve", "--world", pipe, *_target_args(pipe_kit), "--method", "policy", "--model", str(bogus)],
         "policy")


def test_target_is_required(capsys, pipe):
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--world", pipe])
    assert exc.value.code == 2


def test_solve_help_names_every_reach_method(capsys):
    """``gsj solve --help`` (kept light: no planner import) lists every registered reach planner."""
    from agents.planners import REGISTRY

    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    listed = text.split("(default oracle;", 1)[1].split(")", 1)[0]
    assert {m.strip() for m in listed.split(",")} == set(REGISTRY)
