"""PPO training on the gsj environments (the library behind ``gsj train`` and ``gsj demo``).

    from agents.train import TrainSettings, train
    result = train(TrainSettings(env_id="gsj/TunnelReach-v0", timesteps=200_000, seed=0, out="runs/ppo"))
    result.model_path        # runs/ppo/model.zip  (+ runs/ppo/model.json, the metadata the planners check)

Hyperparameters come from a YAML file in rl-baselines3-zoo's format (:mod:`agents.zoo`), which also
trains with the zoo itself.

What a run writes under ``out``: ``model.zip`` (SB3), ``model.json`` (env id and kwargs, observation
version and size, the chain, hyperparameters, seed, timesteps, wall-clock time: see
:func:`model_metadata`), ``best/best_model.zip`` and ``eval/evaluations.npz`` from the EvalCallback on the
validation suite (:data:`EVAL_SUITE`, every world once per evaluation), ``checkpoints/``, ``tb/`` (TensorBoard) unless turned off.

Seeds: the model's seed (torch, numpy), the sub-environments (``seed + rank``) and the evaluation env
all derive from ``TrainSettings.seed``; with one torch thread the same seed gives the same curve.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

import gsj_env
from gsj_core import Chain
from gsj_core.atomic import atomic_path, copy_atomic, write_json_atomic
from gsj_env.envs.tunnel_path import TunnelPathEnv

from .cli_args import check_dir
from .errors import UserError
from .metadata import metadata_path, read_metadata
from .model import chain_dict, export_numpy, observation_probe
from .pathmodel import path_observation_probe
from .runs import interrupt_on_signals, run_model, saves_finish_first, signals_ignored, zip_timesteps
from .zoo import import_path, load_hyperparams, split_hyperparams

__all__ = ["DEFAULT_ENV", "ENV_IDS", "EVAL_SUITE", "TrainSettings", "TrainResult", "train", "make_env",
           "make_training_env", "measure_vec_env", "env_facts", "suite_size", "model_metadata", "write_metadata",
           "ship", "resume_settings", "RESUMABLE"]

#: the env ids gsj_env registers (``gsj_env.ENV_IDS``); the first is the default
ENV_IDS = gsj_env.ENV_IDS
DEFAULT_ENV = ENV_IDS[0]
#: the eval suite of the EvalCallback (and so of ``best/``): the validation worlds, never drawn in training and
#: distinct from the ``heldout`` test suite, so that choosing a checkpoint never looks at a test world
EVAL_SUITE = "validation"

# ------------------------------------------------------------------------------------ environments
def make_env(env_id: str, env_kwargs: dict | None = None, flag: str = "--env-kwargs"):
    """``gym.make(env_id, **env_kwargs)`` of a gsj env.

    Parameters
    ----------
    env_id : str
    env_kwargs : dict, optional
    flag : str, default "--env-kwargs"
        The flag the kwargs came from, named in the error.

    Returns
    -------
    gymnasium.Env

    Raises
    ------
    UserError
        For an unknown id, an unknown keyword or a bad value (the env's own ValueError), naming ``flag``.
    """
    try:
        return gym.make(env_id, **(env_kwargs or {}))
    except gym.error.Error as exc:
        raise UserError(f"--env {env_id}: {exc}") from None
    except TypeError as exc:
        text = str(exc).split(" was raised from the environment creator")[0]
        raise UserError(f"{flag} for {env_id}: {text}") from None
    except ValueError as exc:              # the env's own check of a value: family, pool_size, margin ...
        raise UserError(f"{flag} for {env_id}: {exc}") from None


class _EnvFactory:
    """Picklable thunk for SubprocVecEnv: makes the env (one torch thread per process)."""

    def __init__(self, env_id, env_kwargs):
        self.env_id, self.env_kwargs = env_id, dict(env_kwargs or {})

    def __call__(self):
        import torch
        from stable_baselines3.common.monitor import Monitor

        torch.set_num_threads(1)
        return Monitor(make_env(self.env_id, self.env_kwargs), info_keywords=("is_success",))


def make_training_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict | None = None, vec_env: str = "dummy",
                 mix_env_kwargs: dict | None = None, mix_envs: int = 0):
    """The vectorised env PPO trains on.

    ``n_envs`` Monitor-wrapped copies, sub-env k seeded ``seed + k`` (SB3's convention). The last
    ``mix_envs`` sub-envs get ``env_kwargs`` updated by ``mix_env_kwargs`` (e.g. ``{"family": "hard"}``: a
    mixture of wide and tight tunnels in every update).

    Parameters
    ----------
    env_id : str
    n_envs : int
    seed : int
    env_kwargs : dict, optional
    vec_env : {"dummy", "subproc"}, default "dummy"
        One process, or one process per env (fork).
    mix_env_kwargs : dict, optional
    mix_envs : int, default 0
        In [0, n_envs].

    Returns
    -------
    stable_baselines3.common.vec_env.VecEnv

    Raises
    ------
    UserError
        For a bad ``vec_env`` or ``mix_envs``.
    """
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if not (0 <= mix_envs <= n_envs):
        raise UserError(f"--mix-envs: expected an integer in [0, n_envs={n_envs}], got {mix_envs}")
    mixed = {**(env_kwargs or {}), **(mix_env_kwargs or {})}
    fns = [_EnvFactory(env_id, mixed if k >= n_envs - mix_envs else env_kwargs) for k in range(n_envs)]
    if vec_env == "dummy":
        venv = DummyVecEnv(fns)
    elif vec_env == "subproc":
        venv = SubprocVecEnv(fns, start_method="fork")
    else:
        raise UserError(f"--vec-env: expected 'dummy' or 'subproc', got {vec_env!r}")
    venv.seed(int(seed))
    return venv


def measure_vec_env(env_id: str, n_envs: int, vec_env: str, steps: int = 2000, seed: int = 0,
                    env_kwargs: dict | None = None) -> float:
    """Random-action env steps per second of a training env (docs/training.md compares dummy and subproc).

    Parameters
    ----------
    env_id : str
    n_envs : int
    vec_env : {"dummy", "subproc"}
    steps : int, default 2000
        Total env steps (over all sub-envs).
    seed : int, default 0
    env_kwargs : dict, optional

    Returns
    -------
    float
    """
    venv = make_training_env(env_id, n_envs, seed, env_kwargs, vec_env)
    try:
        rng = np.random.default_rng(seed)
        venv.reset()
        shape = (n_envs,) + venv.action_space.shape
        t0 = time.perf_counter()
        for _ in range(max(1, steps // n_envs)):
            venv.step(rng.uniform(-1, 1, size=shape).astype(np.float32))
        return (max(1, steps // n_envs) * n_envs) / (time.perf_counter() - t0)
    finally:
        venv.close()


def env_facts(env) -> dict:
    """What a model must agree on with the env it is used in.

    Parameters
    ----------
    env : gymnasium.Env
        A gsj env (wrapped or not).

    Returns
    -------
    dict
        ``obs_shape``, ``action_shape``, ``obs_version`` (the env's ``obs_version``), ``chain``
        (:func:`agents.model.chain_dict`), ``obs_probe`` (:func:`agents.model.observation_probe` in that
        layout, for gsj/TunnelPath-v0 :func:`agents.pathmodel.path_observation_probe`; for a chain the paper's world is not defined for, ``obs_probe_error`` says why there is
        none); for an env drawing its arms (``arms``), ``arms`` (the ranges) and the probe of the paper's
        arm.
    """
    u = env.unwrapped
    chain = u.chain
    facts = {
        "obs_shape": list(env.observation_space.shape),
        "action_shape": list(env.action_space.shape),
        "obs_version": str(u.obs_version),
        "chain": chain_dict(chain),
    }
    if u.arms is not None:
        facts["arms"] = u.arms.to_dict()
        chain = Chain.paper()
    try:
        if isinstance(u, TunnelPathEnv):
            facts["obs_probe"] = path_observation_probe(chain)
        else:
            facts["obs_probe"] = observation_probe(chain, u.obs_version)
    except ValueError as exc:       # a chain the paper's world is not defined for (n != 5): said in the JSON
        facts["obs_probe_error"] = f"{type(exc).__name__}: {exc}"
    return facts


# ----------------------------------------------------------------------------------------- metadata
def model_metadata(env_id: str, env_kwargs: dict, facts: dict, hyperparams: dict, seed: int, timesteps: int,
                   train_seconds: float, extra: dict | None = None) -> dict:
    """The JSON stored beside a model: everything a planner checks before using it.

    Parameters
    ----------
    env_id : str
    env_kwargs : dict
    facts : dict
        :func:`env_facts`.
    hyperparams : dict
    seed : int
    timesteps : int
    train_seconds : float
    extra : dict, optional
        Merged in last.

    Returns
    -------
    dict
        ``format`` ("gsj-policy/1"), ``algo``, ``env_id``, ``env_kwargs``, the facts, ``seed``,
        ``timesteps``, ``train_seconds``, ``hyperparams``, ``versions``, and ``extra``.
    """
    import stable_baselines3
    import torch

    meta = {
        "format": "gsj-policy/1",
        "algo": "ppo",
        "env_id": env_id,
        "env_kwargs": _jsonable(env_kwargs),
        **facts,
        "seed": int(seed),
        "timesteps": int(timesteps),
        "train_seconds": round(float(train_seconds), 1),
        "hyperparams": _jsonable(hyperparams),
        "versions": {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__},
    }
    if extra:
        meta.update(_jsonable(extra))
    return meta


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (bool, int, float, str)) or v is None:
        return v
    if isinstance(v, (np.integer, np.floating)):
        return v.item()
    if isinstance(v, type):
        return f"{v.__module__}.{v.__name__}"
    if isinstance(v, Chain):                  # the env kwarg ``chain`` (--arm): its arm file, read back by --resume
        return v.to_dict()
    return repr(v)


def write_metadata(model_path: str, meta: dict) -> str:
    """Write the metadata beside a model (:func:`agents.metadata.metadata_path`), atomically.

    Parameters
    ----------
    model_path : str
    meta : dict

    Returns
    -------
    str
        The JSON's path.
    """
    return write_json_atomic(metadata_path(model_path), meta, indent=1, sort_keys=False)


# -------------------------------------------------------------------------------------------- train
@dataclass
class TrainSettings:
    """One training run. ``timesteps`` None: the YAML's ``n_timesteps``. ``hyperparams``: overrides of
    the YAML entry (``--hyperparams``). ``env_kwargs``: overrides of the YAML's ``env_kwargs``.
    ``eval_freq``/``save_freq`` in total env steps (<= 0 disables). ``tensorboard`` False: no TB logs.
    ``vec_env``: "dummy" | "subproc". ``eval_suite``: suite of the EvalCallback (None: no evaluation).
    ``eval_env_kwargs``: overrides of the evaluation env's kwargs only (e.g. ``max_joint_step`` for
    gsj/TunnelPath-v0: the best model is then the one following most validation paths smoothly).
    ``on_eval``: called as ``on_eval(timesteps, success_rate)`` after each evaluation (``gsj tune`` reports
    the trials' scores through it).

    ``resume``: a run folder whose ``model.zip`` (and its optimizer state and step count) training continues
    from, up to ``timesteps`` in total (:func:`resume_settings` reads the rest from its metadata)."""

    env_id: str = DEFAULT_ENV
    timesteps: int | None = None
    seed: int = 0
    out: str = "runs/ppo"
    conf_file: str | None = None
    hyperparams: dict = field(default_factory=dict)
    env_kwargs: dict = field(default_factory=dict)
    eval_freq: int = 50_000
    eval_suite: str | None = EVAL_SUITE
    eval_episodes: int | None = None
    eval_env_kwargs: dict = field(default_factory=dict)
    save_freq: int = 0
    tensorboard: bool = True
    tensorboard_log: str | None = None
    progress: bool = True
    vec_env: str = "dummy"
    device: str = "cpu"
    verbose: int = 0
    trained_agent: str | None = None
    mix_env_kwargs: dict = field(default_factory=dict)
    mix_envs: int = 0
    on_eval: object = None
    resume: str | None = None


#: the fields of :class:`TrainSettings` stored in a model's metadata (``settings``) for ``--resume``
RESUMABLE = ("env_id", "timesteps", "seed", "conf_file", "hyperparams", "env_kwargs", "eval_freq", "eval_suite",
             "eval_episodes", "eval_env_kwargs", "save_freq", "tensorboard", "tensorboard_log", "vec_env", "device", "verbose",
             "trained_agent", "mix_env_kwargs", "mix_envs")


@dataclass
class TrainResult:
    """What :func:`train` returns.

    Attributes
    ----------
    model_path, metadata_path : str
        ``OUT/model.zip`` and its JSON.
    timesteps : int
    train_seconds, steps_per_second : float
    best_eval_success, last_eval_success : float or None
        Success rates of the EvalCallback (None without evaluation).
    eval_log : str or None
        ``OUT/eval/evaluations.npz``.
    metadata : dict
        :func:`model_metadata`.
    interrupted : bool
        Stopped by Ctrl-C or SIGTERM: the model and its metadata (``"interrupted": true``) were saved at
        ``timesteps`` steps; ``gsj train --resume OUT`` continues.
    """
    model_path: str
    metadata_path: str
    timesteps: int
    train_seconds: float
    steps_per_second: float
    best_eval_success: float | None
    last_eval_success: float | None
    eval_log: str | None
    metadata: dict
    interrupted: bool = False


def _check_settings(s: TrainSettings):
    if s.env_id not in ENV_IDS:
        raise UserError(f"--env: expected one of {', '.join(ENV_IDS)}, got {s.env_id!r}")
    if isinstance(s.seed, bool) or not isinstance(s.seed, int) or s.seed < 0:
        raise UserError(f"--seed: expected a non-negative integer, got {s.seed!r}")
    if s.timesteps is not None and (not isinstance(s.timesteps, int) or s.timesteps < 1):
        raise UserError(f"--n-timesteps: expected a positive integer, got {s.timesteps!r}")
    if s.device != "cpu":
        raise UserError(f"--device: only cpu is supported (an MLP this small trains fastest there), got {s.device!r}")
    if s.vec_env not in ("dummy", "subproc"):
        raise UserError(f"--vec-env: expected 'dummy' or 'subproc', got {s.vec_env!r}")
    if s.eval_episodes is not None and (isinstance(s.eval_episodes, bool) or not isinstance(s.eval_episodes, int)
                                        or s.eval_episodes < 1):
        raise UserError(f"--eval-episodes: expected a positive integer, got {s.eval_episodes!r}")
    if s.eval_suite:
        names = gsj_env.worlds.PATH_SUITES if s.env_id == "gsj/TunnelPath-v0" else gsj_env.worlds.SUITES
        if s.eval_suite not in names:
            raise UserError(f"--eval-suite: expected one of {', '.join(names)} (or '' for none), got {s.eval_suite!r}")
    if isinstance(s.mix_envs, bool) or not isinstance(s.mix_envs, int) or s.mix_envs < 0:
        raise UserError(f"--mix-envs: expected an integer >= 0, got {s.mix_envs!r}")
    if s.mix_envs and not s.mix_env_kwargs:
        raise UserError("--mix-envs: needs --mix-env-kwargs (what the mixed sub-envs change, e.g. family:hard)")
    if s.eval_env_kwargs and not s.eval_suite:
        raise UserError("--eval-env-kwargs: given without an evaluation suite (--eval-suite ''); it would be ignored")
    if s.mix_env_kwargs and not s.mix_envs:
        raise UserError("--mix-env-kwargs: given without --mix-envs N (how many sub-envs use them); it would be ignored")
    if s.resume is None:
        check_dir(s.out, "--out")


def train(s: TrainSettings) -> TrainResult:
    """Train PPO as ``s`` says.

    Every setting, env kwarg (also the mixed sub-envs' and the eval env's) and output folder is checked
    before the first step. Writes the model, its metadata and numpy export (each atomically,
    :mod:`gsj_core.atomic`), the EvalCallback's logs and best model (every world of ``s.eval_suite`` per
    evaluation unless ``s.eval_episodes`` says otherwise, :func:`suite_size`), checkpoints, TensorBoard
    logs. Ctrl-C or SIGTERM during the training stops it, and the model is saved with its metadata as at
    the end (rl-baselines3-zoo does the same); ``s.resume`` continues such a run.

    Parameters
    ----------
    s : TrainSettings

    Returns
    -------
    TrainResult
        ``interrupted`` True when a signal stopped the training (the model is saved all the same).

    Raises
    ------
    UserError
        For bad settings, hyperparameters, callbacks or a ``trained_agent`` that does not fit.
    """
    _check_settings(s)
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback

    PPO = saves_finish_first(PPO)                # a checkpoint being written when a signal comes is completed

    torch.set_num_threads(1)
    hp = load_hyperparams(s.env_id, s.conf_file, s.hyperparams)
    parts = split_hyperparams(hp)
    timesteps = s.timesteps if s.timesteps is not None else parts["n_timesteps"]
    if timesteps is None:
        raise UserError("--n-timesteps: not given and the hyperparameter file has no n_timesteps")
    timesteps = int(timesteps)
    env_kwargs = {**parts["env_kwargs"], **(s.env_kwargs or {})}
    if "suite" in env_kwargs:
        raise UserError("--env-kwargs: 'suite' is for evaluation only (the held-out worlds are never drawn in training)")
    if s.mix_env_kwargs and s.mix_envs > parts["n_envs"]:
        raise UserError(f"--mix-envs: expected an integer in [0, n_envs={parts['n_envs']}], got {s.mix_envs}")
    prev_model = run_model(s.resume) if s.resume else None
    if prev_model is not None and not (0 <= zip_timesteps(prev_model) < timesteps):
        raise UserError(f"--resume {s.resume}: the run is at {zip_timesteps(prev_model):,} steps; give "
                        f"-n/--n-timesteps larger than that to continue it (the total, not the extra steps)")
    make_env(s.env_id, env_kwargs).close()                       # every kwarg checked before any long work
    if s.mix_env_kwargs:
        make_env(s.env_id, {**env_kwargs, **s.mix_env_kwargs}, "--mix-env-kwargs").close()
    ekw = None
    if s.eval_suite and s.eval_freq > 0:
        # (a training distribution of arms is evaluated on the suite of the env's first chain)
        ekw = {k: v for k, v in env_kwargs.items() if k not in ("family", "difficulty", "world_pool", "arms")}
        ekw.update(s.eval_env_kwargs or {})
        ekw["suite"] = s.eval_suite
        ekw["suite_order"] = "cycle"       # every world of the suite once per evaluation, in order
        make_env(s.env_id, ekw, "--eval-suite/--env-kwargs/--eval-env-kwargs").close()

    venv = make_training_env(s.env_id, parts["n_envs"], s.seed, env_kwargs, s.vec_env, s.mix_env_kwargs,
                             s.mix_envs if s.mix_env_kwargs else 0)
    callbacks = []
    eval_cb = None
    eval_env = None
    try:
        facts = env_facts(venv.envs[0] if s.vec_env == "dummy" else make_env(s.env_id, env_kwargs))
        if ekw is not None:
            from stable_baselines3.common.monitor import Monitor
            from stable_baselines3.common.vec_env import DummyVecEnv

            eval_env = DummyVecEnv([lambda: Monitor(make_env(s.env_id, ekw), info_keywords=("is_success",))])
            eval_env.seed(s.seed + 10_000)
            n_eval = s.eval_episodes or suite_size(eval_env.envs[0], s.eval_suite)
            after = _AfterEval(s.on_eval) if s.on_eval is not None else None
            eval_cb = EvalCallback(eval_env, n_eval_episodes=n_eval, eval_freq=max(1, s.eval_freq // parts["n_envs"]),
                                   best_model_save_path=os.path.join(s.out, "best"), log_path=os.path.join(s.out, "eval"),
                                   deterministic=True, verbose=s.verbose, callback_after_eval=after)
            callbacks.append(eval_cb)
        if s.save_freq > 0:
            callbacks.append(CheckpointCallback(max(1, s.save_freq // parts["n_envs"]), os.path.join(s.out, "checkpoints"),
                                                name_prefix="ppo"))
        for path, kwargs in parts["callbacks"]:
            cls = import_path(path)
            try:
                callbacks.append(cls(**kwargs))
            except (TypeError, ValueError) as exc:
                raise UserError(f"callback {path}: {exc}") from None
        tb = None
        if s.tensorboard:
            tb = s.tensorboard_log or os.path.join(s.out, "tb")
        if prev_model is not None:
            model = PPO.load(prev_model, env=venv, device="cpu", tensorboard_log=tb, verbose=s.verbose)
        else:
            try:
                model = PPO(env=venv, seed=s.seed, device="cpu", tensorboard_log=tb, verbose=s.verbose, **parts["model"])
            except TypeError as exc:
                raise UserError(f"hyperparameters: {exc}") from None
        if s.trained_agent and prev_model is None:
            _warm_start(model, s.trained_agent)
        t0 = time.perf_counter()
        interrupted = False
        with interrupt_on_signals():
            try:
                model.learn(total_timesteps=timesteps - model.num_timesteps, callback=CallbackList(callbacks),
                            progress_bar=s.progress, tb_log_name="PPO", reset_num_timesteps=prev_model is None)
            except KeyboardInterrupt:          # Ctrl-C or SIGTERM: save what was learned (below), as rl-zoo does
                interrupted = True
        seconds = time.perf_counter() - t0
        with signals_ignored():               # a second Ctrl-C must not cut the saving short
            return _save_run(s, model, hp, parts, env_kwargs, facts, timesteps, seconds, eval_cb, interrupted)
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()


def _AfterEval(on_eval):
    """An SB3 callback, run by the EvalCallback after each evaluation: ``on_eval(timesteps, success_rate)``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class AfterEval(BaseCallback):
        def _on_step(self) -> bool:
            succ = self.parent.evaluations_successes[-1] if self.parent.evaluations_successes else []
            on_eval(int(self.num_timesteps), float(np.mean(succ)) if len(succ) else float("nan"))
            return True

    return AfterEval()


def _save_run(s, model, hp, parts, env_kwargs, facts, timesteps, seconds, eval_cb, interrupted) -> TrainResult:
    """model.zip, model.json, model.npz (each atomic) and the best model's metadata; the TrainResult."""
    model_path = os.path.join(s.out, "model.zip")
    prev = read_metadata(model_path) if s.resume else None
    with atomic_path(model_path) as tmp:
        model.save(tmp)
    if prev:                                   # a resumed run: the wall-clock time of every part
        seconds += float(prev.get("train_seconds") or 0.0)
    best, last, eval_log = _eval_summary(eval_cb)
    extra = {"n_envs": parts["n_envs"], "vec_env": s.vec_env, "eval_suite": s.eval_suite,
             "target_timesteps": timesteps, "interrupted": interrupted,
             "settings": {k: getattr(s, k) for k in RESUMABLE} | {"timesteps": timesteps},
             "resumed": (prev or {}).get("resumed", 0) + 1 if s.resume else 0}
    if s.mix_env_kwargs and s.mix_envs:
        extra["mix"] = {"env_kwargs": s.mix_env_kwargs, "envs": s.mix_envs}
    if s.trained_agent:
        ta = read_metadata(s.trained_agent) or {}
        extra["trained_agent"] = {"path": s.trained_agent, "env_kwargs": ta.get("env_kwargs"),
                                  "timesteps": ta.get("timesteps"), "train_seconds": ta.get("train_seconds")}
    meta = model_metadata(s.env_id, env_kwargs, facts, hp, s.seed, model.num_timesteps, seconds,
                          extra={**extra, "best_eval_success": best, "last_eval_success": last})
    mpath = write_metadata(model_path, meta)
    _export(model_path)
    best_zip = os.path.join(s.out, "best", "best_model.zip")
    if eval_cb is not None and os.path.isfile(best_zip):
        write_metadata(best_zip, {**meta, "checkpoint": "best"})
        _export(best_zip)
    return TrainResult(model_path, mpath, int(model.num_timesteps), seconds, model.num_timesteps / max(seconds, 1e-9),
                       best, last, eval_log, meta, interrupted)


def resume_settings(run: str, timesteps: int | None = None, progress: bool = True) -> TrainSettings:
    """The settings of the run in folder ``run`` (its ``model.json``), to continue it (``gsj train --resume``).

    Parameters
    ----------
    run : str
        A run folder written by :func:`train` (``model.zip`` and ``model.json``).
    timesteps : int, optional
        The new total of env steps (default the run's own target).
    progress : bool, default True

    Returns
    -------
    TrainSettings
        With ``out`` and ``resume`` set to ``run``.

    Raises
    ------
    UserError
        When ``run`` is not such a folder, or its metadata has no ``settings`` (trained before
        ``--resume`` existed: ``-i/--trained-agent`` warm-starts from it instead).
    """
    run_model(run)
    meta = read_metadata(os.path.join(run, "model.zip"))
    if not meta:
        raise UserError(f"--resume {run}: no model.json beside model.zip (needed to continue the run)")
    settings = meta.get("settings")
    if not isinstance(settings, dict) or set(settings) - set(RESUMABLE):
        raise UserError(f"--resume {run}: model.json holds no resumable settings (a run of an older gsj; "
                        "use -i/--trained-agent to warm-start from it)")
    env_kwargs = settings.get("env_kwargs") or {}
    if isinstance(env_kwargs.get("chain"), dict):        # an --arm run: the arm as its to_dict()
        try:
            settings = {**settings, "env_kwargs": {**env_kwargs, "chain": Chain.from_dict(env_kwargs["chain"])}}
        except ValueError as exc:
            raise UserError(f"--resume {run}: the arm in model.json: {exc}") from None
    out = TrainSettings(**settings, out=run, resume=run, progress=progress)
    if timesteps is not None:
        out.timesteps = timesteps
    return out


def _warm_start(model, path: str) -> None:
    """Continue from a trained agent (rl-zoo's ``-i/--trained-agent``): its policy weights (and optimizer
    state) are loaded into ``model``, built with this run's hyperparameters; the observation and action
    spaces must agree. A curriculum from wide to tight tunnels is two runs: the ``train`` family, then
    ``--env-kwargs family:hard -i first/model.zip`` (docs/training.md)."""
    if not os.path.isfile(path):
        raise UserError(f"--trained-agent: no such file: {path}")
    import zipfile

    from stable_baselines3 import PPO

    try:
        old = PPO.load(path, device="cpu")
    except (zipfile.BadZipFile, ValueError, KeyError, RuntimeError) as exc:
        raise UserError(f"--trained-agent {path}: not a loadable PPO model ({exc})") from None
    if old.observation_space.shape != model.observation_space.shape or old.action_space.shape != model.action_space.shape:
        raise UserError(f"--trained-agent {path}: trained on observations {old.observation_space.shape} / actions "
                        f"{old.action_space.shape}, this env has {model.observation_space.shape} / {model.action_space.shape}")
    try:
        model.set_parameters(path, exact_match=True, device="cpu")
    except (ValueError, RuntimeError) as exc:
        raise UserError(f"--trained-agent {path}: its network does not match policy_kwargs ({exc})") from None


def _export(model_path: str) -> str:
    """model.npz beside model.zip: the numpy weights the policy planners load without torch."""
    return export_numpy(model_path)


def ship(model_path: str, dest: str) -> list[str]:
    """Copy ``model.zip`` with its ``.json`` and ``.npz`` (e.g. to the shipped ``agents/models/tunnelreach_ppo.zip``).

    Parameters
    ----------
    model_path : str
    dest : str
        A path ending in ``.zip``.

    Returns
    -------
    list of str
        The written paths.

    Raises
    ------
    UserError
        When ``dest`` does not end in ``.zip``.
    """
    if not dest.endswith(".zip"):
        raise UserError(f"--export: expected a path ending in .zip, got {dest!r}")
    os.makedirs(os.path.dirname(os.path.abspath(dest)), exist_ok=True)
    src_root, dst_root = model_path[:-4], dest[:-4]
    written = []
    for ext in (".zip", ".json", ".npz"):
        if os.path.isfile(src_root + ext):
            copy_atomic(src_root + ext, dst_root + ext)
            written.append(dst_root + ext)
    return written


def suite_size(env: gym.Env, suite: str) -> int:
    """The number of worlds of an evaluation suite, as the env draws them.

    One episode per world: an EvalCallback with this many episodes on an env made with
    ``suite_order="cycle"`` scores every world of the suite once.

    Parameters
    ----------
    env : gymnasium.Env
        A gsj env (wrapped or not); ``gsj/TunnelPath-v0`` draws from ``gsj_env.worlds.path_suite``, the
        others from ``gsj_env.worlds.suite``.
    suite : str
        The suite name (``gsj_env.worlds.SUITES`` / ``PATH_SUITES``).

    Returns
    -------
    int

    Raises
    ------
    ValueError
        For an unknown suite name.
    """
    worlds = gsj_env.worlds.path_suite if isinstance(env.unwrapped, TunnelPathEnv) else gsj_env.worlds.suite
    return len(worlds(suite, env.unwrapped.chain))


def _eval_summary(eval_cb):
    """(best success rate, last success rate, evaluations.npz path) of an EvalCallback."""
    if eval_cb is None:
        return None, None, None
    succ = eval_cb.evaluations_successes
    rates = [float(np.mean(x)) for x in succ if len(x)]
    log = os.path.join(eval_cb.log_path + ".npz") if eval_cb.log_path else None
    if not rates:
        return None, None, log
    return max(rates), rates[-1], log
