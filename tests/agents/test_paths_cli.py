"""Path files (agents.pathfile: every bad input, one line naming the file and the waypoint) and
``gsj follow`` (exit codes 0 / 1 / 2, the JSON keys, the pictures)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from agents.errors import UserError
from agents.evaluate import target_pose
from agents.pathfile import path_poses, read_path, write_path
from agents.paths import PathResult

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PIPE = str(EXAMPLES / "pipe.obj")
PATH = str(EXAMPLES / "pipe_path.json")


@pytest.fixture(scope="module")
def rows():
    return read_path(PATH)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_read_json_and_csv_agree(rows):
    other = read_path(str(EXAMPLES / "pipe_path.csv"))
    np.testing.assert_array_equal(rows, other)
    assert rows.shape == (25, 6)


def test_write_read_round_trip(tmp_path, rows):
    for ext in (".json", ".csv"):
        f = str(tmp_path / f"p{ext}")
        write_path(f, rows)
        np.testing.assert_allclose(read_path(f), rows, atol=1e-6)


def test_poses_as_gsj_solve_makes_them(rows):
    P = path_poses(rows)
    assert P.shape == (25, 4, 4)
    for r, T in zip(rows, P):
        np.testing.assert_array_equal(T, target_pose(r[:3], r[3:]))


@pytest.mark.parametrize("name,text,words", [
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, 0, 4, 0, 0]]}', ["a.json", "waypoints[1]", "6 numbers", "got 5"]),
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, 0, NaN, 0, 0, 1]]}', ["waypoints[1]", "NaN"]),
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, 0, 4, 0, 0, 0]]}', ["waypoints[1]", "approach", "zero"]),
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1]]}', ["at least 2 waypoints", "got 1"]),
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, "x", 4, 0, 0, 1]]}', ["waypoints[1]", "'x' is not a number"]),
    ("a.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, true, 4, 0, 0, 1]]}', ["waypoints[1]", "not a number"]),
    ("a.json", '{"points": []}', ['{"waypoints"']),
    ("a.json", '{"waypoints": 3}', ["list"]),
    ("a.json", '{"waypoints": [', ["not valid JSON", "line 1"]),
    ("a.csv", "x,y,z,ax,ay,az\n0,0,4,0,0,1\n0,0,4,0,0\n", ["a.csv", "line 3", "got 5"]),
    ("a.csv", "0,0,4,0,0,1\n0,0,inf,0,0,1\n", ["line 2", "NaN or inf"]),
    ("a.csv", "0,0,4,0,0,1\n# a comment\n\n0,0,4,0,0,0\n", ["line 4", "zero"]),
    ("a.csv", "0,0,4,0,0,1\n", ["at least 2"]),
    ("a.csv", "0,0,4,0,0,1\n0,0,4,a,0,1\n", ["line 2", "'a' is not a number"]),
    ("a.yaml", "waypoints: []", ["a.yaml", ".json or .csv"]),
])
def test_bad_path_files(tmp_path, name, text, words):
    f = _write(tmp_path, name, text)
    with pytest.raises(UserError) as e:
        read_path(f)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(f"--path: {f}")
    for w in words:
        assert w in msg, (w, msg)


def test_missing_path_file(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        read_path(str(tmp_path / "none.json"))


@pytest.mark.parametrize("name,text,words", [
    ("w.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, 0, 4]]}', ["--path", "waypoints[1]", "got 3"]),
    ("w.csv", "0,0,4,0,0,1\n", ["--path", "at least 2"]),
    ("w.json", '{"waypoints": [[0, 0, 4, 0, 0, 1], [0, 0, 9, 0, 0, 1]]}', ["--path", "waypoints[1]", "out of reach"]),
])
def test_follow_bad_path_exit_2(tmp_path, bad, name, text, words):
    f = _write(tmp_path, name, text)
    bad(["follow", "--world", PIPE, "--path", f], *words)
    assert main(["follow", "--world", PIPE, "--path", f]) == 2


def test_follow_bad_flags_exit_2(bad, tmp_path):
    bad(["follow", "--world", PIPE, "--path", PATH, "--method", "nope"], "--method", "unknown path method")
    bad(["follow", "--world", PIPE, "--path", PATH, "--method", "continuation,independent"], "--method", "one method")
    bad(["follow", "--world", PIPE, "--path", PATH, "--png", str(tmp_path / "a.jpg")], "--png", ".png")
    bad(["follow", "--world", PIPE, "--path", PATH, "--gif", str(tmp_path / "a.png")], "--gif", ".gif")
    bad(["follow", "--world", "nope.obj", "--path", PATH], "--world", "not found")
    bad(["follow", "--world", PIPE, "--path", PATH, "--seed", "x"], "--seed")


def test_follow_json_exit_0(capsys, tmp_path):
    png = tmp_path / "p.png"
    code = main(["follow", "--world", PIPE, "--path", PATH, "--json", "--png", str(png)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    for k in PathResult.JSON_KEYS:
        assert k in out
    assert out["success"] and out["completed"] == 25 and len(out["waypoints"]) == 25
    assert out["max_joint_step_deg"] <= 5.0 and out["queries"] > 0 and out["solve_ms"] > 0
    for w in out["waypoints"]:
        assert tuple(w) == PathResult.WAYPOINT_KEYS and w["success"] and len(w["beta"]) == 5
        assert w["min_clearance"] > 0
    assert png.exists() and png.stat().st_size > 10000


def test_follow_not_followed_exit_1(capsys):
    code = main(["follow", "--world", PIPE, "--path", PATH, "--method", "continuation:max_step_deg=0.001:starts=1"])
    out = capsys.readouterr().out
    assert code == 1
    assert "1 of 25 waypoints solved" in out


def test_animation_is_small(tmp_path):
    """--gif's writer on a short path: a GIF of a few frames, small."""
    from PIL import Image

    from gsj_env import Problem
    from gsj_env.worlds import path_suite

    from agents.paths import make_path_planner
    from agents.plots_path import animate_path

    world = path_suite("paper")[0]
    with Problem(world) as prob:
        res = make_path_planner("continuation").follow(prob, world.path, seed=0)
    f = animate_path(world, world.path, res, str(tmp_path / "a.gif"), seconds=0.6, fps=5, progress=False)
    im = Image.open(f)
    assert im.format == "GIF" and im.n_frames == 3
    assert (tmp_path / "a.gif").stat().st_size < 400_000
