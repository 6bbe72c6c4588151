"""``gsj tune``: the search-space grammar, the best YAML that ``gsj train`` reads, and a 4-trial ASHA sweep end to end."""

from __future__ import annotations

import json
import signal

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.cli import main
from agents.errors import UserError
from agents.tune import (DISTRIBUTIONS, best_entry, load_tune_conf, parse_distribution, parse_search_space,
                         split_config, write_best_yaml)
from agents.zoo import load_hyperparams, split_hyperparams

ENV = "gsj/TunnelReach-v0"
TINY = """\
gsj/TunnelReach-v0:
  n_envs: 2
  n_timesteps: 512
  policy: 'MlpPolicy'
  n_steps: 64
  batch_size: 64
  n_epochs: 2
  learning_rate: !!float 3e-4
  env_kwargs:
    refresh_every: 4000
  policy_kwargs: "dict(net_arch=[32, 32])"
  search_space:
    learning_rate: loguniform(1e-4, 1e-3)
    env_kwargs.refresh_every: choice([500, 1000])
"""

finite = st.floats(-1e6, 1e6, allow_nan=False)


@given(finite, finite)
def test_uniform_and_its_samples(a, b):
    lo, hi = sorted((a, b))
    if lo == hi:
        with pytest.raises(UserError, match="uniform expects"):
            parse_distribution(f"uniform({lo!r}, {hi!r})", "--search x")
        return
    name, args = parse_distribution(f"uniform({lo!r}, {hi!r})", "--search x")
    assert (name, args) == ("uniform", [lo, hi])


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])        # local_ray: one Ray for all inputs
@given(st.floats(1e-8, 1e3), st.floats(1.01, 1e3), st.integers(0, 2**31 - 1))
def test_loguniform_samples_lie_in_the_range(local_ray, lo, ratio, seed):
    import numpy as np
    from ray import tune

    name, args = parse_distribution(f"loguniform({lo!r}, {lo * ratio!r})", "--search x")
    np.random.seed(seed % 2**32)
    x = getattr(tune, DISTRIBUTIONS[name][1])(*args).sample()          # the domain gsj tune builds
    assert lo * (1 - 1e-12) <= x <= lo * ratio * (1 + 1e-12)


@pytest.mark.parametrize("text, word", [
    ("loguniform(0, 1)", "loguniform expects"), ("uniform(2, 1)", "uniform expects"), ("randint(0.5, 3)", "randint"),
    ("choice([])", "choice expects"), ("choice(1, 2)", "choice expects"), ("normal(0, 1)", "NAME(ARGS)"),
    ("uniform(a, b)", "Python literals"), ("3e-4", "NAME(ARGS)"), ("quniform(0, 1, 0)", "quniform"),
])
def test_bad_distributions_name_the_key(text, word):
    with pytest.raises(UserError, match="--search lr") as exc:
        parse_distribution(text, "--search lr")
    assert word in str(exc.value)


def test_every_distribution_parses():
    examples = {"uniform": "uniform(0, 1)", "loguniform": "loguniform(1e-5, 1e-3)", "quniform": "quniform(0, 1, 0.25)",
                "randint": "randint(1, 4)", "choice": "choice(['train', 'hard'])", "grid": "grid([64, 128])"}
    assert set(examples) == set(DISTRIBUTIONS)
    for name, text in examples.items():
        assert parse_distribution(text, "x")[0] == name


def test_the_command_line_wins_over_the_yaml():
    space = parse_search_space({"learning_rate": "uniform(1e-4, 2e-4)", "env_kwargs.family": "choice(['train'])"},
                               ["learning_rate:loguniform(1e-5,1e-3)", "n_steps:choice([64,128])"])
    assert space == {"learning_rate": ("loguniform", [1e-5, 1e-3]), "env_kwargs.family": ("choice", [["train"]]),
                     "n_steps": ("choice", [[64, 128]])}
    assert split_config({"learning_rate": 1e-4, "env_kwargs.family": "hard"}) == ({"learning_rate": 1e-4},
                                                                                  {"family": "hard"})


@pytest.mark.parametrize("items, word", [(["lr:uniform(0,1)"], "'lr' is not a hyperparameter"),
                                         (["learning_rate"], "KEY:NAME(ARGS)"), (["env_kwargs.:choice([1])"], "env_kwargs.NAME"),
                                         ([], "empty")])
def test_bad_search_spaces(items, word):
    with pytest.raises(UserError, match="--search") as exc:
        parse_search_space(None, items)
    assert word in str(exc.value)


def test_the_shipped_sweep_is_the_shipped_recipe_and_a_space():
    from agents.tune import DEFAULT_TUNE_CONF
    from agents.zoo import DEFAULT_CONF

    entry, space = load_tune_conf(DEFAULT_TUNE_CONF(), ENV)
    assert entry == yaml.safe_load(open(DEFAULT_CONF(), encoding="utf-8"))[ENV]
    assert len(parse_search_space(space, [])) == 5


def test_best_yaml_is_read_by_gsj_train(tmp_path, capsys):
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY)
    entry, space = load_tune_conf(str(conf), ENV)
    assert "search_space" not in entry and set(space) == {"learning_rate", "env_kwargs.refresh_every"}
    best = best_entry(entry, {"learning_rate": 2.5e-4, "env_kwargs.refresh_every": 500, "n_epochs": 1})
    path = write_best_yaml(str(tmp_path / "best.yml"), ENV, best, header="a header\nline two")
    hp = load_hyperparams(ENV, path)
    assert hp["learning_rate"] == 2.5e-4 and hp["n_epochs"] == 1 and hp["policy_kwargs"] == "dict(net_arch=[32, 32])"
    assert split_hyperparams(hp)["env_kwargs"] == {"refresh_every": 500}
    assert entry["env_kwargs"] == {"refresh_every": 4000}                 # the base is not changed
    code = main(["train", "--conf-file", path, "-n", "128", "--eval-freq", "0", "--no-tensorboard", "--no-progress",
                 "--out", str(tmp_path / "run")])
    assert code == 0, capsys.readouterr().err
    meta = json.loads((tmp_path / "run" / "model.json").read_text())
    assert meta["hyperparams"]["learning_rate"] == 2.5e-4 and meta["env_kwargs"]["refresh_every"] == 500


def test_four_trial_asha_sweep_end_to_end(tmp_path, capsys, local_ray, bad):
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY)
    out = tmp_path / "sweep"
    argv = ["tune", "--conf-file", str(conf), "--search", "n_epochs:choice([1, 2])", "--num-samples", "4",
            "--eval-freq", "128", "--eval-episodes", "6", "--out", str(out)]
    handlers = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGUSR1)]
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGUSR1)] == handlers     # Tune's are not left
    assert "success (last)" in captured.out and "best:" in captured.out
    rows = json.loads((out / "results.json").read_text())
    assert len(rows) == 4 and all(r["status"] in ("done", "stopped") for r in rows)
    assert any(r["status"] == "done" and r["timesteps"] == 512 for r in rows)
    for r in rows:
        assert 0.0 <= r["success"] <= r["best_success"] <= 1.0
        assert 1e-4 <= r["learning_rate"] <= 1e-3 and r["env_kwargs.refresh_every"] in (500, 1000)
    best = rows[0]
    assert best["success"] == max(r["success"] for r in rows)
    hp = load_hyperparams(ENV, str(out / "best.yml"))
    assert hp["learning_rate"] == pytest.approx(best["learning_rate"]) and hp["n_epochs"] == best["n_epochs"]
    assert hp["env_kwargs"] == {"refresh_every": best["env_kwargs.refresh_every"]}
    bad(argv, "--out", "--resume")                                        # a sweep is there already
    assert main([*argv, "--resume"]) == 0                                 # finished: nothing to run again
    assert json.loads((out / "results.json").read_text()) == rows
    bad(["tune", "--conf-file", str(conf), "--eval-freq", "128", "--resume", "--out", str(tmp_path / "none")],
        "--resume", "no sweep")
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize("argv, word", [
    (["--num-samples", "0"], "--num-samples"), (["--eval-freq", "x"], "--eval-freq"),
    (["--cpus-per-trial", "0"], "--cpus-per-trial"), (["--reduction-factor", "1"], "--reduction-factor"),
    (["--search", "gamma:uniform(1,0)"], "--search gamma"), (["--conf-file", "missing.yml"], "--conf-file"),
    (["--env", "gsj/Nope-v0"], "--env"), (["-n", "100", "--eval-freq", "1000"], "--eval-freq"),
])
def test_bad_tune_arguments(argv, word, bad, tmp_path):
    bad(["tune", "--search", "gamma:uniform(0.9,0.99)", "--out", str(tmp_path / "s"), *argv], word)
