"""What a new arm costs the training env (``arms=``): its Eq. (11) bounds (gsj_env.chainconsts.
ChainConstants, i.e. gsj_core.distance_bounds) and one procedural world built around its witness.

    .venv/bin/python benchmarks/bench_arms.py [--arms 12] [--seed 0]

Draws ``--arms`` arms from gsj_env.ArmSampler() (issue 11's ranges) and prints, per arm, n and the
seconds of each; then the medians.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", type=int, default=12)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    from gsj_env import ArmSampler, worlds
    from gsj_env.chainconsts import ChainConstants

    rng = np.random.default_rng(args.seed)
    sampler = ArmSampler()
    cs, ws = [], []
    for k in range(args.arms):
        chain = sampler.sample(rng)
        t0 = time.perf_counter()
        ChainConstants(chain)
        t1 = time.perf_counter()
        worlds.generate("train", k, "train", chain)
        t2 = time.perf_counter()
        cs.append(t1 - t0)
        ws.append(t2 - t1)
        print(f"arm {k}: n {chain.n:2d}, constants {t1 - t0:.3f} s, one world {t2 - t1:.3f} s", flush=True)
    print(f"median: constants {statistics.median(cs):.3f} s, one world {statistics.median(ws):.3f} s")


if __name__ == "__main__":
    main()
