"""One process against ``--workers N`` and ``--ray local``: wall-clock time of a whole evaluation, and the answers.

Each repeat runs the modes interleaved (one process, N processes, Ray) on the same suite and methods, as
``gsj evaluate`` does (the process pool's start, and Ray's start and stop, are inside the timed span);
prints the median per mode, the speed-ups against one process, the load average
around every run (the machine is shared: read the figures with it), and checks that every mode gave the
same per-target answers (success, reason, queries, distances, branches; decision times aside). The CPU
seconds (this process and its pool's workers; not Ray's) tell the work apart from the waiting: with
free cores, N workers take about CPU / N plus the pool's start.

Usage: .venv/bin/python benchmarks/bench_scale.py [--suite heldout-hard] [--methods oracle,policy-search]
       [--limit N] [--workers 2] [--repeats 3] [--seed 0] [--modes one workers ray]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from agents.cli_args import build_planners  # noqa: E402
from agents.evaluate import load_suite, run_suite  # noqa: E402
from agents.parallel import run_suite_parallel  # noqa: E402


def answers(runs) -> list:
    """Everything of a run but the decision times."""
    out = []
    for r in runs:
        for k, x in r.results.items():
            out.append((r.index, r.name, r.seed, k, x.success, x.reason, x.queries, x.distances.tobytes(),
                        x.branches.tobytes()))
    return out


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (the pool's workers once it is shut down;
    Ray's workers are not this process' children and are not counted)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="heldout-hard")
    ap.add_argument("--methods", default="oracle,policy-search")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--modes", nargs="+", default=["one", "workers", "ray"], choices=["one", "workers", "ray"])
    args = ap.parse_args(argv)
    suite = load_suite(args.suite, limit=args.limit)
    planners = build_planners(args.methods)
    times = {m: [] for m in args.modes}
    cpus = {m: [] for m in args.modes}
    loads = {m: [] for m in args.modes}
    ref = None
    for rep in range(args.repeats):
        for mode in args.modes:
            fresh = load_suite(args.suite, limit=args.limit)          # no world built by an earlier run
            load0 = os.getloadavg()[0]
            c0 = _cpu()
            t0 = time.perf_counter()
            if mode == "one":
                runs = run_suite(fresh.worlds, planners, seed=args.seed, progress=False, keep_worlds=False)
            else:
                runs = run_suite_parallel(fresh, args.methods, seed=args.seed, workers=args.workers,
                                          ray="local" if mode == "ray" else None, progress=False, keep_worlds=False)
            times[mode].append(time.perf_counter() - t0)
            cpus[mode].append(_cpu() - c0)
            loads[mode].append((load0, os.getloadavg()[0]))
            got = answers(runs)
            ref = got if ref is None else ref
            same = got == ref
            print(f"repeat {rep} {mode:8s} {times[mode][-1]:7.1f} s  cpu {cpus[mode][-1]:6.1f} s  load {load0:.2f} -> {os.getloadavg()[0]:.2f}  "
                  f"answers {'identical' if same else 'DIFFER'}", flush=True)
            if not same:
                print("the answers differ from the first run's", file=sys.stderr)
                return 1
    print(f"\n{suite.name}: {len(suite.worlds)} targets, methods {args.methods}, {args.workers} workers, "
          f"{args.repeats} repeats, {os.cpu_count()} CPUs")
    print("| mode | median s | runs s | speed-up vs one | CPU s (median) | load average (before -> after) |")
    print("| --- | ---: | --- | ---: | ---: | --- |")
    base = statistics.median(times["one"]) if "one" in times else float("nan")
    for mode in args.modes:
        med = statistics.median(times[mode])
        lo = ", ".join(f"{a:.1f}->{b:.1f}" for a, b in loads[mode])
        print(f"| {mode if mode != 'workers' else f'--workers {args.workers}'} | {med:.1f} | "
              f"{', '.join(f'{t:.1f}' for t in times[mode])} | {base / med:.2f}x | "
              f"{statistics.median(cpus[mode]):.1f} | {lo} |")
    print("success rates: " + ", ".join(
        f"{k} {np.mean([x[4] for x in ref if x[3] == k]):.3f}" for k in [p.name for p in planners]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
