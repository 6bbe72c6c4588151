"""Training library and ``gsj train``: hyperparameter files in rl-zoo's format, a smoke run that writes a
loadable model with its metadata, clear errors."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import yaml

from agents.errors import UserError
from agents import train as T
from agents import zoo as Z


def test_shipped_yaml_parses_in_zoo_format():
    with open(Z.DEFAULT_CONF(), encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    for env_id in T.ENV_IDS:
        assert env_id in data, f"ppo.yml has no entry for {env_id}"
        hp = Z.load_hyperparams(env_id)
        assert isinstance(hp["policy_kwargs"], str)          # the zoo evaluates a string
        parts = Z.split_hyperparams(hp)
        assert parts["n_envs"] >= 1 and parts["n_timesteps"] >= 1
        assert parts["model"]["policy"] == "MlpPolicy"
        pk = parts["model"]["policy_kwargs"]
        assert "net_arch" in pk
        # every remaining key is a PPO constructor argument
        from stable_baselines3 import PPO
        import inspect
        params = inspect.signature(PPO.__init__).parameters
        assert all(k in params for k in parts["model"]), parts["model"].keys()


def test_policy_kwargs_expression_is_restricted():
    from torch import nn
    out = Z.parse_policy_kwargs("dict(net_arch=dict(pi=[64, 64], vf=[32]), activation_fn=nn.ReLU, log_std_init=-1.0)")
    assert out["activation_fn"] is nn.ReLU and out["net_arch"]["pi"] == [64, 64]
    with pytest.raises(UserError, match="policy_kwargs"):
        Z.parse_policy_kwargs("__import__('os').system('true')")
    with pytest.raises(UserError, match="policy_kwargs"):
        Z.parse_policy_kwargs("dict(a=open('x'))")


def test_schedules_and_bad_keys(tmp_path):
    sched = Z.make_schedule("learning_rate", "lin_3e-4")
    assert sched(1.0) == pytest.approx(3e-4) and sched(0.5) == pytest.approx(1.5e-4)
    assert Z.make_schedule("clip_range", 0.2) == 0.2
    with pytest.raises(UserError, match="learning_rate"):
        Z.make_schedule("learning_rate", "cos_3")
    conf = tmp_path / "bad.yml"
    conf.write_text("gsj/TunnelReach-v0:\n  n_envs: 2\n  learnin_rate: 0.1\n")
    with pytest.raises(UserError, match="learnin_rate"):
        Z.load_hyperparams("gsj/TunnelReach-v0", str(conf))
    conf.write_text("gsj/TunnelReach-v0:\n  normalize: true\n  n_timesteps: 10\n")
    with pytest.raises(UserError, match="normalize"):
        Z.split_hyperparams(Z.load_hyperparams("gsj/TunnelReach-v0", str(conf)))
    with pytest.raises(UserError, match="conf-file"):
        Z.load_hyperparams("gsj/TunnelReach-v0", str(tmp_path / "missing.yml"))
    conf.write_text("other/Env-v0:\n  n_envs: 2\n")
    with pytest.raises(UserError, match="no hyperparameters"):
        Z.load_hyperparams("gsj/TunnelReach-v0", str(conf))


def test_cli_key_values():
    from agents.cli_args import parse_key_values
    kv = parse_key_values(["n_envs:4", "learning_rate:lin_1e-3", "policy_kwargs:dict(net_arch=[8])", "family:'hard'"],
                          "--hyperparams")
    assert kv == {"n_envs": 4, "learning_rate": "lin_1e-3", "policy_kwargs": "dict(net_arch=[8])", "family": "hard"}
    with pytest.raises(UserError, match="--hyperparams"):
        parse_key_values(["n_envs=4"], "--hyperparams")


def test_cli_rejects_bad_arguments(capsys):
    from agents.cli import main
    assert main(["train", "--algo", "sac"]) == 2
    assert "--algo" in capsys.readouterr().err
    assert main(["train", "--env", "CartPole-v1", "-n", "10"]) == 2
    assert "--env" in capsys.readouterr().err
    assert main(["train", "--device", "cuda", "-n", "10"]) == 2
    assert "--device" in capsys.readouterr().err


def test_smoke_training_writes_a_loadable_model(tmp_path):
    pytest.importorskip("gsj_env")
    from stable_baselines3 import PPO
    from agents.model import load_policy

    out = tmp_path / "run"
    s = T.TrainSettings(timesteps=768, seed=3, out=str(out), hyperparams={"n_envs": 2, "n_steps": 128, "batch_size": 64,
                        "n_epochs": 1}, eval_freq=512, eval_episodes=4, save_freq=512, progress=False)
    res = T.train(s)
    assert os.path.isfile(res.model_path) and res.timesteps >= 768
    model = PPO.load(res.model_path, device="cpu")
    meta = json.loads((out / "model.json").read_text())
    assert meta["env_id"] == "gsj/TunnelReach-v0" and meta["seed"] == 3
    assert meta["obs_shape"] == list(model.observation_space.shape)
    assert meta["chain"]["n"] == 5 and "obs_version" in meta
    assert (out / "model.npz").is_file() and (out / "eval" / "evaluations.npz").is_file()
    assert any(p.name.startswith("ppo_") for p in (out / "checkpoints").iterdir())
    pol = load_policy(res.model_path)
    obs = np.random.default_rng(0).uniform(0, 1, size=(5, pol.obs_dim)).astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    assert np.allclose(pol.act(obs), want, atol=1e-5)


def test_warm_start_from_a_trained_agent(tmp_path):
    pytest.importorskip("gsj_env")
    from stable_baselines3 import PPO

    hp = {"n_envs": 1, "n_steps": 64, "batch_size": 32, "n_epochs": 1,
          "policy_kwargs": "dict(net_arch=dict(pi=[16], vf=[16]))"}
    first = T.train(T.TrainSettings(timesteps=64, seed=0, out=str(tmp_path / "a"), hyperparams=hp, eval_freq=0,
                                    tensorboard=False, progress=False))
    w0 = PPO.load(first.model_path, device="cpu").policy.action_net.weight.detach().clone()
    second = T.train(T.TrainSettings(timesteps=64, seed=1, out=str(tmp_path / "b"), hyperparams={**hp, "learning_rate": 1e-9},
                                     env_kwargs={"family": "hard"}, eval_freq=0, tensorboard=False, progress=False,
                                     trained_agent=first.model_path))
    w1 = PPO.load(second.model_path, device="cpu").policy.action_net.weight.detach()
    assert float((w1 - w0).abs().max()) < 1e-5          # started from the first model's weights
    assert second.metadata["trained_agent"]["path"] == first.model_path
    # the YAML's env_kwargs (agents/hyperparams/ppo.yml: refresh_every) with the command line's on top
    assert second.metadata["env_kwargs"] == {"refresh_every": 1000, "family": "hard"}
    with pytest.raises(UserError, match="trained-agent"):
        T.train(T.TrainSettings(timesteps=64, out=str(tmp_path / "c"), hyperparams=hp, eval_freq=0, tensorboard=False,
                                progress=False, trained_agent=str(tmp_path / "missing.zip")))


def test_suite_size_is_the_whole_suite():
    """The EvalCallback's default episode count: every world of the suite, for both envs."""
    import gymnasium as gym
    from gsj_env.worlds import PATH_SUITES, SUITES

    for env_id, sizes in ((T.ENV_IDS[0], SUITES), (T.ENV_IDS[1], PATH_SUITES)):
        env = gym.make(env_id, suite="validation", suite_order="cycle")
        try:
            assert T.suite_size(env, "validation") == sizes["validation"][2]
            assert T.suite_size(env, "heldout-hard") == sizes["heldout-hard"][2]
        finally:
            env.close()
    with pytest.raises(ValueError, match="suite"):
        T.suite_size(gym.make(T.ENV_IDS[0]), "no-such-suite")


def test_eval_callback_scores_the_whole_validation_suite(tmp_path):
    """``--eval-episodes`` not given: one evaluation scores all 200 validation worlds (not 100)."""
    from gsj_env.worlds import SUITES

    out = tmp_path / "run"
    hp = {"n_envs": 1, "n_steps": 64, "batch_size": 32, "n_epochs": 1,
          "policy_kwargs": "dict(net_arch=dict(pi=[8], vf=[8]))"}
    T.train(T.TrainSettings(timesteps=64, seed=0, out=str(out), hyperparams=hp, eval_freq=64,
                            tensorboard=False, progress=False))
    with np.load(out / "eval" / "evaluations.npz") as ev:
        assert ev["results"].shape == (1, SUITES["validation"][2])
