"""The path policy's model: what training writes beside it (env, layout, probe), the probe against the
paper's first path, and the refusals of a model that does not fit (agents.pathmodel)."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from gsj_core import Chain
from gsj_env import PATH_ID, Problem
from gsj_env.envs.tunnel_path import PATH_OBS_VERSION, TunnelPathEnv
from gsj_env.worlds import path_suite

from agents.errors import ModelMismatch, UserError
from agents.model import default_model_path
from agents.pathmodel import check_path_model, load_path_policy, path_observation_probe
from agents.paths import make_path_planner


def test_training_writes_the_path_env_its_layout_and_probe(path_model):
    meta = json.loads(open(path_model[:-4] + ".json").read())
    assert meta["env_id"] == PATH_ID and meta["obs_version"] == PATH_OBS_VERSION
    assert meta["obs_probe"] == path_observation_probe()
    assert meta["settings"]["eval_env_kwargs"] == {"max_joint_step": 0.0873}
    assert os.path.isfile(path_model[:-4] + ".npz")
    env = TunnelPathEnv()
    try:
        assert meta["obs_shape"] == list(env.observation_space.shape)
        assert meta["action_shape"] == [3 * 3]
    finally:
        env.close()


def test_probe_is_the_first_observation_of_the_papers_first_path():
    """Its target block is the first waypoint (p_0 / reach, a_0) read straight off the world's path; no
    previous waypoint; rays are hit fractions."""
    chain = Chain.paper()
    probe = np.array(path_observation_probe(chain))
    T = path_suite("paper", chain)[0].path[0]
    assert probe[0] == 0.0
    assert np.allclose(probe[1:4], np.round(T[:3, 3] / chain.reach, 4), atol=1e-4)
    assert np.allclose(probe[4:7], np.round(T[:3, 2], 4), atol=1e-4)
    n = chain.n
    prev = probe[10:10 + 3 * (n - 1) + 1 + (2 * n - 5) + (n - 2)]
    assert np.all(prev == 0.0)
    rays = probe[-6 * (n - 1):]
    assert np.all((rays >= 0) & (rays <= 1)) and np.any(rays < 1)     # the cylinder is hit somewhere


def test_a_model_that_does_not_fit_is_refused(path_model, tmp_path):
    pol = load_path_policy(path_model)
    world = path_suite("validation")[0]
    with Problem(world) as prob:
        check_path_model(pol, prob)                                   # fits
        bad = load_path_policy(path_model)
        bad.meta["obs_probe"] = [x + 0.01 for x in bad.meta["obs_probe"]]
        with pytest.raises(ModelMismatch, match="another observation"):
            check_path_model(bad, prob)
        bad = load_path_policy(path_model)
        bad.meta["obs_version"] = "1"
        with pytest.raises(ModelMismatch, match="observation version"):
            check_path_model(bad, prob)
        bad = load_path_policy(path_model)
        bad.meta["chain"] = {**bad.meta["chain"], "lengths": [1.1] * 5}
        with pytest.raises(ModelMismatch, match="another arm"):
            check_path_model(bad, prob)
        bad = load_path_policy(path_model)
        bad.meta["chain"] = {**bad.meta["chain"], "link_radius": 0.25}   # the reach model's check, shared now
        with pytest.raises(ModelMismatch, match="link radius"):
            check_path_model(bad, prob)
    with pytest.raises(ModelMismatch, match="TunnelReach"):
        load_path_policy(default_model_path())                        # the reach model
    with pytest.raises(UserError, match="the model does not match"):
        make_path_planner("policy", model=default_model_path())
    with pytest.raises(UserError, match="model file not found"):
        make_path_planner("policy-search", model=str(tmp_path / "missing.zip"))


def test_a_zip_without_its_json_and_npz_still_loads(path_model, tmp_path):
    """A path model without metadata (e.g. trained by rl-zoo) is read from the zip (shapes only) and
    still checked against the env's sizes."""
    z = tmp_path / "bare.zip"
    shutil.copy(path_model, z)
    pol = load_path_policy(str(z))
    with Problem(path_suite("validation")[0]) as prob:
        check_path_model(pol, prob)
        assert pol.act(np.zeros(pol.obs_dim)).shape == (9,)


def test_path_probe_is_computed_once_per_process(monkeypatch):
    """The second call returns the same numbers (a copy) without building the env again; another chain is
    not served from the memo."""
    import agents.pathmodel as PM

    first = path_observation_probe()

    def built(*a, **k):
        raise RuntimeError("built the env")

    monkeypatch.setattr(PM, "TunnelPathEnv", built)
    again = path_observation_probe()
    assert again == first and again is not path_observation_probe()
    with pytest.raises(RuntimeError, match="built the env"):
        path_observation_probe(Chain.uniform(6))
