"""``gsj solve``: a hand-made pipe mesh solved end to end, and every bad input (one-line error, exit 2).

The pipe: a witness configuration of the paper's arm (joint angles inside the box), a tube of radius
0.45 around the polyline of its joint centres (links have radius 0.2), written as a .obj by hand."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gsj_core import Chain, joint_centres

from agents.cli import main
from _cli_helpers import assert_one_line_error

#: the witness of the pipe: joint angles (rad) well inside the paper's +/-25 deg box
WITNESS_BETA = np.deg2rad([8.0, -6.0, 10.0, 7.0, -5.0])
WITNESS_GAMMA = np.deg2rad([5.0, 9.0, -4.0, 6.0, 8.0])
PIPE_RADIUS = 0.45


def witness_joints(chain=None):
    """Joint centres (n+1, 3) of the pipe's witness configuration."""
    chain = chain or Chain.paper()
    return joint_centres(chain, WITNESS_BETA, WITNESS_GAMMA)


def pipe_obj(path, centres, radius=PIPE_RADIUS, segments=20, before=0.6, after=0.6, rings_per_link=4):
    """Write a tube (triangle mesh, open ends) of ``radius`` around the polyline ``centres`` to ``path``.

    The polyline is extended by ``before`` below its first point and ``after`` beyond its last, and
    sampled ``rings_per_link`` times per segment; each ring lies in the plane normal to the local
    (averaged) tangent, with a frame transported along the curve so that the tube does not twist."""
    P = np.asarray(centres, float)
    t0 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    t1 = (P[-1] - P[-2]) / np.linalg.norm(P[-1] - P[-2])
    P = np.vstack([P[0] - before * t0, P, P[-1] + after * t1])
    pts = []
    for a, b in zip(P[:-1], P[1:]):
        for s in np.linspace(0.0, 1.0, rings_per_link, endpoint=False):
            pts.append(a + s * (b - a))
    pts.append(P[-1])
    pts = np.array(pts)
    tang = np.gradient(pts, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.array([1.0, 0.0, 0.0]) if abs(tang[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = ref - np.dot(ref, tang[0]) * tang[0]
    u /= np.linalg.norm(u)
    verts, faces = [], []
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    for k, (c, t) in enumerate(zip(pts, tang)):
        u = u - np.dot(u, t) * t
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        for a in ang:
            verts.append(c + radius * (np.cos(a) * u + np.sin(a) * v))
        if k:
            r0, r1 = (k - 1) * segments, k * segments
            for j in range(segments):
                j2 = (j + 1) % segments
                faces.append((r0 + j, r0 + j2, r1 + j2))
                faces.append((r0 + j, r1 + j2, r1 + j))
    with open(path, "w") as fh:
        fh.write("# pipe around a witness of the paper's arm\n")
        for x in verts:
            fh.write(f"v {x[0]:.6f} {x[1]:.6f} {x[2]:.6f}\n")
        for f in faces:
            fh.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")
    return path


def pipe_target(chain=None):
    """Tip position and approach vector (6 numbers) of the witness."""
    from gsj_core import forward

    chain = chain or Chain.paper()
    tip = forward(chain, WITNESS_BETA, WITNESS_GAMMA)[-1]
    return [float(v) for v in np.concatenate([tip[:3, 3], tip[:3, 2]])]


@pytest.fixture(scope="module")
def pipe(tmp_path_factory):
    path = tmp_path_factory.mktemp("pipe") / "pipe.obj"
    pipe_obj(path, witness_joints())
    return str(path)


def _target_args():
    return ["--target"] + [repr(v) for v in pipe_target()]


def test_solve_pipe_json_is_confirmed_by_check(pipe, capsys, tmp_path):
    png = tmp_path / "arm.png"
    code = main(["solve", "--world", pipe, *_target_args(), "--method", "oracle", "--json", "--png", str(png)])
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

    pose = parse_target([str(v) for v in pipe_target()])
    world = load_user_world(pipe, pose)
    joints = np.array(data["joints"])
    with Problem(world, chain) as prob:
        chk = prob.check(joints)
    assert not chk.collides and chk.min_clearance == pytest.approx(data["min_clearance"], abs=1e-6)
    sol = solve(chain, pose, np.array(data["distances"]), np.array(data["branches"]))
    assert bool(sol.within_limits)
    assert np.allclose(sol.joints, joints, atol=1e-6)
    assert np.allclose(sol.beta, data["beta"], atol=1e-6) and np.allclose(sol.gamma, data["gamma"], atol=1e-6)


def test_solve_pipe_text(pipe, capsys):
    code = main(["solve", "--world", pipe, *_target_args(), "--method", "greedy:k=32"])
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "method" in out and "solve" in out


def test_solve_no_solution_json_has_empty_angles(pipe, capsys):
    # a target far outside the pipe's reach: the arm cannot get there
    tgt = pipe_target()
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
_bad = assert_one_line_error


def test_missing_world(capsys, tmp_path):
    _bad(capsys, ["solve", "--world", str(tmp_path / "nope.obj"), *_target_args()], "--world", "not found")


def test_world_wrong_suffix(capsys, tmp_path):
    p = tmp_path / "w.stl"
    p.write_text("solid x\nendsolid x\n")
    _bad(capsys, ["solve", "--world", str(p), *_target_args()], "--world", ".obj")


@pytest.mark.parametrize("text", ["this is not an obj file\n", "", "v 0 0 0\nv 1 0 0\n", "v 0 0 0\nf 1 2 3\n",
                                  "v a b c\nf 1 1 1\n"])
def test_malformed_world(capsys, tmp_path, text):
    p = tmp_path / "bad.obj"
    p.write_text(text)
    _bad(capsys, ["solve", "--world", str(p), *_target_args()], "--world")


def test_malformed_urdf(capsys, tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("<robot name='x'><link name='a'>")
    _bad(capsys, ["solve", "--world", str(p), *_target_args()], "--world")


@pytest.mark.parametrize("target,word", [
    (["1", "2", "3"], "6 numbers"),
    (["1", "2", "3", "0", "0", "1", "5"], "6 numbers"),
    (["1", "2", "x", "0", "0", "1"], "not a number"),
    (["1", "nan", "3", "0", "0", "1"], "finite"),
    (["1", "2", "3", "inf", "0", "1"], "finite"),
    (["0.5", "0", "4", "0", "0", "0"], "zero"),
])
def test_malformed_target(capsys, pipe, target, word):
    _bad(capsys, ["solve", "--world", pipe, "--target", *target], "--target", word)


def test_unknown_method(capsys, pipe):
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "astar"], "astar", "unknown")


def test_bad_method_option(capsys, pipe):
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "greedy:k=0"], "greedy", "k")
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "greedy:depth=3"], "greedy", "depth")
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "greedy:k"], "key=value")


def test_bad_seed(capsys, pipe):
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--seed", "abc"], "--seed")


def test_missing_learned_model(capsys, pipe, tmp_path):
    # the policy module may not exist yet (a UserError about the module) or the model file is missing
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "policy",
                  "--model", str(tmp_path / "missing.zip")], "policy")


def test_mismatched_model(capsys, pipe, tmp_path):
    # a file that is not a model of this environment
    bogus = tmp_path / "model.zip"
    bogus.write_bytes(b"not a model")
    _bad(capsys, ["solve", "--world", pipe, *_target_args(), "--method", "policy", "--model", str(bogus)],
         "policy")


def test_target_is_required(capsys, pipe):
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--world", pipe])
    assert exc.value.code == 2
