"""gsj_core.solve of this tree against the same function at another git revision, in one process,
alternating repeat by repeat (the machine's speed drifts over minutes: only an interleaved comparison
separates a code change from the drift). Checks first that both give the same results.

    .venv/bin/python benchmarks/ab_solve.py --base e3f5101 [--n 5] [--targets 100000] [--repeats 11] [--single 2000]

Prints the median and best solves/s of each. The base revision's ``gsj_core`` is extracted with
``git archive`` into a temporary folder and imported under its own module names.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import importlib  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tarfile  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

FIELDS = ("beta", "gamma", "joints", "feasible", "degenerate", "within_limits", "roll_error", "position_error",
          "approach_error", "section_feasible")


def import_base(rev: str, into: str):
    """``gsj_core`` as of ``rev``, imported from ``into`` without disturbing this tree's ``gsj_core``."""
    try:
        data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "gsj_core"], check=True,
                              capture_output=True).stdout
    except subprocess.CalledProcessError as exc:
        raise SystemExit(f"--base: git archive {rev!r} failed: {exc.stderr.decode().strip()}") from None
    tar_path = os.path.join(into, "base.tar")
    with open(tar_path, "wb") as fh:
        fh.write(data)
    with tarfile.open(tar_path) as tar:
        tar.extractall(into, filter="data")
    current = {k: sys.modules.pop(k) for k in list(sys.modules) if k == "gsj_core" or k.startswith("gsj_core.")}
    sys.path.insert(0, into)
    try:
        base = importlib.import_module("gsj_core")
    finally:
        sys.path.remove(into)
        for k in [k for k in sys.modules if k == "gsj_core" or k.startswith("gsj_core.")]:
            sys.modules["_base_" + k] = sys.modules.pop(k)
        sys.modules.update(current)
    return base


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="git revision to compare against, e.g. e3f5101")
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--targets", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--atol", type=float, default=1e-12, help="agreement required of the float fields")
    ap.add_argument("--single", type=int, default=0,
                    help="also time this many one-target-per-call solves per repeat (the per-call overhead)")
    args = ap.parse_args(argv)

    import gsj_core as new
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_solve import make_targets

    with tempfile.TemporaryDirectory() as tmp:
        old = import_base(args.base, tmp)
        c_new = new.Chain.paper() if args.n == 5 else new.Chain.uniform(args.n)
        c_old = old.Chain.paper() if args.n == 5 else old.Chain.uniform(args.n)
        tip, dist, br = make_targets(c_new, args.targets, 0)
        a, b = old.solve(c_old, tip, dist, br), new.solve(c_new, tip, dist, br)
        for f in FIELDS:
            x, y = np.asarray(getattr(a, f)), np.asarray(getattr(b, f))
            same = np.array_equal(x, y) if x.dtype == bool else np.allclose(x, y, rtol=0, atol=args.atol,
                                                                            equal_nan=True)
            if x.shape != y.shape or not same:
                print(f"{f}: differs between {args.base} and this tree", file=sys.stderr)
                return 1
        print(f"same results on {args.targets:,} targets (n = {args.n}; floats to {args.atol:g})")
        times = {args.base: [], "this tree": []}
        for _ in range(args.repeats):
            for name, mod, chain in ((args.base, old, c_old), ("this tree", new, c_new)):
                t = time.perf_counter()
                mod.solve(chain, tip, dist, br)
                times[name].append(time.perf_counter() - t)
        single = {args.base: [], "this tree": []}
        for _ in range(args.repeats if args.single else 0):
            for name, mod, chain in ((args.base, old, c_old), ("this tree", new, c_new)):
                t = time.perf_counter()
                for k in range(args.single):
                    mod.solve(chain, tip[k], dist[k], br[k])
                single[name].append((time.perf_counter() - t) / args.single)
    for name, ts in times.items():
        print(f"{name:>12}: median {args.targets / np.median(ts):,.0f} solves/s, best {args.targets / min(ts):,.0f}")
    for name, ts in single.items():
        if ts:
            print(f"{name:>12}: one target per call, median {np.median(ts) * 1e6:.2f} us, best {min(ts) * 1e6:.2f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
