"""``gsj train``: PPO (Stable-Baselines3, CPU) on ``gsj/TunnelReach-v0`` or ``gsj/TunnelPath-v0``.

Flags follow rl-baselines3-zoo's ``train.py`` where they overlap (``--algo``, ``--env``,
``-n/--n-timesteps``, ``--eval-freq``, ``--save-freq``, ``--seed``, ``-f/--log-folder``,
``--tensorboard-log``, ``--progress``, ``--conf-file``, ``--hyperparams``, ``--env-kwargs``,
``--vec-env``, ``--device``), plus ``--out DIR`` (the run folder) and ``--export FILE.zip`` (copy the
final model with its metadata, e.g. to ``agents/models/tunnelreach_ppo.zip``, the shipped policy).

    gsj train --env gsj/TunnelReach-v0 --seed 0 -n 1000000 --export agents/models/tunnelreach_ppo.zip
    gsj train --arm examples/arms/snake8.json -n 200000 --out runs/snake8

``--arm FILE`` trains for the user's arm (docs/arms.md): the training worlds and the evaluation suite are
built around witnesses of that arm (the env kwarg ``chain``); without it, the paper's 5-joint arm.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from .cli_args import add_arm_argument, check_writable, load_arm, parse_key_values
from .errors import EXIT_INTERRUPTED, UserError

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``train`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("train", help="train PPO on a gsj environment (rl-zoo style flags)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", default="ppo", help="only ppo (default)")
    p.add_argument("--env", default=None, help="gsj/TunnelReach-v0 (default: agents.train.DEFAULT_ENV) or gsj/TunnelPath-v0")
    p.add_argument("-n", "--n-timesteps", type=int, default=-1, help="total env steps (default: the YAML's n_timesteps)")
    add_arm_argument(p)
    p.add_argument("--conf-file", default=None, help="hyperparameters YAML, rl-zoo format (default agents/hyperparams/ppo.yml)")
    p.add_argument("--hyperparams", nargs="+", default=None, metavar="KEY:VALUE", help="override hyperparameters, e.g. n_envs:4 learning_rate:lin_3e-4")
    p.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY:VALUE", help="override env kwargs, e.g. family:hard")
    p.add_argument("-i", "--trained-agent", default=None, metavar="MODEL.zip", help="continue from this model (curriculum: train family, then hard)")
    p.add_argument("--mix-env-kwargs", nargs="+", default=None, metavar="KEY:VALUE", help="env kwargs of the last --mix-envs sub-envs (e.g. family:hard)")
    p.add_argument("--mix-envs", type=int, default=0, help="how many sub-envs use --mix-env-kwargs (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the model, the sub-envs (seed+rank) and the eval env (default 0)")
    p.add_argument("--eval-freq", type=int, default=50_000, help="evaluate on the held-out suite every N env steps (<= 0: never; default 50000)")
    p.add_argument("--eval-episodes", type=int, default=None, help="episodes per evaluation (default: the whole suite)")
    p.add_argument("--eval-suite", default=None, help="suite of the EvalCallback and of best/ ('' for none; default agents.train.EVAL_SUITE, validation: never drawn in training, disjoint from the heldout test suite)")
    p.add_argument("--eval-env-kwargs", nargs="+", default=None, metavar="KEY:VALUE",
                   help="env kwargs of the evaluation env only (e.g. max_joint_step:0.0873 for gsj/TunnelPath-v0)")
    p.add_argument("--save-freq", type=int, default=-1, help="checkpoint every N env steps (<= 0: no checkpoints)")
    p.add_argument("-f", "--log-folder", default="runs", help="root of run folders when --out is not given (default runs)")
    p.add_argument("--out", default=None, help="run folder (default LOG_FOLDER/ppo/<env>_<seed>)")
    p.add_argument("--resume", default=None, metavar="RUN",
                   help="continue the run in folder RUN (its model.zip, optimizer state and step count; the other "
                        "settings from its model.json; -n sets a new total) - e.g. after Ctrl-C, which saves the model")
    p.add_argument("--export", default=None, metavar="FILE.zip", help="also copy the final model (+ .json, .npz) here")
    p.add_argument("-tb", "--tensorboard-log", default=None, help="TensorBoard folder (default OUT/tb)")
    p.add_argument("--no-tensorboard", action="store_true", help="write no TensorBoard logs")
    p.add_argument("--progress", dest="progress", action="store_true", default=True, help="progress bar (default on)")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    p.add_argument("--vec-env", default="dummy", choices=["dummy", "subproc"], help="DummyVecEnv (default) or SubprocVecEnv")
    p.add_argument("--device", default="cpu", help="only cpu")
    p.add_argument("-v", "--verbose", type=int, default=0, help="SB3 verbosity (default 0)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Train PPO as the flags say; print the summary, copy the model when ``--export`` is given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0, or 130 when Ctrl-C / SIGTERM stopped the training (the model is saved; ``--resume`` continues).

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    from .train import DEFAULT_ENV, EVAL_SUITE, TrainSettings, resume_settings, train

    arm = load_arm(args.arm)
    env_kwargs = parse_key_values(args.env_kwargs, "--env-kwargs")
    if arm is not None:
        if "chain" in env_kwargs:
            raise UserError("--env-kwargs: chain is set by --arm; give one of them")
        env_kwargs["chain"] = arm
    if args.algo.lower() != "ppo":
        raise UserError(f"--algo: only ppo is supported, got {args.algo!r}")
    if args.n_timesteps == 0 or args.n_timesteps < -1:
        raise UserError(f"--n-timesteps: expected a positive integer, got {args.n_timesteps}")
    if args.seed < 0:
        raise UserError(f"--seed: expected a non-negative integer, got {args.seed}")
    if args.export is not None:                 # checked before the training, not after it
        if not args.export.endswith(".zip"):
            raise UserError(f"--export: expected a path ending in .zip, got {args.export!r}")
        check_writable(args.export, "--export")
    if args.resume is not None:
        settings = resume_settings(args.resume, None if args.n_timesteps < 0 else args.n_timesteps, args.progress)
        t0 = time.perf_counter()
        return _report(train(settings), settings, args.export, t0)
    env_id = args.env if args.env is not None else DEFAULT_ENV
    eval_suite = args.eval_suite if args.eval_suite is not None else EVAL_SUITE
    stem = "" if arm is None else os.path.splitext(os.path.basename(args.arm))[0] + "_"
    out = args.out or os.path.join(args.log_folder, "ppo", f"{env_id.replace('/', '-')}_{stem}{args.seed}")
    settings = TrainSettings(
        env_id=env_id, timesteps=None if args.n_timesteps < 0 else args.n_timesteps, seed=args.seed, out=out,
        conf_file=args.conf_file, hyperparams=parse_key_values(args.hyperparams, "--hyperparams"),
        env_kwargs=env_kwargs, eval_freq=args.eval_freq,
        eval_suite=eval_suite or None, eval_episodes=args.eval_episodes,
        eval_env_kwargs=parse_key_values(args.eval_env_kwargs, "--eval-env-kwargs"), save_freq=args.save_freq,
        tensorboard=not args.no_tensorboard, tensorboard_log=args.tensorboard_log, progress=args.progress,
        vec_env=args.vec_env, device=args.device, verbose=args.verbose, trained_agent=args.trained_agent,
        mix_env_kwargs=parse_key_values(args.mix_env_kwargs, "--mix-env-kwargs"), mix_envs=args.mix_envs)
    t0 = time.perf_counter()
    return _report(train(settings), settings, args.export, t0)


def _report(res, settings, export, t0) -> int:
    from .train import ship

    if res.interrupted:
        print(f"interrupted at {res.timesteps:,} steps: model saved with its metadata; continue with "
              f"gsj train --resume {settings.out}", file=sys.stderr)
    print(f"trained {res.timesteps:,} steps in {res.train_seconds / 60:.1f} min ({res.steps_per_second:,.0f} steps/s)")
    if res.best_eval_success is not None:
        print(f"eval success ({settings.eval_suite}, deterministic): last {res.last_eval_success:.1%}, "
              f"best {res.best_eval_success:.1%}")
    print(f"model: {res.model_path}  (metadata {res.metadata_path})")
    if export and not res.interrupted:
        for path in ship(res.model_path, export):
            print(f"exported: {path}")
    print(f"total {time.perf_counter() - t0:.0f} s")
    return EXIT_INTERRUPTED if res.interrupted else 0
