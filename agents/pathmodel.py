"""The learned path policy's pieces (gsj/TunnelPath-v0): where it ships, its observation probe and the
checks that a model fits a path problem.

A leaf of ``agents`` beside :mod:`agents.model` (whose :class:`~agents.model.NumpyPolicy` and
:func:`~agents.model.load_policy` it uses): :mod:`agents.train` writes the probe into a path model's
metadata, the path planners (:mod:`agents.paths`) check it before they use the model.

A path model is refused with :class:`~agents.errors.ModelMismatch` when its JSON names another env
(a TunnelReach model), another arm, another observation layout (``obs_version``, the env's
``PATH_OBS_VERSION``) or another observation (its ``obs_probe``: the first observation of the paper's
first path, :func:`path_observation_probe`), or when its sizes differ from the env's.
"""

from __future__ import annotations

import os
from importlib import resources

import gsj_env
from gsj_core import Chain
from gsj_env import Problem
from gsj_env.chainconsts import chain_key
from gsj_env.envs.tunnel_path import PATH_OBS_VERSION, TunnelPathEnv
from gsj_env.pathobs import PathObservation

from .errors import ModelMismatch
from .model import NumpyPolicy, load_policy
from .model_checks import check_model_chain, check_model_probe

__all__ = ["PATH_MODEL", "default_path_model_path", "path_observation_probe", "check_path_model",
           "load_path_policy"]

#: the shipped path policy (agents/models/), trained by the command in docs/training.md
PATH_MODEL = "tunnelpath_ppo.zip"


def default_path_model_path() -> str:
    """Path of the shipped path policy.

    Returns
    -------
    str
        ``agents/models/tunnelpath_ppo.zip`` inside the installed package.
    """
    return str(resources.files("agents").joinpath("models", PATH_MODEL))


def path_observation_probe(chain: Chain | None = None) -> list:
    """A fingerprint of gsj/TunnelPath-v0's observation (layout and computation, rays included).

    The first observation of the paper's first path (``gsj_env.worlds.path_suite("paper")`` world 0:
    the Section 4.1 pose in its cylinder), rounded to 1e-4; it does not depend on how the procedural
    tunnels are generated.

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        Default the paper's arm.

    Returns
    -------
    list of float

    Raises
    ------
    ValueError
        For a chain the paper's paths are not defined for (n != 5).

    Notes
    -----
    Computed once per process for each chain (:data:`_PATH_PROBES`), as
    :func:`agents.model.observation_probe` is: every path model loaded later, and every worker forked
    after it, reuses it instead of building the env (its world and a pybullet client) again.
    """
    key = chain_key(chain if chain is not None else Chain.paper())
    probe = _PATH_PROBES.get(key)
    if probe is None:
        env = TunnelPathEnv(chain=chain, suite="paper", suite_order="cycle")
        try:
            obs, _ = env.reset(seed=0, options={"index": 0})
        finally:
            env.close()
        probe = _PATH_PROBES[key] = [round(float(x), 4) for x in obs]
    return list(probe)


#: :func:`path_observation_probe`'s results in this process, per chain
_PATH_PROBES: dict = {}


def load_path_policy(model_path: str | os.PathLike | None = None) -> NumpyPolicy:
    """The numpy policy of a path model (default the shipped one) with its metadata.

    Parameters
    ----------
    model_path : str or os.PathLike, optional
        An SB3 zip (its ``.npz`` and ``.json`` beside it); default :func:`default_path_model_path`.

    Returns
    -------
    agents.model.NumpyPolicy

    Raises
    ------
    FileNotFoundError
        When neither the zip nor its ``.npz`` exists.
    ModelMismatch
        When its metadata names another env than gsj/TunnelPath-v0.
    """
    pol = load_policy(model_path if model_path is not None else default_path_model_path())
    env_id = pol.meta.get("env_id")
    if env_id is not None and env_id != gsj_env.PATH_ID:
        raise ModelMismatch(f"{pol.meta.get('path', 'the model')} was trained on {env_id}, a path planner needs "
                            f"a {gsj_env.PATH_ID} model (docs/training.md)")
    return pol


def check_path_model(policy: NumpyPolicy, problem: Problem) -> None:
    """Refuse a model that was not trained for this problem's arm and the path observation.

    Compares the metadata's ``env_id``, chain, ``obs_version`` (:data:`PATH_OBS_VERSION`) and
    ``obs_probe`` (against :func:`path_observation_probe`, within :data:`agents.model_checks.PROBE_TOL`; once
    per loaded model), and the observation and action sizes against gsj/TunnelPath-v0's for the chain
    (:class:`gsj_env.pathobs.PathObservation`, 3 (n-2) actions).

    Parameters
    ----------
    policy : agents.model.NumpyPolicy
    problem : gsj_env.Problem

    Raises
    ------
    ModelMismatch
        Naming what differs.
    """
    meta = policy.meta
    where = meta.get("path", "the model")
    env_id = meta.get("env_id")
    if env_id is not None and env_id != gsj_env.PATH_ID:
        raise ModelMismatch(f"{where} was trained on {env_id}, not {gsj_env.PATH_ID}")
    chain = problem.chain
    check_model_chain(meta, chain, "this path")
    ver = meta.get("obs_version", PATH_OBS_VERSION)
    if str(ver) != PATH_OBS_VERSION:
        raise ModelMismatch(f"{where} was trained with observation version {ver!r}, gsj/TunnelPath-v0 builds "
                            f"{PATH_OBS_VERSION!r}: retrain it (docs/training.md)")
    obs_size, act_size = PathObservation(problem.consts).size, 3 * (chain.n - 2)
    if policy.obs_dim != obs_size or policy.act_dim != act_size:
        raise ModelMismatch(f"{where} takes observations of size {policy.obs_dim} and gives {policy.act_dim} actions; "
                            f"gsj/TunnelPath-v0 for this arm has {obs_size} and {act_size}")
    check_model_probe(policy, lambda: path_observation_probe(chain), "the paper's first path")
