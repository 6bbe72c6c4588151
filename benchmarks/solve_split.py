"""Where one batched ``gsj_core.solve`` call goes: the compiled kernel against the output memory and the rest.

    taskset -c 1 .venv/bin/python benchmarks/solve_split.py [--n 5] [--targets 200000] [--repeats 9]

On bench_solve's targets (witness distances of tool poses of random in-limit angles): the whole
``gsj_core.solve`` call; ``kernels.solve_batch`` alone into output buffers allocated and first touched
before the clock; and allocating and first touching those buffers (``np.empty`` + a write of every page,
as the kernel's first write does). Prints the median CPU nanoseconds per target of each (15 calls by
default) and the load average before and after. The parts are not additive: the whole call runs the
kernel chunk by chunk into fresh pages, the kernel alone writes into pages already touched.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):   # one core
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gsj_core  # noqa: E402
from bench_solve import make_targets  # noqa: E402
from gsj_core.kernels import chain_params, solve_batch  # noqa: E402


def _median_ns(fn, repeats: int, count: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return 1e9 * float(np.median(times)) / count


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--targets", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args(argv)
    if args.n < 3 or args.targets < 1 or args.repeats < 1:
        ap.error("--n >= 3, --targets and --repeats >= 1")
    chain = gsj_core.Chain.paper() if args.n == 5 else gsj_core.Chain.uniform(args.n)
    tip, dist, br = make_targets(chain, args.targets, 0)
    B, n = args.targets, chain.n
    params = chain_params(chain)
    tip16 = np.ascontiguousarray(tip.reshape(B, 16))
    dist2 = np.ascontiguousarray(dist.reshape(B, chain.n_distances))
    br2 = np.ascontiguousarray(br.reshape(B, chain.n_sections))
    fout, bout = np.empty((B, 5 * n + 6)), np.empty((B, n + 1), bool)

    def buffers():
        f, b = np.empty((B, 5 * n + 6)), np.empty((B, n + 1), bool)
        f[:, 0] = 0.0                                # every page touched once (a row is well under a page)
        b[:, 0] = False
        return f, b

    load0 = os.getloadavg()[0]
    whole = _median_ns(lambda: gsj_core.solve(chain, tip, dist, br), args.repeats, B)
    kernel = _median_ns(lambda: solve_batch(params, tip16, dist2, br2, fout, bout), args.repeats, B)
    memory = _median_ns(buffers, args.repeats, B)
    print(f"n = {n}, {B:,} targets, median of {args.repeats} calls, CPU ns a target")
    print("| part | ns / target |")
    print("|---|---:|")
    print(f"| gsj_core.solve, the whole call | {whole:.0f} |")
    print(f"| kernels.solve_batch (checks and equations) into buffers touched before | {kernel:.0f} |")
    print(f"| the output buffers: allocated, every page touched | {memory:.0f} |")
    print(f"\nload average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
