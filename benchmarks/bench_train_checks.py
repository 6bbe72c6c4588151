"""What checking ``gsj train``'s env kwargs before the first step costs: one ``make_env`` + ``close`` of
gsj/TunnelReach-v0 (``agents.train.train`` builds one per kwargs set: training, mixed sub-envs, eval env).

    .venv/bin/python benchmarks/bench_train_checks.py --repeat 5
"""

from __future__ import annotations

import argparse
import statistics
import time

from agents.train import make_env


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    ts = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        make_env("gsj/TunnelReach-v0", {}).close()
        ts.append(time.perf_counter() - t0)
    print(f"make_env + close: median {statistics.median(ts):.3f} s over {args.repeat}")


if __name__ == "__main__":
    main()
