"""``gsj evaluate``: a tiny suite writes every JSON field and the pictures; seeds; every bad input."""

from __future__ import annotations

import json
import math

import pytest

from agents.cli import main
from agents.evaluate import load_suite, target_seed
from agents.report import RECORD_KEYS

pytest.importorskip("gsj_env")


TARGET_KEYS = {"index", "world", "difficulty", "seed", "success", "complete", "collision_free", "within_limits",
               "reason", "min_clearance", "roll_error", "solve_ms", "queries"}
METHODS = "random:budget=10,greedy,grid:step=0.02,oracle:budget=3000"


@pytest.fixture(scope="module")
def suite_file(tmp_path_factory, pipe_kit):
    d = tmp_path_factory.mktemp("suite")
    pipe_kit.obj(d / "pipe.obj", pipe_kit.joints())
    (d / "tiny.json").write_text(json.dumps({
        "name": "tiny",
        "worlds": [{"suite": "heldout", "limit": 2},
                   {"suite": "heldout-hard", "limit": 1},
                   {"world": "pipe.obj", "target": pipe_kit.target(), "name": "pipe"},
                   {"paper": True}]}))
    return str(d / "tiny.json")


def test_tiny_suite_writes_every_field(suite_file, tmp_path, capsys):
    out, pics = tmp_path / "out.json", tmp_path / "pics"
    code = main(["evaluate", "--suite", suite_file, "--methods", METHODS, "--json", str(out), "--out", str(pics),
                 "--no-progress", "--seed", "3"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "success" in captured.out and "greedy" in captured.out
    records = json.loads(out.read_text())
    assert [r["method"] for r in records] == ["random", "greedy", "grid", "oracle"]
    for r in records:
        assert set(RECORD_KEYS) <= set(r) and "targets" in r
        assert r["suite"] == "tiny" and r["n_targets"] == 5 and r["seed"] == 3
        for key in ("success_rate", "collision_rate", "limit_violation_rate", "dead_end_rate"):
            assert 0.0 <= r[key] <= 1.0
        assert r["success_rate"] == pytest.approx(r["n_success"] / r["n_targets"])
        assert r["success_rate"] + r["dead_end_rate"] <= 1.0 + 1e-12
        assert r["solve_ms"] > 0 and r["queries"] >= 0
        if r["n_success"]:
            assert r["min_clearance"] > 0 and r["mean_clearance"] >= r["min_clearance"]
            assert r["mean_roll_error"] is not None and r["mean_roll_error"] >= 0
        assert len(r["targets"]) == 5
        for t in r["targets"]:
            assert TARGET_KEYS <= set(t)
        assert [t["seed"] for t in r["targets"]] == [target_seed(3, k) for k in range(5)]
    oracle = records[-1]
    assert oracle["success_rate"] == 1.0, [t["reason"] for t in oracle["targets"]]
    for name in ("success_vs_difficulty.png", "arms.png"):
        assert (pics / name).stat().st_size > 20000


def test_limit_does_not_change_a_target(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["evaluate", "--suite", "heldout", "--limit", "1", "--methods", "greedy,random:budget=5", "--json",
                 str(a), "--no-progress"]) == 0
    assert main(["evaluate", "--suite", "heldout", "--limit", "2", "--methods", "random:budget=5,greedy", "--json",
                 str(b), "--no-progress"]) == 0
    capsys.readouterr()
    ra = {r["method"]: r["targets"][0] for r in json.loads(a.read_text())}
    rb = {r["method"]: r["targets"][0] for r in json.loads(b.read_text())}
    for m in ("greedy", "random"):
        for key in ("success", "min_clearance", "queries", "reason", "seed"):
            assert ra[m][key] == rb[m][key]


def test_world_file_as_suite(tmp_path, capsys, pipe_kit):
    pipe_kit.obj(tmp_path / "pipe.obj", pipe_kit.joints())
    out = tmp_path / "o.json"
    code = main(["evaluate", "--suite", str(tmp_path / "pipe.obj"), "--target", *map(str, pipe_kit.target()),
                 "--methods", "greedy", "--json", str(out), "--no-progress"])
    capsys.readouterr()
    assert code == 0
    rec = json.loads(out.read_text())[0]
    assert rec["n_targets"] == 1 and rec["suite"] == "pipe"
    assert rec["targets"][0]["difficulty"] is None or math.isfinite(rec["targets"][0]["difficulty"])


def test_paper_suite_loads():
    suite = load_suite("paper")
    assert suite.name == "paper" and len(suite.worlds) >= 1


# ------------------------------------------------------------------------------------------ bad input
def test_unknown_suite(capsys, bad):
    bad(["evaluate", "--suite", "heldout-easy", "--methods", "greedy"], "--suite", "unknown suite")


def test_unknown_method(capsys, bad):
    bad(["evaluate", "--suite", "paper", "--methods", "greedy,dijkstra"], "dijkstra", "unknown method")


def test_empty_methods(capsys, bad):
    bad(["evaluate", "--suite", "paper", "--methods", ","], "--methods")


def test_duplicate_method(capsys, bad):
    bad(["evaluate", "--suite", "paper", "--methods", "greedy,greedy"], "--methods", "twice")


@pytest.mark.parametrize("arg,value", [("--limit", "0"), ("--limit", "x"), ("--seed", "-1"), ("--seed", "1.5")])
def test_bad_numbers(capsys, arg, value, bad):
    bad(["evaluate", "--suite", "paper", "--methods", "greedy", arg, value], arg)


def test_missing_suite_file(capsys, tmp_path, bad):
    bad(["evaluate", "--suite", str(tmp_path / "nope.json")], "--suite", "not found")


@pytest.mark.parametrize("text,word", [
    ("{not json", "not valid JSON"),
    ('{"worlds": []}', "non-empty"),
    ('{"worlds": [3]}', "worlds[0]"),
    ('{"worlds": [{"planet": "mars"}]}', "worlds[0]"),
    ('{"worlds": [{"world": "missing.obj", "target": [0, 0, 4, 0, 0, 1]}]}', "not found"),
    ('{"worlds": [{"world": "x.obj"}]}', "target"),
    ('{"worlds": [{"world": "x.obj", "target": [0, 0, 4]}]}', "6 numbers"),
    ('{"worlds": [{"world": "x.obj", "pose": [[1, 0], [0, 1]]}]}', "4x4"),
    ('{"worlds": [{"suite": "nowhere"}]}', "unknown suite"),
    ('{"worlds": [{"family": "train", "seed": "a"}]}', "seed"),
])
def test_malformed_suite_file(capsys, tmp_path, text, word, bad):
    p = tmp_path / "s.json"
    p.write_text(text)
    (tmp_path / "x.obj").write_text("v 0 0 0\n")
    bad(["evaluate", "--suite", str(p), "--methods", "greedy", "--no-progress"], "--suite", word)


def test_world_file_needs_target(capsys, tmp_path, bad, pipe_kit):
    pipe_kit.obj(tmp_path / "pipe.obj", pipe_kit.joints())
    bad(["evaluate", "--suite", str(tmp_path / "pipe.obj"), "--methods", "greedy"], "--target")


def test_malformed_target(capsys, tmp_path, bad, pipe_kit):
    pipe_kit.obj(tmp_path / "pipe.obj", pipe_kit.joints())
    bad(["evaluate", "--suite", str(tmp_path / "pipe.obj"), "--target", "0", "0", "4", "0", "0", "0",
                  "--methods", "greedy"], "--target", "zero")


def test_learned_method_without_module_or_model(capsys, tmp_path, bad):
    bad(["evaluate", "--suite", "paper", "--methods", "greedy,policy", "--model",
                  str(tmp_path / "missing.zip")], "policy")


def test_json_into_a_directory(capsys, tmp_path, bad):
    bad(["evaluate", "--suite", "paper", "--methods", "greedy", "--json", str(tmp_path)], "--json")


def test_cli_refuses_a_missing_subcommand_module(monkeypatch):
    """A subcommand listed in agents.cli.SUBCOMMANDS without its module is an error, not silently skipped."""
    from agents import cli

    monkeypatch.setattr(cli, "SUBCOMMANDS", [*cli.SUBCOMMANDS, "no_such_command"])
    with pytest.raises(ModuleNotFoundError, match="agents.cmd_no_such_command"):
        cli.build_parser()
