"""gsj_core.ik's success rates and cost in this tree against another checkout, on the same targets.

    git archive REV | tar -x -C /tmp/base      # the other tree
    .venv/bin/python benchmarks/ab_ik.py --base /tmp/base [--n 5 8 12] [--targets 1000 500 300]

Targets: tool poses of random angles uniform in +-24 deg (the paper's arm for n = 5, Chain.uniform(n)
otherwise; seed 0, as bench_peers.py). One worker process per tree (each imports its own gsj_core);
the two run one after the other per n. Prints, per tree: 6-D and 5-D success, the configurations
built per target (``IKSolution.evaluations``, median and mean: the machine-independent cost) and the
wall time per target of the batched 6-D call (noisy on a shared machine).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _worker(tree: str, n: int, count: int) -> dict:
    sys.path.insert(0, tree)
    import time

    import numpy as np

    import gsj_core as gc

    chain = gc.Chain.paper() if n == 5 else gc.Chain.uniform(n)
    rng = np.random.default_rng(0)
    lim = np.deg2rad(24.0)
    beta, gamma = rng.uniform(-lim, lim, (2, count, n))
    T = gc.forward(chain, beta, gamma)[:, -1]
    gc.ik(chain, T[:2], seed=0)                      # compile / load the cache outside the clock
    t0 = time.perf_counter()
    six = gc.ik(chain, T, seed=0)
    dt = time.perf_counter() - t0
    five = gc.ik(chain, T, seed=0, roll=False)
    return {"file": gc.__file__, "six": float(six.success.mean()), "five": float(five.success.mean()),
            "evals_median": float(np.median(six.evaluations)), "evals_mean": float(six.evaluations.mean()),
            "us": dt / count * 1e6}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="path of the other checkout")
    ap.add_argument("--n", type=int, nargs="+", default=[5, 8, 12])
    ap.add_argument("--targets", type=int, nargs="+", default=[1000, 500, 300])
    ap.add_argument("--worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(_worker(args.worker[0], int(args.worker[1]), int(args.worker[2]))))
        return 0
    if len(args.targets) != len(args.n):
        raise SystemExit("--targets: expected one count per --n")
    print(f"load average before: {os.getloadavg()}")
    print("| n | tree | targets | success 6-D | success 5-D | evaluations median | mean | us / target (6-D, batched) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for n, count in zip(args.n, args.targets):
        for name, tree in (("base", args.base), ("this", str(ROOT))):
            out = subprocess.run([sys.executable, __file__, "--base", args.base, "--worker", tree, str(n), str(count)],
                                 capture_output=True, text=True, check=True, cwd=tree)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"| {n} | {name} | {count} | {100 * r['six']:.1f}% | {100 * r['five']:.1f}% | "
                  f"{r['evals_median']:.0f} | {r['evals_mean']:.0f} | {r['us']:,.0f} |")
    print(f"load average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
