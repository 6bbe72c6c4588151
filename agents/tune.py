"""Hyperparameter sweeps with Ray Tune (the library behind ``gsj tune``).

    from agents.tune import TuneSettings, tune_sweep
    res = tune_sweep(TuneSettings(conf_file="agents/hyperparams/tune_ppo.yml", num_samples=8, timesteps=200_000,
                                  out="runs/tune/lr"))
    res.best_config, res.best_yaml      # the winning settings; a YAML ``gsj train --conf-file`` reads as it is

Each trial is one :func:`agents.train.train` (a ``gsj train``) with the base hyperparameters of the YAML
and the trial's values on top; after each evaluation on the validation suite (``--eval-freq``) it reports
``success`` (the deterministic success rate, every world of the suite once) and ``timesteps``. The ASHA
scheduler (default) stops the weaker trials at rungs of ``timesteps``; FIFO runs every trial to the end. The
trial's score is its last reported success rate (the final model's, when ``timesteps`` is a multiple
of ``eval_freq``).

The search space: a ``search_space`` mapping in the YAML's entry of the env (the rest of the entry is
rl-zoo format and is the base), and/or ``--search KEY:DIST`` on the command line (which wins). A KEY is a
hyperparameter of the entry (:data:`agents.zoo.PPO_KEYS` / ``ZOO_KEYS``) or ``env_kwargs.NAME``. A DIST is
one of :data:`DISTRIBUTIONS`, with Python literals as arguments::

    gsj/TunnelReach-v0:
      n_envs: 8
      learning_rate: !!float 3e-4
      ...
      search_space:
        learning_rate: loguniform(1e-4, 1e-3)
        n_steps: choice([128, 256])
        env_kwargs.refresh_every: choice([500, 1000, 4000])

The best settings are written as the YAML's entry (without ``search_space``) with the best trial's values
in place: ``gsj train --conf-file best.yml`` reads it as it is. Resuming (``resume=True``) continues an
interrupted sweep from its folder: finished trials are kept, unfinished ones start again.
"""

from __future__ import annotations

import ast
import copy
import json
import math
import os
import re
from dataclasses import dataclass, field

import yaml

from gsj_core.atomic import write_json_atomic, write_text_atomic

from .errors import UserError
from .runs import handlers_kept
from .zoo import PPO_KEYS, ZOO_KEYS

__all__ = ["DEFAULT_TUNE_CONF", "DISTRIBUTIONS", "SEARCH_KEY", "parse_distribution", "parse_search_space", "split_config",
           "TuneSettings", "TuneResult", "load_tune_conf", "best_entry", "write_best_yaml", "tune_sweep", "print_results"]

#: the distributions of a search space: name -> (argument description, ray.tune function name)
DISTRIBUTIONS = {
    "uniform": ("LOW, HIGH", "uniform"),
    "loguniform": ("LOW, HIGH (> 0)", "loguniform"),
    "quniform": ("LOW, HIGH, Q", "quniform"),
    "randint": ("LOW, HIGH (integers, HIGH excluded)", "randint"),
    "choice": ("[A, B, ...]", "choice"),
    "grid": ("[A, B, ...] (every value, num_samples times each)", "grid_search"),
}
def DEFAULT_TUNE_CONF() -> str:
    """Path of the shipped sweep ``agents/hyperparams/tune_ppo.yml`` (the shipped recipe and a search space)."""
    from importlib import resources

    return str(resources.files("agents").joinpath("hyperparams", "tune_ppo.yml"))


#: the key of a YAML entry holding its search space
SEARCH_KEY = "search_space"
_ENV_PREFIX = "env_kwargs."
_DIST = re.compile(r"^\s*([a-z_]+)\s*\((.*)\)\s*$", re.S)


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def parse_distribution(text, where: str) -> tuple:
    """One distribution of a search space, ``NAME(ARGS)``.

    Parameters
    ----------
    text : str
        E.g. ``loguniform(1e-4, 1e-3)``, ``choice([128, 256])``, ``choice(['train', 'hard'])``.
    where : str
        Where it was given (``--search learning_rate``), for the error.

    Returns
    -------
    tuple
        ``(name, args)``: a key of :data:`DISTRIBUTIONS` and its arguments (a list).

    Raises
    ------
    UserError
        Naming ``where``: an unknown name, arguments that are not Python literals, or out of their domain.
    """
    m = _DIST.match(text) if isinstance(text, str) else None
    known = ", ".join(f"{k}({v[0]})" for k, v in DISTRIBUTIONS.items())
    if m is None or m.group(1) not in DISTRIBUTIONS:
        raise UserError(f"{where}: expected a distribution NAME(ARGS), one of {known}; got {text!r}")
    name, inner = m.group(1), m.group(2)
    try:
        args = ast.literal_eval(f"[{inner}]")
    except (ValueError, SyntaxError):
        raise UserError(f"{where}: the arguments of {name} must be Python literals, got ({inner})") from None
    bad = f"{where}: {name} expects {DISTRIBUTIONS[name][0]}, got ({inner})"
    if name in ("choice", "grid"):
        if len(args) != 1 or not isinstance(args[0], list) or not args[0]:
            raise UserError(bad)
        return name, [list(args[0])]
    if name == "quniform":
        if len(args) != 3 or not all(map(_number, args)) or not args[0] < args[1] or args[2] <= 0:
            raise UserError(bad)
    elif len(args) != 2 or not all(map(_number, args)) or not args[0] < args[1]:
        raise UserError(bad)
    if name == "loguniform" and args[0] <= 0:
        raise UserError(bad)
    if name == "randint" and not all(isinstance(a, int) for a in args):
        raise UserError(bad)
    return name, [float(a) for a in args] if name != "randint" else list(args)


def _check_key(key, where: str) -> str:
    if not isinstance(key, str) or not key:
        raise UserError(f"{where}: expected a hyperparameter name or env_kwargs.NAME, got {key!r}")
    if key.startswith(_ENV_PREFIX):
        if not key[len(_ENV_PREFIX):]:
            raise UserError(f"{where}: expected env_kwargs.NAME, got {key!r}")
        return key
    if key == SEARCH_KEY or (key not in PPO_KEYS and key not in ZOO_KEYS) or key == "env_kwargs":
        raise UserError(f"{where}: {key!r} is not a hyperparameter (known: {', '.join(sorted(PPO_KEYS | ZOO_KEYS))}, "
                        f"or env_kwargs.NAME)")
    return key


def parse_search_space(yaml_space=None, items=None, flag: str = "--search") -> dict:
    """The search space of a sweep: the YAML's ``search_space`` mapping, then ``--search`` items on top.

    Parameters
    ----------
    yaml_space : dict, optional
        KEY -> ``NAME(ARGS)`` (the YAML's ``search_space``).
    items : list of str, optional
        ``KEY:NAME(ARGS)`` (the command line).
    flag : str, default "--search"
        The flag, for the error.

    Returns
    -------
    dict
        KEY -> ``(name, args)`` (:func:`parse_distribution`).

    Raises
    ------
    UserError
        For a malformed item, an unknown key, a bad distribution or an empty space.
    """
    space = {}
    if yaml_space is not None and not isinstance(yaml_space, dict):
        raise UserError(f"--conf-file: {SEARCH_KEY} must be a mapping of KEY: NAME(ARGS)")
    for key, text in (yaml_space or {}).items():
        space[_check_key(key, f"--conf-file {SEARCH_KEY}")] = parse_distribution(text, f"--conf-file {SEARCH_KEY}.{key}")
    for item in items or []:
        key, sep, text = str(item).partition(":")
        if not sep:
            raise UserError(f"{flag}: expected KEY:NAME(ARGS), e.g. learning_rate:loguniform(1e-4,1e-3), got {item!r}")
        key = _check_key(key.strip(), f"{flag} {item}")
        space[key] = parse_distribution(text, f"{flag} {key}")
    if not space:
        raise UserError(f"{flag}: the search space is empty (give {SEARCH_KEY} in the YAML or {flag} KEY:NAME(ARGS))")
    return space


def split_config(config: dict) -> tuple:
    """A trial's values as ``(hyperparams, env_kwargs)`` overrides of :class:`agents.train.TrainSettings`.

    Parameters
    ----------
    config : dict
        KEY -> value, keys as in :func:`parse_search_space`.

    Returns
    -------
    tuple of dict
    """
    hp = {k: v for k, v in config.items() if not k.startswith(_ENV_PREFIX)}
    ekw = {k[len(_ENV_PREFIX):]: v for k, v in config.items() if k.startswith(_ENV_PREFIX)}
    return hp, ekw


def _plain(v):
    """numpy scalars (what Tune samples) as Python numbers, for YAML and the table."""
    return v.item() if hasattr(v, "item") and not isinstance(v, (list, dict, str)) else v


def load_tune_conf(conf_file: str, env_id: str) -> tuple:
    """The base entry and the YAML search space of ``env_id`` in a tune YAML (module doc).

    Parameters
    ----------
    conf_file : str
    env_id : str

    Returns
    -------
    tuple
        ``(entry, yaml_space)``: the entry without ``search_space`` (rl-zoo format) and that mapping (or None).

    Raises
    ------
    UserError
        For what :func:`agents.zoo.load_hyperparams` refuses in the base entry.
    """
    from .zoo import load_hyperparams

    if not os.path.isfile(conf_file):
        raise UserError(f"--conf-file: no such file: {conf_file}")
    try:
        with open(conf_file, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        raise UserError(f"--conf-file {conf_file}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict) or not isinstance(data.get(env_id, data.get("default")), dict):
        load_hyperparams(env_id, conf_file)          # its error names what is wrong
    entry = dict(data[env_id] if env_id in data else data["default"])
    space = entry.pop(SEARCH_KEY, None)
    return entry, space


def best_entry(entry: dict, config: dict) -> dict:
    """``entry`` (rl-zoo format) with a trial's values in place.

    Parameters
    ----------
    entry : dict
        The base entry (no ``search_space``).
    config : dict
        The trial's KEY -> value.

    Returns
    -------
    dict
    """
    out = copy.deepcopy(entry)
    hp, ekw = split_config({k: _plain(v) for k, v in config.items()})
    out.update(hp)
    if ekw:
        out["env_kwargs"] = {**(out.get("env_kwargs") or {}), **ekw}
    return out


def write_best_yaml(path: str, env_id: str, entry: dict, header: str = "") -> str:
    """Write ``{env_id: entry}`` as a YAML that ``gsj train --conf-file`` reads.

    Parameters
    ----------
    path : str
    env_id : str
    entry : dict
    header : str, optional
        Comment lines on top.

    Returns
    -------
    str
        ``path``.
    """
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    text = "".join(f"# {line}\n" for line in header.splitlines())
    write_text_atomic(path, text + yaml.safe_dump({env_id: entry}, sort_keys=False, default_flow_style=False))
    return path


@dataclass
class TuneSettings:
    """One sweep. ``timesteps``: per trial (None: the YAML's n_timesteps). ``eval_freq``: env steps between
    the trials' evaluations (their reports). ``scheduler``: "asha" | "fifo". ``grace_period``: ASHA's first
    rung in env steps (None: ``eval_freq``). ``out``: the sweep's folder (Tune's experiment). ``ray``: None or
    "local" starts a Ray here, else a cluster's address. ``search``: ``--search`` items. ``conf_file`` None:
    :func:`DEFAULT_TUNE_CONF`."""

    conf_file: str | None = None
    env_id: str | None = None
    search: list = field(default_factory=list)
    num_samples: int = 4
    timesteps: int | None = None
    eval_freq: int = 10_000
    eval_suite: str | None = None
    eval_episodes: int | None = None
    seed: int = 0
    scheduler: str = "asha"
    grace_period: int | None = None
    reduction_factor: int = 2
    out: str = "runs/tune/sweep"
    resume: bool = False
    best_yaml: str | None = None
    ray: str | None = None
    cpus_per_trial: float = 1.0
    max_concurrent: int = 0
    verbose: int = 0


@dataclass
class TuneResult:
    """What :func:`tune_sweep` returns: one row per trial (``trial``, ``status``, the searched values,
    ``timesteps``, ``success`` (last), ``best_success``; status "done", "stopped" (short of the steps: by ASHA,
    or interrupted after a report), "unfinished" (no report yet) or "error"), the best trial's config and
    score, the best YAML's path, the sweep's folder, and ``unfinished``: the trials without a report plus
    those not started (an interrupted sweep; ``resume`` continues it)."""

    rows: list
    keys: list
    best_config: dict
    best_success: float
    best_yaml: str
    experiment: str
    unfinished: int = 0


def _trial(config: dict, base: dict) -> None:
    """One trial: a :func:`agents.train.train` reporting ``success`` and ``timesteps`` after each evaluation."""
    from ray import tune

    from .train import TrainSettings, train

    hp, ekw = split_config(config)
    out = os.path.join(tune.get_context().get_trial_dir(), "train")
    train(TrainSettings(env_id=base["env_id"], timesteps=base["timesteps"], seed=base["seed"], out=out,
                        conf_file=base["conf_file"], hyperparams=hp, env_kwargs=ekw, eval_freq=base["eval_freq"],
                        eval_suite=base["eval_suite"], eval_episodes=base["eval_episodes"], tensorboard=False,
                        progress=False, on_eval=lambda ts, rate: tune.report({"success": rate, "timesteps": ts})))


def _domain(name: str, args: list):
    from ray import tune

    return getattr(tune, DISTRIBUTIONS[name][1])(*args)


def tune_sweep(s: TuneSettings) -> TuneResult:
    """Run (or resume) a sweep; write the best YAML.

    Parameters
    ----------
    s : TuneSettings

    Returns
    -------
    TuneResult

    Raises
    ------
    UserError
        For bad settings, a bad YAML or search space, a folder that holds a sweep without ``resume``, Ray
        missing or unreachable, or a sweep where no trial reported a score.
    """
    from .parallel import LOCAL_RAY, ray_connect
    from .train import DEFAULT_ENV, ENV_IDS, EVAL_SUITE
    from .zoo import load_hyperparams, split_hyperparams

    env_id = s.env_id or DEFAULT_ENV
    if env_id not in ENV_IDS:
        raise UserError(f"--env: expected one of {', '.join(ENV_IDS)}, got {env_id!r}")
    for name, v, low in (("--num-samples", s.num_samples, 1), ("--eval-freq", s.eval_freq, 1),
                         ("--reduction-factor", s.reduction_factor, 2)):
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise UserError(f"{name}: expected an integer >= {low}, got {v!r}")
    if s.scheduler not in ("asha", "fifo"):
        raise UserError(f"--scheduler: expected 'asha' or 'fifo', got {s.scheduler!r}")
    conf = os.path.abspath(s.conf_file or DEFAULT_TUNE_CONF())
    entry, yaml_space = load_tune_conf(conf, env_id)
    space = parse_search_space(yaml_space, s.search)
    out = os.path.abspath(s.out)
    _check_out(out, s.resume)
    base_yaml = write_best_yaml(os.path.join(out, "base.yml"), env_id, entry,
                                header=f"the base of the sweep {out} (from {conf}, without {SEARCH_KEY})")
    hp = load_hyperparams(env_id, base_yaml)
    timesteps = s.timesteps if s.timesteps is not None else split_hyperparams(hp)["n_timesteps"]
    if not isinstance(timesteps, int) or timesteps < 1:
        raise UserError(f"--n-timesteps: expected a positive integer, got {timesteps!r}")
    if s.eval_freq > timesteps:
        raise UserError(f"--eval-freq: {s.eval_freq} is more than the trials' {timesteps} steps: no trial would report")
    grace = s.grace_period if s.grace_period is not None else s.eval_freq
    base = {"env_id": env_id, "timesteps": timesteps, "seed": int(s.seed), "conf_file": base_yaml,
            "eval_freq": s.eval_freq, "eval_suite": s.eval_suite or EVAL_SUITE, "eval_episodes": s.eval_episodes}

    started = ray_connect(s.ray or LOCAL_RAY)
    try:
        from ray import tune
        from ray.tune.schedulers import ASHAScheduler, FIFOScheduler

        trainable = tune.with_resources(tune.with_parameters(_trial, base=base), {"cpu": s.cpus_per_trial})
        storage, name = os.path.dirname(out), os.path.basename(out)
        if s.resume:
            tuner = tune.Tuner.restore(out, trainable, resume_errored=True)
        else:
            sched = (ASHAScheduler(time_attr="timesteps", max_t=timesteps, grace_period=grace,
                                   reduction_factor=s.reduction_factor) if s.scheduler == "asha" else FIFOScheduler())
            tuner = tune.Tuner(
                trainable, param_space={k: _domain(*d) for k, d in space.items()},
                tune_config=tune.TuneConfig(metric="success", mode="max", scheduler=sched, num_samples=s.num_samples,
                                            max_concurrent_trials=s.max_concurrent or None),
                run_config=tune.RunConfig(name=name, storage_path=storage, verbose=s.verbose))
        grid = _fit(tuner)
    finally:
        if started:
            import ray

            ray.shutdown()
    return _summarize(grid, space, env_id, entry, s, out, timesteps)


def _fit(tuner):
    """``tuner.fit()``, this process' SIGINT and SIGUSR1 handlers as they were afterwards: Tune replaces them
    for the sweep (a Ctrl-C ends it with a last checkpoint) and leaves its own behind, under which a later
    Ctrl-C in this process would only log Tune's warning."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():       # Tune installs none there
        return tuner.fit()
    with handlers_kept(signal.SIGINT, *([signal.SIGUSR1] if hasattr(signal, "SIGUSR1") else [])):
        return tuner.fit()


def _check_out(out: str, resume: bool) -> None:
    """A new sweep needs a folder without one; ``resume`` needs one (Tune's ``tuner.pkl``)."""
    try:
        from ray.tune import Tuner
    except ImportError:
        raise UserError("gsj tune: Ray Tune is not installed (pip install -c constraints.txt -e \".[ray]\")") from None
    if resume and not Tuner.can_restore(out):
        raise UserError(f"--resume: {out} holds no sweep to resume")
    if not resume and os.path.exists(os.path.join(out, "tuner.pkl")):
        raise UserError(f"--out: {out} holds a sweep already (--resume to continue it, or another --out)")


def _summarize(grid, space: dict, env_id: str, entry: dict, s: TuneSettings, out: str, max_t: int) -> TuneResult:
    keys = list(space)
    rows = []
    for r in grid:
        df = r.metrics_dataframe
        scores = [] if df is None or "success" not in df else [float(x) for x in df["success"]]
        steps = int(r.metrics.get("timesteps", 0)) if r.metrics else 0
        status = "error" if r.error else ("done" if steps >= max_t else "stopped" if steps else "unfinished")
        rows.append({"trial": str((r.metrics or {}).get("trial_id") or os.path.basename(r.path or "?")),
                     "status": status, **{k: _plain(r.config.get(k)) for k in keys}, "timesteps": steps,
                     "success": scores[-1] if scores else None, "best_success": max(scores) if scores else None,
                     "config": {k: _plain(v) for k, v in r.config.items()}})
    expected = s.num_samples * math.prod(len(args[0]) for name, args in space.values() if name == "grid")
    unfinished = sum(row["status"] == "unfinished" for row in rows) + max(expected - len(rows), 0)
    scored = [row for row in rows if row["success"] is not None]
    if not scored:
        errors = [str(r.error).strip().splitlines()[-1] for r in grid if r.error]
        if errors:
            raise UserError(f"no trial reported a score; a trial failed: {errors[0]}")
        raise UserError(f"no trial reported a score{' (interrupted: --resume continues the sweep)' if unfinished else ''}")
    best = min(scored, key=lambda row: (-row["success"], -row["timesteps"], row["trial"]))
    rows.sort(key=lambda row: (row["success"] is None, -(row["success"] or 0.0), -row["timesteps"], row["trial"]))
    write_json_atomic(os.path.join(out, "results.json"), rows, indent=1)
    path = s.best_yaml or os.path.join(out, "best.yml")
    write_best_yaml(path, env_id, best_entry(entry, best["config"]),
                    header=f"best trial {best['trial']} of the sweep {out}: validation success {best['success']:.3f} "
                           f"after {best['timesteps']} steps\ngsj train --conf-file {path}")
    return TuneResult(rows, keys, best["config"], best["success"], path, out, unfinished)


def print_results(res: TuneResult, console=None) -> None:
    """The trials as a rich table, best first (also in ``OUT/results.json``).

    Parameters
    ----------
    res : TuneResult
    console : rich.console.Console, optional
        Default stdout.
    """
    from rich.console import Console
    from rich.table import Table

    if console is None:
        console = Console()
        if not console.is_terminal:                # pipes / CI: do not squeeze the table to 80 columns
            console = Console(width=max(console.width, 130))
    table = Table(title=f"sweep {res.experiment}: {len(res.rows)} trials", title_justify="left", header_style="bold")
    for col in ["trial", "status", *res.keys, "steps", "success (last)", "best"]:
        table.add_column(col, justify="left" if col in ("trial", "status") else "right", no_wrap=True)

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return "-" if v is None else str(v)

    for row in res.rows:
        pct = lambda x: "-" if x is None else f"{100 * x:.1f}%"  # noqa: E731
        table.add_row(row["trial"], row["status"], *[cell(row[k]) for k in res.keys], f"{row['timesteps']:,}",
                      pct(row["success"]), pct(row["best_success"]))
    console.print(table)
