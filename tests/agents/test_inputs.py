"""Issue 13, item 5: every listed bad input is refused with one line naming the flag (or file) as typed,
exit 2, before any long work (no training step, no solve, no file written)."""

from __future__ import annotations

import os
import time

import pytest

from agents.cli import main
from agents.errors import EXIT_USER

TINY = ["-n", "64", "--hyperparams", "n_envs:1", "n_steps:32", "batch_size:32", "n_epochs:1",
        "--eval-freq", "0", "--no-tensorboard", "--no-progress"]


@pytest.fixture(scope="module")
def pipe(tmp_path_factory, pipe_kit):
    path = tmp_path_factory.mktemp("pipe") / "pipe.obj"
    pipe_kit.obj(path, pipe_kit.joints())
    return str(path)


def _target(pipe_kit):
    return ["--target"] + [repr(v) for v in pipe_kit.target()]


def _no_run(out):
    """Nothing trained: no model in the run folder."""
    return not os.path.exists(os.path.join(out, "model.zip"))


# ------------------------------------------------------------------------------------------- train
@pytest.mark.parametrize("kv,word", [("family:nope", "family"), ("pool_size:0", "pool_size"),
                                     ("margin:-1", "margin"), ("bogus:1", "bogus")])
def test_train_bad_env_kwargs(tmp_path, bad, kv, word):
    out = str(tmp_path / "run")
    line = bad(["train", "--out", out, *TINY, "--env-kwargs", kv], "--env-kwargs", word)
    assert "Traceback" not in line and _no_run(out)


def test_train_bad_mix_env_kwargs(tmp_path, bad):
    out = str(tmp_path / "run")
    bad(["train", "--out", out, *TINY, "--mix-envs", "1", "--mix-env-kwargs", "family:nope"],
        "--mix-env-kwargs", "family")
    bad(["train", "--out", out, *TINY, "--mix-env-kwargs", "family:hard"], "--mix-env-kwargs", "--mix-envs")
    assert _no_run(out)


def test_train_bad_eval_suite_and_episodes(tmp_path, bad):
    out = str(tmp_path / "run")
    bad(["train", "--out", out, *TINY, "--eval-suite", "nope"], "--eval-suite", "nope")
    bad(["train", "--out", out, *TINY, "--eval-episodes", "0"], "--eval-episodes")
    assert _no_run(out)


def test_train_out_is_a_file_or_unwritable(tmp_path, bad):
    f = tmp_path / "file"
    f.write_text("x")
    bad(["train", "--out", str(f), *TINY], "--out", str(f))
    bad(["train", "--out", str(f / "sub"), *TINY], "--out")          # under a file: cannot be created


def test_train_unwritable_export_is_refused_before_training(tmp_path, bad):
    f = tmp_path / "file"
    f.write_text("x")
    out = str(tmp_path / "run")
    t0 = time.perf_counter()
    bad(["train", "--out", out, *TINY, "--export", str(f / "m.zip")], "--export")
    bad(["train", "--out", out, *TINY, "--export", str(tmp_path / "m.tar")], "--export", ".zip")
    assert _no_run(out) and time.perf_counter() - t0 < 30


def test_train_resume_needs_a_run(tmp_path, bad):
    bad(["train", "--resume", str(tmp_path / "none")], "--resume")
    (tmp_path / "empty").mkdir()
    bad(["train", "--resume", str(tmp_path / "empty")], "--resume", "model.zip")


# ------------------------------------------------------------------------------------------- solve
def test_solve_unwritable_png_before_solving(pipe, tmp_path, capsys, pipe_kit):
    f = tmp_path / "file"
    f.write_text("x")
    code = main(["solve", "--world", pipe, *_target(pipe_kit), "--json", "--png", str(f / "arm.png")])
    cap = capsys.readouterr()
    assert code == EXIT_USER and cap.out == ""                        # nothing half-printed
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "--png" in lines[0] and "Traceback" not in cap.err


def test_solve_empty_method_names_method(pipe, bad, pipe_kit):
    line = bad(["solve", "--world", pipe, *_target(pipe_kit), "--method", ""], "--method")
    assert "--methods" not in line


def test_solve_model_with_a_method_that_takes_none(pipe, tmp_path, bad, pipe_kit):
    bad(["solve", "--world", pipe, *_target(pipe_kit), "--method", "greedy", "--model", str(tmp_path / "m.zip")],
        "--model", "greedy")


@pytest.mark.parametrize("spec,word", [("greedy:prefer_limits=maybe", "prefer_limits"),
                                       ("policy-search:samples=0", "samples"),
                                       ("grid:step=0", "step"), ("oracle:k=1.5", "k"),
                                       ("policy-search:strategy=wide", "strategy"),
                                       ("greedy:nope=1", "nope")])
def test_method_option_types_and_ranges(pipe, bad, pipe_kit, spec, word):
    line = bad(["solve", "--world", pipe, *_target(pipe_kit), "--method", spec], "--method", word)
    assert "expected" in line or "unknown" in line


def test_truncated_npz_beside_a_model_is_named(pipe, tmp_path, bad, pipe_kit):
    from agents.model import default_model_path, npz_path

    zip_path = tmp_path / "m.zip"
    zip_path.write_bytes(open(default_model_path(), "rb").read())
    full = open(npz_path(default_model_path()), "rb").read()
    (tmp_path / "m.npz").write_bytes(full[: len(full) // 2])
    bad(["solve", "--world", pipe, *_target(pipe_kit), "--method", "policy", "--model", str(zip_path)],
        "m.npz", "policy")


# ---------------------------------------------------------------------------------------- evaluate
def test_evaluate_target_with_a_builtin_suite(bad):
    bad(["evaluate", "--suite", "heldout", "--target", "0", "0", "4", "0", "0", "1"], "--target", "heldout")


def test_evaluate_model_with_methods_that_take_none(tmp_path, bad):
    bad(["evaluate", "--suite", "heldout", "--methods", "random,greedy", "--model", str(tmp_path / "m.zip")],
        "--model")


# -------------------------------------------------------------------------------------------- demo
def test_demo_unknown_suite_before_training(tmp_path, bad):
    out = tmp_path / "demo"
    t0 = time.perf_counter()
    bad(["demo", "--out", str(out), "--suites", "heldout,nope", "--no-progress"], "--suites", "nope")
    assert time.perf_counter() - t0 < 30 and not (out / "train").exists()


def test_demo_bad_method_before_training(tmp_path, bad):
    out = tmp_path / "demo"
    bad(["demo", "--out", str(out), "--methods", "greedy:prefer_limits=maybe,policy", "--no-progress"],
        "--methods", "prefer_limits")
    assert not (out / "train").exists()


def test_demo_out_is_a_file(tmp_path, bad):
    f = tmp_path / "file"
    f.write_text("x")
    bad(["demo", "--out", str(f)], "--out")


# ------------------------------------------------------------------------ negative numbers on the command line
@pytest.mark.parametrize("word,value", [("-1e3", -1000.0), ("-1.7e308", -1.7e308), ("-2.5E-1", -0.25),
                                        ("-inf", float("-inf")), ("-1", -1.0), ("-0.5", -0.5)])
def test_negative_numbers_are_values(word, value):
    """argparse alone reads ``-1e3`` as an unknown option ("expected at least one argument")."""
    from agents.cli import build_parser, protect_negative_numbers

    args = build_parser().parse_args(protect_negative_numbers(
        ["solve", "--world", "w.obj", "--target", word, "0", "4", "0", "0", "1", "--json"]))
    assert float(args.target[0]) == value and args.target[1:] == ["0", "4", "0", "0", "1"] and args.json


@pytest.mark.parametrize("word", ["-n", "-i", "-v", "--json", "-", "-1e3x"])
def test_options_are_left_alone(word):
    from agents.cli import protect_negative_numbers

    assert protect_negative_numbers([word]) == [word]


def test_huge_negative_target_is_out_of_reach_not_a_usage_error(pipe, capsys):
    code = main(["solve", "--world", pipe, "--target", "-1.7e308", "0", "4", "0", "0", "1"])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_USER and len(err.splitlines()) == 1 and "out of reach" in err, err


def test_infinite_target_names_the_values_as_typed(pipe, capsys):
    code = main(["solve", "--world", pipe, "--target", "0", "-inf", "4", "0", "0", "1"])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_USER and "--target" in err and "0 -inf 4 0 0 1" in err, err
