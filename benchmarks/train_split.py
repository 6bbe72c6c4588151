"""Where PPO's training time goes: collecting rollouts (env steps + the policy's forward passes) against
the update (``PPO.train``), measured in one process on the env gsj train builds.

    .venv/bin/python benchmarks/train_split.py --env-kwargs arms:mixed --hyperparams n_epochs:5 batch_size:512
    .venv/bin/python benchmarks/train_split.py --iterations 6 --warmup 2

Prints per iteration (one rollout of n_steps x n_envs, then one update) the seconds of each and the
medians. The first ``--warmup`` iterations (world generation of the first pools) are reported apart.
"""

from __future__ import annotations

import argparse
import statistics
import time


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="gsj/TunnelReach-v0")
    ap.add_argument("--env-kwargs", nargs="*", default=[])
    ap.add_argument("--hyperparams", nargs="*", default=[])
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.utils import configure_logger

    from agents.cli_args import parse_key_values
    from agents.train import make_training_env
    from agents.zoo import load_hyperparams, split_hyperparams

    torch.set_num_threads(1)
    hp = load_hyperparams(args.env, overrides=parse_key_values(args.hyperparams, "--hyperparams"))
    parts = split_hyperparams(hp)
    ekw = {**parts["env_kwargs"], **parse_key_values(args.env_kwargs, "--env-kwargs")}
    venv = make_training_env(args.env, parts["n_envs"], args.seed, ekw)
    model = PPO(env=venv, seed=args.seed, device="cpu", verbose=0, **parts["model"])
    model._setup_learn(total_timesteps=10 ** 9, callback=None)
    model.set_logger(configure_logger(0, None, "", False))
    cb = CallbackList([])
    cb.init_callback(model)
    rows = []
    for it in range(args.warmup + args.iterations):
        t0 = time.perf_counter()
        model.collect_rollouts(model.env, cb, model.rollout_buffer, n_rollout_steps=model.n_steps)
        t1 = time.perf_counter()
        model.train()
        t2 = time.perf_counter()
        steps = model.n_steps * model.n_envs
        rows.append((t1 - t0, t2 - t1))
        tag = "warm-up" if it < args.warmup else ""
        print(f"iteration {it}: rollout {t1 - t0:.2f} s ({steps / (t1 - t0):.0f} steps/s), update {t2 - t1:.2f} s {tag}",
              flush=True)
    r = [x for x, _ in rows[args.warmup:]]
    u = [y for _, y in rows[args.warmup:]]
    steps = model.n_steps * model.n_envs
    print(f"median rollout {statistics.median(r):.2f} s, update {statistics.median(u):.2f} s per {steps} steps: "
          f"{steps / (statistics.median(r) + statistics.median(u)):.0f} steps/s overall, update "
          f"{100 * statistics.median(u) / (statistics.median(r) + statistics.median(u)):.0f}% of the time")
    venv.close()


if __name__ == "__main__":
    main()
