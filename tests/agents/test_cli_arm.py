"""``--arm FILE`` on every subcommand and ``gsj arm`` (issue 11): the user's arm is used everywhere, each
answer checked independently (gsj_core.forward, the arm's joint box, gsj_env's check), and every bad
input is one line naming ``--arm`` (or ``--urdf``) and the file, before any long work."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from gsj_core import Chain, arm_label, arm_summary, chain_to_urdf, forward, format_arm_summary

from agents.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SNAKE8 = os.path.join(ROOT, "examples", "arms", "snake8.json")
TAPERED = os.path.join(ROOT, "examples", "arms", "tapered10.yaml")
WORLDS = os.path.join(ROOT, "examples", "worlds")


# ------------------------------------------------------------------------------------------ gsj arm
def test_arm_summary_text_and_json(capsys):
    assert main(["arm", "--arm", TAPERED]) == 0
    assert capsys.readouterr().out == format_arm_summary(Chain.from_file(TAPERED), TAPERED)
    assert main(["arm", "--arm", SNAKE8, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data == json.loads(json.dumps(arm_summary(Chain.from_file(SNAKE8))))
    assert data["n"] == 8 and data["reach"] == 8.0 and len(data["bounds"]) == 2 * 8 - 5


def test_arm_urdf_is_written_and_loads(tmp_path, capsys):
    out = tmp_path / "sub" / "snake8.urdf"
    assert main(["arm", "--arm", SNAKE8, "--urdf", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("arm ") and f"wrote {out}" in captured.err
    assert out.read_text() == chain_to_urdf(Chain.from_file(SNAKE8))
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(out), useFixedBase=True, flags=pb.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=cid)
        revolute = [j for j in range(pb.getNumJoints(body, physicsClientId=cid))
                    if pb.getJointInfo(body, j, physicsClientId=cid)[2] == pb.JOINT_REVOLUTE]
        assert len(revolute) == 2 * 8
    finally:
        pb.disconnect(cid)


@pytest.mark.parametrize("where", ["a_file_as_folder", "a_folder", "suffix"])
def test_arm_urdf_unwritable_is_one_line_before_work(tmp_path, bad, capsys, where):
    f = tmp_path / "plain.txt"
    f.write_text("x")
    out = {"a_file_as_folder": f / "arm.urdf", "a_folder": tmp_path, "suffix": tmp_path / "arm.xml"}[where]
    bad(["arm", "--arm", SNAKE8, "--urdf", str(out)], "--urdf")
    assert capsys.readouterr().out == ""                 # nothing printed: refused before the summary
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.txt"]


@pytest.mark.parametrize("text, words", [
    ('{"n": 8, "lenght": 1.0}', ["lenght"]),
    ('{"length": 1.0}', ["n"]),
    ('{"n": 8, "limit_deg": 95}', ["limit_deg"]),
    ('{"n": 8,', ["JSON"]),
])
def test_bad_arm_file_is_one_line_naming_flag_file_and_key(tmp_path, bad, text, words):
    p = tmp_path / "arm.json"
    p.write_text(text)
    for cmd in (["arm"], ["solve", "--world", "nope.obj", "--target", "0", "0", "4", "0", "0", "1"],
                ["evaluate", "--suite", "heldout"], ["train", "-n", "64"], ["demo"]):
        bad(cmd + ["--arm", str(p)], "--arm", str(p), *words)


def test_missing_arm_file(tmp_path, bad):
    bad(["arm", "--arm", str(tmp_path / "nope.yaml")], "--arm", "nope.yaml")
    bad(["evaluate", "--arm", str(tmp_path / "nope.yaml"), "--methods", "greedy"], "--arm", "nope.yaml")


# ------------------------------------------------------------------------------------------ gsj solve --arm
def _suite_entry(n, k):
    with open(os.path.join(WORLDS, f"pipes{n}.json")) as fh:
        entry = json.load(fh)["worlds"][k]
    return os.path.join(WORLDS, entry["world"]), entry["target"]


def test_solve_with_arm_on_a_shipped_pipe_is_verified(capsys):
    world, target = _suite_entry(8, 0)
    code = main(["solve", "--arm", SNAKE8, "--world", world, "--target", *map(repr, target), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["success"], data.get("reason")
    chain = Chain.from_file(SNAKE8)
    assert data["arm"]["n"] == 8 and data["arm"]["file"] == SNAKE8 and data["arm"]["label"] == arm_label(chain)
    assert Chain.from_dict(data["arm"]["spec"]).same_as(chain)
    beta, gamma = np.array(data["beta"]), np.array(data["gamma"])
    assert beta.shape == gamma.shape == (8,) and bool(chain.within_limits(beta, gamma))
    tip = forward(chain, beta, gamma)[-1]                 # independent: the forward kinematics, Eq. (1-3)
    assert np.allclose(tip[:3, 3], target[:3], atol=1e-5)
    assert np.allclose(tip[:3, 2], np.array(target[3:]) / np.linalg.norm(target[3:]), atol=1e-5)
    frames = forward(chain, beta, gamma)
    assert np.allclose(frames[1:, :3, 3], np.array(data["joints"])[1:], atol=1e-6)

    from gsj_env import Problem
    from agents.evaluate import load_user_world, parse_target

    w = load_user_world(world, parse_target([repr(v) for v in target]), chain=chain)
    with Problem(w) as prob:
        chk = prob.check(np.array(data["joints"]))
    assert not chk.collides and chk.min_clearance == pytest.approx(data["min_clearance"], abs=1e-6)


def test_solve_text_names_the_arm(capsys):
    world, target = _suite_entry(8, 1)
    main(["solve", "--arm", SNAKE8, "--world", world, "--target", *map(repr, target), "--method", "greedy"])
    out = capsys.readouterr().out
    assert out.splitlines()[0] == f"arm           {arm_label(Chain.from_file(SNAKE8))} ({SNAKE8})"


def test_solve_without_arm_is_the_paper_arm_and_says_so(bad):
    world, target = _suite_entry(8, 0)            # a target of the 8-joint arm: beyond the paper arm's reach
    bad(["solve", "--world", world, "--target", *map(repr, target)], "--world", "out of reach")


def test_the_paper_arms_model_for_another_arm_is_a_clear_error(bad):
    world, target = _suite_entry(8, 0)
    five = os.path.join(ROOT, "agents", "models", "tunnelreach_ppo.zip")
    bad(["solve", "--arm", SNAKE8, "--world", world, "--target", *map(repr, target), "--method", "policy",
         "--model", five], "--method policy", "does not match")


def test_the_shipped_models_serve_another_arm(capsys):
    """Without --model the multi-arm model (agents.model.ARMS_MODEL) serves an 8-joint arm, its answer
    verified like any other (exit 0 solved, 1 not)."""
    world, target = _suite_entry(8, 0)
    code = main(["solve", "--arm", SNAKE8, "--world", world, "--target", *map(repr, target), "--method",
                 "policy-search", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["success"] else 1)
    assert out["success"] and out["collision_free"] and out["target_met"] and len(out["beta"]) == 8


# ------------------------------------------------------------------------------------------ gsj evaluate --arm
def test_evaluate_heldout_for_an_arm(tmp_path, capsys):
    out = tmp_path / "e.json"
    assert main(["evaluate", "--suite", "heldout", "--arm", SNAKE8, "--methods", "greedy", "--limit", "2",
                 "--no-progress", "--json", str(out)]) == 0
    text = " ".join(capsys.readouterr().out.split())            # the title may wrap
    assert f"arm {arm_label(Chain.from_file(SNAKE8))} ({SNAKE8})" in text
    rec = json.loads(out.read_text())[0]
    assert rec["arm"]["n"] == 8 and rec["arm"]["file"] == SNAKE8 and rec["n_targets"] == 2
    assert [t["world"] for t in rec["targets"]] == ["train/heldout/0", "train/heldout/1"]


def test_evaluate_default_arm_is_named_the_papers(tmp_path, capsys):
    out = tmp_path / "e.json"
    assert main(["evaluate", "--suite", "paper", "--methods", "greedy", "--no-progress", "--json", str(out)]) == 0
    assert "(the paper's arm)" in " ".join(capsys.readouterr().out.split())
    rec = json.loads(out.read_text())[0]
    assert rec["arm"]["n"] == 5 and rec["arm"]["file"] is None
    assert Chain.from_dict(rec["arm"]["spec"]).same_as(Chain.paper())


def test_evaluate_suite_file_names_its_arm(tmp_path, capsys):
    out = tmp_path / "e.json"
    suite = os.path.join(WORLDS, "pipes8.json")
    assert main(["evaluate", "--suite", suite, "--methods", "oracle", "--limit", "1", "--no-progress",
                 "--json", str(out)]) == 0
    rec = json.loads(out.read_text())[0]
    assert rec["arm"]["n"] == 8 and rec["arm"]["file"] == os.path.join(ROOT, "examples", "arms", "snake8.json")
    assert rec["n_success"] == 1
    # the same arm given again is fine; another arm is refused
    assert main(["evaluate", "--suite", suite, "--arm", SNAKE8, "--methods", "greedy", "--limit", "1",
                 "--no-progress"]) == 0
    capsys.readouterr()


def test_evaluate_suite_file_arm_conflicts_and_errors(tmp_path, bad):
    suite = os.path.join(WORLDS, "pipes8.json")
    bad(["evaluate", "--suite", suite, "--arm", TAPERED, "--methods", "greedy"], "--suite", "pipes8.json", "--arm")
    for arm, words in ((3, ["arm", "path"]), ("missing.json", ["arm", "missing.json"])):
        p = tmp_path / "s.json"
        p.write_text(json.dumps({"arm": arm, "worlds": [{"family": "train", "seed": 1}]}))
        bad(["evaluate", "--suite", str(p), "--methods", "greedy"], "--suite", *words)


def test_suite_file_worlds_are_all_for_its_arm(tmp_path):
    from agents.evaluate import load_suite

    shutil.copy(TAPERED, tmp_path / "arm.yaml")
    (tmp_path / "s.json").write_text(json.dumps({"arm": "arm.yaml", "worlds": [
        {"family": "hard", "seed": 2}, {"suite": "heldout-hard", "limit": 2}]}))
    suite = load_suite(str(tmp_path / "s.json"))
    chain = Chain.from_file(TAPERED)
    assert suite.chain.same_as(chain) and suite.arm_file == str(tmp_path / "arm.yaml")
    assert len(suite.worlds) == 3 and all(w.chain.same_as(chain) and w.witness.shape == (11, 3) for w in suite.worlds)


def test_evaluate_paper_suite_for_another_arm_is_refused(bad):
    bad(["evaluate", "--suite", "paper", "--arm", SNAKE8, "--methods", "greedy"], "--suite paper", "n = 5")


def test_summarize_refuses_runs_of_several_arms():
    from agents.cli_args import build_planners
    from agents.evaluate import run_suite
    from agents.report import summarize
    from gsj_env import worlds as W

    planners = build_planners("greedy")
    runs = run_suite([W.suite("heldout")[0]], planners, progress=False)
    runs += run_suite([W.suite("heldout", Chain.uniform(6))[0]], planners, progress=False)
    with pytest.raises(ValueError, match="one arm"):
        summarize(runs, planners)


# ------------------------------------------------------------------------------------------ train, demo --arm
def test_train_for_an_arm(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "--arm", SNAKE8, "-n", "64", "--hyperparams", "n_envs:1", "n_steps:64", "batch_size:32",
                 "n_epochs:1", "--eval-freq", "0", "--save-freq", "0", "--no-tensorboard", "--no-progress",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    meta = json.loads((out / "model.json").read_text())
    assert meta["chain"]["n"] == 8
    assert np.allclose(meta["chain"]["lengths"], Chain.from_file(SNAKE8).lengths)


def test_train_arm_and_env_kwargs_chain_conflict(bad):
    bad(["train", "--arm", SNAKE8, "--env-kwargs", "chain:x", "-n", "64"], "--env-kwargs", "--arm")


def test_demo_for_an_arm_without_learned_methods(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--arm", SNAKE8, "--methods", "greedy", "--suites", "heldout", "--limit", "1",
                 "--no-progress", "--out", str(out)]) == 0
    assert f"({SNAKE8})" in " ".join(capsys.readouterr().out.split())
    rec = json.loads((out / "evaluation.json").read_text())[0]
    assert rec["arm"]["n"] == 8 and rec["n_targets"] == 1


def test_demo_refuses_a_suite_of_another_arm_before_training(tmp_path, bad):
    bad(["demo", "--arm", SNAKE8, "--suites", "paper", "--out", str(tmp_path / "d")], "--suite paper", "n = 5")
    assert not (tmp_path / "d" / "train").exists()
