"""What two processes get from this machine's cores (not a test): the ceiling under any ``--workers 2``.

The same fixed piece of work runs in one process, then in two processes at once (forked, one BLAS
thread each), interleaved over the repeats. With cores that do not slow each other down, two copies take
as long as one and two processes do twice the work per second; on a shared machine (virtual CPUs, a
shared cache, the host's other guests) each copy is slower, and ``2 x one / two`` is the speed-up two
workers can at best reach on work of that kind. Two kinds:

- ``python``: a pure-Python loop (the interpreter's own work: the planners' glue);
- ``numpy``: small matrix products and element-wise calls on arrays of a few hundred numbers (the
  network's forward pass, the batched placements).

    .venv/bin/python benchmarks/bench_cores.py [--repeats 5] [--seconds 1.0]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import multiprocessing  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def work_python(count: int) -> None:
    x = 0
    for i in range(count):
        x += i * i


def work_numpy(count: int) -> None:
    rng = np.random.default_rng(0)
    w, v = rng.standard_normal((256, 256)), rng.standard_normal(256)
    for _ in range(count):
        v = np.tanh(w @ v) + 0.5 * v


KINDS = {"python": work_python, "numpy": work_numpy}


def _timed(kind: str, count: int, out) -> None:
    t0 = time.perf_counter()
    KINDS[kind](count)
    out.put(time.perf_counter() - t0)


def run(kind: str, count: int, copies: int) -> float:
    """Mean seconds of one copy of the work with ``copies`` processes running it at once."""
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    procs = [ctx.Process(target=_timed, args=(kind, count, out)) for _ in range(copies)]
    for p in procs:
        p.start()
    times = [out.get() for _ in procs]
    for p in procs:
        p.join()
    return sum(times) / len(times)


def calibrate(kind: str, seconds: float) -> int:
    """The count of the work that takes about ``seconds`` in this process."""
    count = 1000
    while True:
        t0 = time.perf_counter()
        KINDS[kind](count)
        dt = time.perf_counter() - t0
        if dt > 0.05:
            return max(1, int(count * seconds / dt))
        count *= 4


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=1.0, help="the length of one copy of the work alone")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"--repeats: expected a positive integer, got {args.repeats}")
    if not args.seconds > 0:
        ap.error(f"--seconds: expected a positive number, got {args.seconds}")
    print(f"{os.cpu_count()} CPUs, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("| work | one process s (runs) | two at once s (runs) | 2 x one / two |")
    print("| --- | --- | --- | ---: |")
    for kind in KINDS:
        count = calibrate(kind, args.seconds)
        ones, twos = [], []
        for _ in range(args.repeats):
            ones.append(run(kind, count, 1))
            twos.append(run(kind, count, 2))
        one, two = statistics.median(ones), statistics.median(twos)
        print(f"| {kind} | {one:.2f} ({', '.join(f'{t:.2f}' for t in ones)}) | {two:.2f} "
              f"({', '.join(f'{t:.2f}' for t in twos)}) | {2 * one / two:.2f}x |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
