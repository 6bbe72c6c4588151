"""Decision time of the learned policy (not a test): numpy MLP vs torch for one observation, one section of
the policy's compiled arm taken apart (the network, its hidden layers in float64 and, for comparison, in
float32 and compiled by numba, the 256 x 256 product alone, the compiled step with its checks, the compiled
observation), and the ``policy`` planner's time per target on held-out targets.

    .venv/bin/python benchmarks/bench_policy.py [--model agents/models/tunnelreach_ppo.zip] [--targets 50]
    .venv/bin/python benchmarks/bench_policy.py --model agents/models/tunnelreach_ppo_arms.zip --arm examples/arms/snake8.json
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
    ap.add_argument("--arm", default=None, help="an arm file (default the paper's arm)")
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

    from gsj_core import Chain
    from gsj_env import Problem, worlds

    from agents.evaluate import one_blas_thread
    from agents.planners import make_planner

    chain = Chain.from_file(args.arm) if args.arm else None
    suite = worlds.suite("heldout", chain=chain)
    with one_blas_thread(), Problem(suite[0], chain) as prob:
        section_parts(make_planner("policy", model=path), prob, args.calls)

    planner = make_planner("policy", model=path)
    ms, ok = [], 0
    for w in suite[: args.targets]:
        with Problem(w, chain) as prob:
            planner.plan(prob, seed=0)            # warm (tip clearance, probe)
            r = planner.plan(prob, seed=0)
            ms.append(r.solve_ms)
            ok += r.success
    ms = np.array(ms)
    print(f"policy planner on {len(ms)} heldout targets: success {ok / len(ms):.0%}, decision "
          f"mean {ms.mean():.3f} ms, median {np.median(ms):.3f} ms, max {ms.max():.3f} ms per target")
    return 0


def _per_call(fn, calls: int) -> float:
    """Mean microseconds of ``fn()`` over ``calls`` calls (after one)."""
    fn()
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - t0) / calls * 1e6


def section_parts(planner, prob, calls: int) -> None:
    """Print one section of the policy's compiled arm taken apart, on the first section of ``prob``."""
    planner.check_problem(prob)
    pol, walk = planner.policy, planner.observer.walk(prob)
    if walk is None:
        print("(this world has no compiled walk: its walls are not boxes only)")
        return
    J, s = prob.start(), prob.sections[0]
    obs, ok, row = walk.observe(s, J)
    x = obs.astype(np.float64)
    a = pol.act(x)
    hidden = [(W.T.copy(), b) for W, b in pol.pi]
    hidden32 = [(W.astype(np.float32), b.astype(np.float32)) for W, b in hidden]
    x32 = x.astype(np.float32)

    def layers(params, v):
        for W, b in params:
            v = np.tanh(v @ W + b)
        return v

    h = layers(hidden[:1], x)
    big = [W for W, _ in hidden if W.shape[0] == W.shape[1]]
    parts = {"network (policy.act)": lambda: pol.act(x), "  its hidden layers, float64": lambda: layers(hidden, x),
             "  the same in float32": lambda: layers(hidden32, x32)}
    if big:
        parts[f"  one {big[0].shape[0]} x {big[0].shape[1]} product"] = lambda: h @ big[0]
    nb_layers = _numba_layers()
    W0, b0 = hidden[0]
    W1, b1 = hidden[1] if len(hidden) > 1 else hidden[0]
    if len(hidden) == 2:
        parts["  the same compiled (numba: np.dot, np.tanh)"] = lambda: nb_layers(x, W0, b0, W1, b1)
    parts["compiled step (placement, checks, next observation)"] = lambda: walk.step(s, J, row, a, collide=True, box=True)
    parts["  compiled observation alone"] = lambda: walk.observe(s, J)
    print(f"one section of the policy's compiled arm (n = {prob.chain.n}, section {s}):")
    for name, fn in parts.items():
        print(f"  {name:54s} {_per_call(fn, calls):7.1f} us/call")
    if len(hidden) == 2:
        X = np.random.default_rng(1).uniform(-1, 1, (200, x.shape[0]))
        same = sum(bool(np.array_equal(nb_layers(v, W0, b0, W1, b1), layers(hidden, v))) for v in X)
        z = np.random.default_rng(2).normal(0, 2, 100000)
        print(f"  numba's hidden layers equal numpy's to the bit on {same} of 200 random observations "
              f"(np.dot's sums; np.tanh equal on {np.mean(_numba_tanh()(z) == np.tanh(z)):.0%} of 100,000 values)")


def _numba_layers():
    """Two tanh layers compiled by numba (np.dot and np.tanh inside the kernel), for comparison."""
    from numba import njit

    @njit(cache=False)
    def f(v, W0, b0, W1, b1):
        h = np.tanh(np.dot(v, W0) + b0)
        return np.tanh(np.dot(h, W1) + b1)

    return f


def _numba_tanh():
    from numba import njit

    @njit(cache=False)
    def f(z):
        return np.tanh(z)

    return f


if __name__ == "__main__":
    raise SystemExit(main())
