"""Hyperparameters in rl-baselines3-zoo's format, for :mod:`agents.train`.

A YAML file (``agents/hyperparams/ppo.yml`` by default, :func:`DEFAULT_CONF`): top-level keys are env ids
(or ``default``), each a dict of PPO constructor arguments plus the zoo's own keys ``n_envs``,
``n_timesteps``, ``env_kwargs``, ``policy``, ``policy_kwargs`` (a Python expression string such as
``"dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"``), schedules as ``"lin_3e-4"``,
``normalize`` (only ``false``: the environments' observations are already normalised, and the planners
evaluate the raw network), and ``callback`` (class paths, as in the zoo). The same file trains with the
zoo itself:

    python -m rl_zoo3.train --algo ppo --env gsj/TunnelReach-v0 --gym-packages gsj_env \\
        --conf-file agents/hyperparams/ppo.yml
"""

from __future__ import annotations

import ast
import importlib
import math
import os
from importlib import resources

import yaml

from .errors import UserError

__all__ = ["DEFAULT_CONF", "PPO_KEYS", "ZOO_KEYS", "SCHEDULE_KEYS", "load_hyperparams", "parse_policy_kwargs",
           "make_schedule", "split_hyperparams", "import_path"]

#: PPO constructor arguments accepted in the YAML (besides ``policy``)
PPO_KEYS = frozenset({
    "learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "clip_range_vf",
    "normalize_advantage", "ent_coef", "vf_coef", "max_grad_norm", "use_sde", "sde_sample_freq", "target_kl",
    "stats_window_size", "policy_kwargs", "policy"})
#: rl-zoo keys handled here (not passed to PPO)
ZOO_KEYS = frozenset({"n_envs", "n_timesteps", "env_kwargs", "normalize", "callback", "frame_stack",
                      "env_wrapper", "vec_env_wrapper", "monitor_kwargs"})
#: schedule-capable keys ("lin_<value>")
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")


def DEFAULT_CONF() -> str:
    """Path of the shipped hyperparameter file ``agents/hyperparams/ppo.yml``."""
    return str(resources.files("agents").joinpath("hyperparams", "ppo.yml"))


# ------------------------------------------------------------------------------ hyperparameters
def load_hyperparams(env_id: str, conf_file: str | None = None, overrides: dict | None = None) -> dict:
    """The hyperparameters of ``env_id`` from a zoo-format YAML file.

    Parameters
    ----------
    env_id : str
    conf_file : str, optional
        The YAML (default :func:`DEFAULT_CONF`); its ``default`` key serves env ids it does not list.
    overrides : dict, optional
        ``--hyperparams``, applied on top.

    Returns
    -------
    dict
        PPO constructor arguments and the zoo keys of :data:`ZOO_KEYS`.

    Raises
    ------
    UserError
        Naming the file or the key: a missing or malformed file, no entry for ``env_id``, unknown keys.
    """
    path = conf_file or DEFAULT_CONF()
    if not os.path.isfile(path):
        raise UserError(f"--conf-file: no such file: {path}")
    if not path.endswith((".yml", ".yaml")):
        raise UserError(f"--conf-file: expected a .yml/.yaml file in rl-baselines3-zoo's format, got {path}")
    try:
        with open(path, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        raise UserError(f"--conf-file {path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise UserError(f"--conf-file {path}: expected a mapping of env ids to hyperparameters")
    if env_id in data:
        hp = data[env_id]
    elif "default" in data:
        hp = data["default"]
    else:
        raise UserError(f"--conf-file {path}: no hyperparameters for {env_id!r} (keys: {', '.join(map(str, data))})")
    if not isinstance(hp, dict):
        raise UserError(f"--conf-file {path}: the entry of {env_id!r} must be a mapping")
    hp = dict(hp)
    if overrides:
        hp.update(overrides)
    unknown = sorted(k for k in hp if k not in PPO_KEYS and k not in ZOO_KEYS)
    if unknown:
        raise UserError(f"hyperparameters: unknown key(s) {', '.join(unknown)} for PPO "
                        f"(known: {', '.join(sorted(PPO_KEYS | ZOO_KEYS))})")
    return hp


def parse_policy_kwargs(value) -> dict:
    """``policy_kwargs`` as the zoo writes it.

    Parameters
    ----------
    value : dict, str or None
        A dict, or a string expression using ``dict``, lists and ``nn.<Activation>`` (evaluated with only
        those names; no builtins).

    Returns
    -------
    dict

    Raises
    ------
    UserError
        For calls other than ``dict(...)``, unknown names, or a result that is not a dict.
    """
    if value is None:
        return {}
    if isinstance(value, dict):
        return dict(value)
    if not isinstance(value, str):
        raise UserError(f"policy_kwargs: expected a dict or a string such as \"dict(net_arch=[64, 64])\", got {value!r}")
    from torch import nn

    try:
        tree = ast.parse(value, mode="eval")
    except SyntaxError:
        raise UserError(f"policy_kwargs: not a Python expression: {value!r}") from None
    for node in ast.walk(tree):      # only literals, dict(...), nn.X / th.nn.X attribute access
        if isinstance(node, (ast.Call,)):
            if not (isinstance(node.func, ast.Name) and node.func.id == "dict"):
                raise UserError(f"policy_kwargs: only dict(...) calls are allowed, got {ast.unparse(node.func)!r}")
        elif isinstance(node, ast.Name) and node.id not in ("dict", "nn", "th", "True", "False", "None"):
            raise UserError(f"policy_kwargs: unknown name {node.id!r} in {value!r}")
    import torch

    out = eval(compile(tree, "<policy_kwargs>", "eval"), {"__builtins__": {}}, {"dict": dict, "nn": nn, "th": torch})
    if not isinstance(out, dict):
        raise UserError(f"policy_kwargs: expected a dict, got {type(out).__name__}")
    return out


def make_schedule(key: str, value):
    """A constant or a linear schedule, as the zoo writes them.

    Parameters
    ----------
    key : str
        The hyperparameter, for the error.
    value : float or str
        A number, or ``"lin_<v>"`` (linear from v to 0 over training).

    Returns
    -------
    float or callable
        The number, or a picklable ``progress_remaining -> v * progress_remaining``.

    Raises
    ------
    UserError
        For anything else.
    """
    if isinstance(value, str):
        kind, _, num = value.partition("_")
        try:
            v0 = float(num)
        except ValueError:
            v0 = float("nan")
        if kind != "lin" or not math.isfinite(v0) or v0 <= 0:
            raise UserError(f"{key}: expected a number or 'lin_<value>' (e.g. lin_3e-4), got {value!r}")
        return _Linear(v0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"{key}: expected a number or 'lin_<value>', got {value!r}")
    return float(value)


class _Linear:
    """Linear schedule v0 * progress_remaining (picklable, so checkpoints load)."""

    def __init__(self, v0: float):
        self.v0 = float(v0)

    def __call__(self, progress_remaining: float) -> float:
        return self.v0 * float(progress_remaining)

    def __repr__(self):
        return f"lin_{self.v0:g}"


def split_hyperparams(hp: dict) -> dict:
    """A zoo hyperparameter dict separated into what the training needs.

    Unsupported zoo features (``normalize: true``, ``frame_stack``, wrappers) are refused: the planners
    evaluate the bare network on the env's own observation.

    Parameters
    ----------
    hp : dict
        As :func:`load_hyperparams` returns it.

    Returns
    -------
    dict
        ``n_envs`` (int), ``n_timesteps`` (int or None), ``env_kwargs`` (dict), ``callbacks`` (list of
        (class path, kwargs)), ``model`` (PPO keyword arguments incl. ``policy``).

    Raises
    ------
    UserError
        Naming the key.
    """
    hp = dict(hp)
    out = {"n_envs": 1, "n_timesteps": None, "env_kwargs": {}, "callbacks": []}
    n_envs = hp.pop("n_envs", 1)
    if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
        raise UserError(f"n_envs: expected an integer >= 1, got {n_envs!r}")
    out["n_envs"] = n_envs
    n_ts = hp.pop("n_timesteps", None)
    if n_ts is not None:
        if isinstance(n_ts, bool) or not isinstance(n_ts, (int, float)) or n_ts < 1 or not float(n_ts).is_integer():
            raise UserError(f"n_timesteps: expected a positive integer (1e6 is fine), got {n_ts!r}")
        out["n_timesteps"] = int(n_ts)
    env_kwargs = hp.pop("env_kwargs", None) or {}
    if not isinstance(env_kwargs, dict):
        raise UserError(f"env_kwargs: expected a mapping, got {env_kwargs!r}")
    out["env_kwargs"] = dict(env_kwargs)
    normalize = hp.pop("normalize", False)
    if normalize not in (False, None, "false", "False"):
        raise UserError("normalize: only false is supported (the gsj observations are normalised by the env, "
                        "and the policy planners evaluate the bare network)")
    for key in ("frame_stack", "env_wrapper", "vec_env_wrapper"):
        if hp.pop(key, None) is not None:
            raise UserError(f"{key}: not supported for the gsj environments (the planners rebuild the "
                            "observation from the Problem and must see exactly what the policy saw)")
    hp.pop("monitor_kwargs", None)
    cbs = hp.pop("callback", None)
    if cbs is not None:
        for item in cbs if isinstance(cbs, list) else [cbs]:
            if isinstance(item, str):
                out["callbacks"].append((item, {}))
            elif isinstance(item, dict) and len(item) == 1:
                (name, kwargs), = item.items()
                out["callbacks"].append((name, dict(kwargs or {})))
            else:
                raise UserError(f"callback: expected a class path or {{path: kwargs}}, got {item!r}")
    model = {}
    policy = hp.pop("policy", "MlpPolicy")
    if policy != "MlpPolicy":
        raise UserError(f"policy: only MlpPolicy is supported (the planners evaluate an MLP), got {policy!r}")
    model["policy"] = policy
    for key, value in hp.items():
        if key == "policy_kwargs":
            model[key] = parse_policy_kwargs(value)
        elif key in SCHEDULE_KEYS:
            model[key] = make_schedule(key, value)
        else:
            model[key] = value
    out["model"] = model
    return out


def import_path(path: str):
    """The class a zoo ``callback:`` entry names.

    Parameters
    ----------
    path : str
        ``module.Class``.

    Returns
    -------
    type

    Raises
    ------
    UserError
        When the module or the name cannot be imported.
    """
    mod, _, attr = path.rpartition(".")
    if not mod:
        raise UserError(f"callback: expected module.Class, got {path!r}")
    try:
        return getattr(importlib.import_module(mod), attr)
    except (ImportError, AttributeError) as exc:
        raise UserError(f"callback: cannot import {path!r} ({exc})") from None
