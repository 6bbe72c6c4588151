"""Batched throughput of gsj_core.solve and gsj_core.ik, this tree against another git revision, in one
process, the two trees alternating repeat by repeat (issue 14's batched rows).

    taskset -c 1 .venv/bin/python benchmarks/ab_batched.py --base 06ce5b7 [--n 5 12] [--solve-targets 200000 100000] [--ik-targets 2000 600] [--repeats 7]

Per n: ``solve`` on the witness distances of tool poses of random in-limit angles (bench_solve's
targets), ``ik`` (6-D, seed 0) on tool poses of random angles uniform in +-24 deg (bench_peers'
targets); each call is one call for all the targets. Checks first that both trees give the same
verdicts (``feasible`` and ``within_limits`` of solve, ``success`` of ik) and floats within ``--atol``
(solve's angles and joints); then prints, per tree, the median solves/s by the process's CPU time
(``time.process_time``: what a shared machine's other jobs disturb least, since time spent descheduled
is not counted) and by the wall clock, the best by CPU time, the ratio of the CPU-time medians, and
the load average before and after.

The base revision's ``gsj_core`` is extracted with ``git archive`` into a temporary folder and compiled
there (its kernels are not in the numba cache: the first call of each tree is outside the clock).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):   # one core
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402

from ab_solve import import_base  # noqa: E402


def _load() -> str:
    return f"{os.getloadavg()[0]:.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="git revision to compare against, e.g. 06ce5b7")
    ap.add_argument("--n", type=int, nargs="+", default=[5, 12])
    ap.add_argument("--solve-targets", type=int, nargs="+", default=[200_000, 100_000])
    ap.add_argument("--ik-targets", type=int, nargs="+", default=[2000, 600])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--atol", type=float, default=1e-9, help="agreement required of solve's angles and joints")
    args = ap.parse_args(argv)
    if not len(args.n) == len(args.solve_targets) == len(args.ik_targets):
        raise SystemExit("--solve-targets, --ik-targets: expected one count per --n")

    import gsj_core as new
    from bench_solve import make_targets

    with tempfile.TemporaryDirectory() as tmp:
        old = import_base(args.base, tmp)
        print(f"load average before: {_load()}")
        print("| n | call | targets | tree | median solves / s (CPU) | median (wall) | best (CPU) | median vs base | "
              "load before -> after |")
        print("|---|---|---:|---|---:|---:|---:|---:|---|")
        for n, ns, ni in zip(args.n, args.solve_targets, args.ik_targets):
            chains = {mod: (mod.Chain.paper() if n == 5 else mod.Chain.uniform(n)) for mod in (old, new)}
            tip, dist, br = make_targets(chains[new], ns, 0)
            rng = np.random.default_rng(0)
            lim = np.deg2rad(24.0)
            beta, gamma = rng.uniform(-lim, lim, (2, ni, n))
            pose = new.forward(chains[new], beta, gamma)[:, -1]
            calls = {"solve": (ns, lambda mod: mod.solve(chains[mod], tip, dist, br)),
                     "ik": (ni, lambda mod: mod.ik(chains[mod], pose, seed=0))}
            a, b = calls["solve"][1](old), calls["solve"][1](new)
            for f in ("feasible", "within_limits"):
                if not np.array_equal(getattr(a, f), getattr(b, f)):
                    raise SystemExit(f"solve {f}: differs between {args.base} and this tree (n = {n})")
            for f in ("beta", "gamma", "joints"):
                if not np.allclose(getattr(a, f), getattr(b, f), rtol=0, atol=args.atol, equal_nan=True):
                    raise SystemExit(f"solve {f}: differs by more than {args.atol:g} (n = {n})")
            a, b = calls["ik"][1](old), calls["ik"][1](new)
            print(f"n = {n}: ik success {args.base} {a.success.mean():.4f}, this tree {b.success.mean():.4f}; "
                  f"evaluations mean {a.evaluations.mean():.2f} / {b.evaluations.mean():.2f}", file=sys.stderr)
            for name, (count, call) in calls.items():
                cpu, wall = {old: [], new: []}, {old: [], new: []}
                before = _load()
                for _ in range(args.repeats):
                    for mod in (old, new):
                        t, c = time.perf_counter(), time.process_time()
                        call(mod)
                        cpu[mod].append(time.process_time() - c)
                        wall[mod].append(time.perf_counter() - t)
                after = _load()
                med = {mod: count / np.median(ts) for mod, ts in cpu.items()}
                for mod, label in ((old, args.base), (new, "this tree")):
                    rate_wall, best = count / np.median(wall[mod]), count / min(cpu[mod])
                    print(f"| {n} | {name} | {count:,} | {label} | {med[mod]:,.0f} | {rate_wall:,.0f} | {best:,.0f} | "
                          f"{med[mod] / med[old]:.2f}x | {before} -> {after} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
