"""``gsj tune``: a Ray Tune sweep over the PPO hyperparameters and env settings of an rl-zoo YAML.

Each trial is a ``gsj train`` scored on the validation suite; ASHA stops the weaker trials early;
``--resume`` continues an interrupted sweep; the best settings are written as a YAML that ``gsj train
--conf-file`` reads as it is. Needs the ``[ray]`` extra. The search space: ``search_space`` in the YAML's
entry and/or ``--search KEY:DIST`` (agents.tune, docs/training.md).

    gsj tune --search "learning_rate:loguniform(1e-4,1e-3)" "n_steps:choice([128,256])" \\
             --num-samples 8 -n 200000 --eval-freq 50000 --out runs/tune/lr
    gsj train --conf-file runs/tune/lr/best.yml
"""

from __future__ import annotations

import argparse
import sys

from .cli_args import int_arg

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``tune`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("tune", help="sweep PPO hyperparameters with Ray Tune (ASHA; the [ray] extra)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env", default=None, help="gsj/TunnelReach-v0 (default) or gsj/TunnelPath-v0")
    p.add_argument("--conf-file", default=None,
                   help="rl-zoo YAML, optionally with a search_space mapping in the env's entry "
                        "(default agents/hyperparams/tune_ppo.yml: the shipped recipe and a search space)")
    p.add_argument("--search", nargs="+", default=None, metavar="KEY:DIST",
                   help="e.g. learning_rate:loguniform(1e-4,1e-3) n_steps:choice([128,256]) "
                        "env_kwargs.refresh_every:choice([500,1000]); DIST: uniform, loguniform, quniform, "
                        "randint, choice, grid")
    p.add_argument("--num-samples", default="4", metavar="N", help="trials (per grid point) (default 4)")
    p.add_argument("-n", "--n-timesteps", default=None, metavar="N", help="env steps per trial (default: the YAML's)")
    p.add_argument("--eval-freq", default="10000", metavar="N",
                   help="evaluate (and report) every N env steps of a trial (default 10000)")
    p.add_argument("--eval-suite", default=None, help="suite that scores the trials (default validation)")
    p.add_argument("--eval-episodes", default=None, metavar="N", help="episodes per evaluation (default: the whole suite)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of every trial (default 0)")
    p.add_argument("--scheduler", default="asha", choices=["asha", "fifo"], help="asha (default) or fifo")
    p.add_argument("--grace-period", default=None, metavar="N", help="ASHA's first rung in env steps (default --eval-freq)")
    p.add_argument("--reduction-factor", default="2", metavar="N", help="ASHA's reduction factor (default 2)")
    p.add_argument("--out", default="runs/tune/sweep", help="the sweep's folder (default runs/tune/sweep)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    p.add_argument("--best", default=None, metavar="FILE.yml", help="where to write the best settings (default OUT/best.yml)")
    p.add_argument("--ray", default=None, metavar="ADDRESS|local", help="Ray cluster address (default: start a Ray here)")
    p.add_argument("--cpus-per-trial", default="1", metavar="C", help="CPUs a trial reserves (default 1)")
    p.add_argument("--max-concurrent", default="0", metavar="N", help="trials at once (default 0: as the CPUs allow)")
    p.add_argument("-v", "--verbose", default="0", metavar="V", help="Tune's verbosity 0-3 (default 0)")
    p.set_defaults(func=run)


def _float_arg(value, name: str) -> float:
    from .errors import UserError

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UserError(f"{name}: expected a number, got {value!r}") from None
    if not v > 0:
        raise UserError(f"{name}: expected a number > 0, got {value!r}")
    return v


def run(args) -> int:
    """Run the sweep; print the results table and where the best YAML went.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0.

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    from .tune import TuneSettings, print_results, tune_sweep

    opt = lambda v, name, low=1: int_arg(v, name, minimum=low) if v is not None else None  # noqa: E731
    s = TuneSettings(
        conf_file=args.conf_file, env_id=args.env, search=list(args.search or []),
        num_samples=int_arg(args.num_samples, "--num-samples", 1), timesteps=opt(args.n_timesteps, "--n-timesteps"),
        eval_freq=int_arg(args.eval_freq, "--eval-freq", 1), eval_suite=args.eval_suite,
        eval_episodes=opt(args.eval_episodes, "--eval-episodes"), seed=int_arg(args.seed, "--seed"),
        scheduler=args.scheduler, grace_period=opt(args.grace_period, "--grace-period"),
        reduction_factor=int_arg(args.reduction_factor, "--reduction-factor", 2), out=args.out, resume=args.resume,
        best_yaml=args.best, ray=args.ray, cpus_per_trial=_float_arg(args.cpus_per_trial, "--cpus-per-trial"),
        max_concurrent=int_arg(args.max_concurrent, "--max-concurrent"), verbose=int_arg(args.verbose, "--verbose"))
    res = tune_sweep(s)
    print_results(res)
    if res.unfinished:
        print(f"the sweep was interrupted: {res.unfinished} trial(s) unfinished, the best YAML is of the trials so far; "
              f"gsj tune --out {res.experiment} --resume continues it", file=sys.stderr)
    print(f"best: {res.best_yaml}  (gsj train --conf-file {res.best_yaml})")
    return 0
