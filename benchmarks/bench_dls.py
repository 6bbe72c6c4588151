"""gsj_core.dls_ik, the numpy iteration against the compiled one (``compiled=True``), on the same seeds.

    .venv/bin/python benchmarks/bench_dls.py [--seeds 256] [--iters 100] [--repeats 15]

The paper's arm, one tool pose of random in-limit angles, ``--seeds`` random seeds in the joint box (and
one seed alone), ``--iters`` steps with a tolerance no seed meets early (1e-12), so that both do every
step. Prints the median CPU milliseconds per call of each, the seeds each converged (to 1e-6 after the
run) and the largest difference of the final angles; the load average before and after.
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

from gsj_core import Chain, dls_ik, forward  # noqa: E402


def _median_ms(fn, repeats: int) -> float:
    fn()                                                  # the compile / warm-up, outside the clock
    times = []
    for _ in range(repeats):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return 1e3 * float(np.median(times))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=256)
    ap.add_argument("--iters", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args(argv)
    if min(args.seeds, args.iters, args.repeats) < 1:
        ap.error("--seeds, --iters, --repeats: expected positive integers")
    chain = Chain.paper()
    rng = np.random.default_rng(0)
    lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
    hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
    q = rng.uniform(lo, hi)
    pose = forward(chain, q[:chain.n], q[chain.n:])[-1]
    load = os.getloadavg()[0]
    print(f"| seeds | numpy ms | compiled ms | ratio | converged (numpy / compiled) | max angle difference |")
    print("|---:|---:|---:|---:|---|---:|")
    for count in (args.seeds, 1):
        q0 = rng.uniform(lo, hi, (count, 2 * chain.n))
        runs = {c: (lambda c=c: dls_ik(chain, pose, q0, iters=args.iters, tol=1e-12, compiled=c)) for c in (False, True)}
        ms = {c: _median_ms(runs[c], args.repeats) for c in runs}
        a, b = runs[False](), runs[True]()
        conv = [int(np.sum((r.position_error <= 1e-6) & (r.approach_error <= 1e-6))) for r in (a, b)]
        diff = float(np.nanmax(np.abs(np.concatenate([a.beta - b.beta, a.gamma - b.gamma], axis=-1))))
        print(f"| {count} | {ms[False]:.2f} | {ms[True]:.2f} | {ms[False] / ms[True]:.1f}x | {conv[0]} / {conv[1]} | "
              f"{diff:.1e} |")
    print(f"\n{args.iters} steps, median of {args.repeats} calls (CPU time); load average {load:.2f} -> "
          f"{os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
