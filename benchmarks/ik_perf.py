"""Batched ``gsj_core.ik`` in a loop for ``perf record``, with a perf map of numba's compiled functions.

    NUMBA_CACHE_DIR=$(mktemp -d) taskset -c 1 perf record -o /tmp/ik.perf .venv/bin/python benchmarks/ik_perf.py [--n 5] [--seconds 6]
    perf report -i /tmp/ik.perf --no-children --sort dso,sym | grep JIT

(``perf`` is Debian's ``linux-perf``.) Calls ``ik`` (6-D, seed 0) on bench_peers' targets (2,000 for
n = 5, 600 otherwise) for ``--seconds`` of CPU time, then writes ``/tmp/perf-PID.map``, the file where
perf looks up the names of JIT code: the address of every function of every compiled library of the
process's numba dispatchers (the size of each is the distance to the next). The empty cache dir makes
numba compile in this process (functions loaded from numba's cache have no module to read names
from); the samples of the compilation land in llvmlite and Python, not in ``[JIT]``, so the ``[JIT]``
rows are the run's. Their shares are of all samples: divide by the JIT rows' sum for the shares of
``ik``'s own time.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):   # one core
    os.environ[_var] = "1"

import argparse  # noqa: E402
import gc  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gsj_core  # noqa: E402
from ik_draws import targets  # noqa: E402
from numba.core.registry import CPUDispatcher  # noqa: E402


def perf_map(path: str) -> int:
    """Write the perf map of every compiled numba function of this process; returns the count."""
    names = {}
    for obj in gc.get_objects():
        if not isinstance(obj, CPUDispatcher):
            continue
        for cres in obj.overloads.values():
            lib = cres.library
            module = getattr(lib, "_final_module", None)
            if module is None:
                continue
            for fn in module.functions:
                if not fn.is_declaration:
                    address = lib.get_pointer_to_function(fn.name)
                    if address:
                        names[address] = fn.name
    addresses = sorted(names)
    with open(path, "w") as fh:
        for i, address in enumerate(addresses):
            size = addresses[i + 1] - address if i + 1 < len(addresses) else 4096
            fh.write(f"{address:x} {min(size, 1 << 20):x} {names[address]}\n")
    return len(addresses)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=6.0)
    args = ap.parse_args(argv)
    count = 2000 if args.n == 5 else 600
    chain, pose = targets(args.n, count)
    gsj_core.ik(chain, pose, seed=0)
    calls, start = 0, time.process_time()
    while time.process_time() - start < args.seconds:
        gsj_core.ik(chain, pose, seed=0)
        calls += 1
    path = f"/tmp/perf-{os.getpid()}.map"
    named = perf_map(path)
    print(f"{calls} calls of {count} targets; {named} functions named in {path}")
    if named == 0:
        print("no function could be named: the kernels came from numba's cache (run with an empty "
              "NUMBA_CACHE_DIR, as the docstring's command does)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
