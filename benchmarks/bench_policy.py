"""Decision time of the learned policy (not a test): numpy MLP vs torch for one observation, and the
``policy`` planner's time per target (observation rays + last-link query + MLP + placement) on held-out
targets.

    .venv/bin/python benchmarks/bench_policy.py [--model agents/models/tunnelreach_ppo.zip] [--targets 50]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default=None)
    ap.add_argument("--targets", type=int, default=50)
    ap.add_argument("--calls", type=int, default=2000)
    args = ap.parse_args(argv)

    import torch
    from stable_baselines3 import PPO

    from agents.model import default_model_path, load_policy

    torch.set_num_threads(1)
    path = args.model or default_model_path()
    pol = load_policy(path)
    model = PPO.load(path, device="cpu")
    obs = np.random.default_rng(0).uniform(0, 1, size=(args.calls, pol.obs_dim)).astype(np.float32)
    t0 = time.perf_counter()
    for o in obs:
        pol.act(o)
    t_np = (time.perf_counter() - t0) / args.calls * 1e6
    t0 = time.perf_counter()
    for o in obs:
        model.predict(o, deterministic=True)
    t_sb3 = (time.perf_counter() - t0) / args.calls * 1e6
    with torch.no_grad():
        t0 = time.perf_counter()
        for o in obs:
            model.policy._predict(torch.as_tensor(o)[None], deterministic=True)
        t_th = (time.perf_counter() - t0) / args.calls * 1e6
    print(f"one observation ({pol.obs_dim} values), MLP {[W.shape[0] for W, _ in pol.pi]}:")
    print(f"  numpy          {t_np:8.1f} us/call")
    print(f"  torch (no_grad){t_th:8.1f} us/call")
    print(f"  SB3 predict    {t_sb3:8.1f} us/call")

    from gsj_env import Problem, worlds

    from agents.planners import make_planner

    planner = make_planner("policy", model=path)
    ms, ok = [], 0
    for w in worlds.suite("heldout")[: args.targets]:
        with Problem(w) as prob:
            planner.plan(prob, seed=0)            # warm (tip clearance, probe)
            r = planner.plan(prob, seed=0)
            ms.append(r.solve_ms)
            ok += r.success
    ms = np.array(ms)
    print(f"policy planner on {len(ms)} heldout targets: success {ok / len(ms):.0%}, decision "
          f"mean {ms.mean():.3f} ms, median {np.median(ms):.3f} ms, max {ms.max():.3f} ms per target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
