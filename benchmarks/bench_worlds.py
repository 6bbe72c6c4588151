"""World building (not a test): milliseconds per procedural world, with the compiled witness test
(gsj_env.worlds.witness_clearance, what the suites use) and with the numpy golden-section search deciding
every attempt (gsj_env.worlds.boxgeom.capsule_clearance, what they used before), on the same worlds; checks
that both build the same boxes, witness and target.

Each suite is built afresh (``worlds.suite`` keeps the worlds it built), one core (BLAS held to one thread).

Usage: .venv/bin/python benchmarks/bench_worlds.py [--suites heldout heldout-hard] [--count 100]
       [--arm FILE ...]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from agents.cli_args import load_arm  # noqa: E402
from agents.errors import UserError  # noqa: E402
from gsj_env import worlds  # noqa: E402
from gsj_env.worlds import boxgeom, tunnel  # noqa: E402


def _golden(configs, boxes, radius, threshold):
    """The witness test as it was: the golden-section search on every link (the threshold not needed)."""
    return [boxgeom.capsule_clearance(q, boxes, radius) for q in configs]


def _build(name, chain, count):
    suite = worlds.suite(name, chain=chain)
    n = min(count, len(suite))
    t0 = time.perf_counter()
    built = [suite[i] for i in range(n)]
    return built, (time.perf_counter() - t0) / n * 1e3


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suites", nargs="+", default=["heldout", "heldout-hard"])
    ap.add_argument("--count", type=int, default=100, help="worlds per suite (default 100)")
    ap.add_argument("--arm", nargs="+", default=None, metavar="FILE", help="arm files (default the paper's arm)")
    args = ap.parse_args(argv)
    if args.count < 1:
        ap.error("--count: expected a positive integer")
    bad = [name for name in args.suites if name not in worlds.suite_names()]
    if bad:
        ap.error(f"--suites: expected names from {worlds.suite_names()}, got {bad[0]!r}")
    try:
        arms = [(f, load_arm(f)) for f in args.arm] if args.arm else [(None, None)]
    except UserError as exc:
        ap.error(str(exc))
    _build(args.suites[0], arms[0][1], 2)                         # numba's first calls, outside the clock
    compiled = tunnel.clearances_against
    print("| arm | suite | worlds | compiled witness test, ms/world | golden-section search, ms/world | speed-up | same worlds |")
    print("| --- | --- | ---: | ---: | ---: | ---: | --- |")
    for arm_file, chain in arms:
        for name in args.suites:
            fast, t_fast = _build(name, chain, args.count)
            tunnel.clearances_against = _golden
            try:
                ref, t_ref = _build(name, chain, args.count)
            finally:
                tunnel.clearances_against = compiled
            same = all(np.array_equal(a.boxes, b.boxes) and np.array_equal(a.witness, b.witness)
                       and np.array_equal(a.target, b.target) for a, b in zip(fast, ref))
            print(f"| {arm_file or 'paper'} | {name} | {len(fast)} | {t_fast:.2f} | {t_ref:.2f} | "
                  f"{t_ref / t_fast:.1f}x | {'yes' if same else 'NO'} |")
            if not same:
                return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
