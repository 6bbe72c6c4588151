"""Two ``gsj evaluate --json`` files (or ``bench_planners.py --json`` ones) target by target: per method,
how many targets' records differ (decision times aside), and the first few differences.

    .venv/bin/python benchmarks/compare_json.py before.json after.json [--show 3] [--atol 1e-12]

The check that a change left the answers as they were, or how many it changed (benchmarks/README.md,
"Box clearance in numba"). Exit 1 when the files do not hold the same methods and targets.
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def _records(path: str) -> list:
    with open(path) as fh:
        data = json.load(fh)
    if isinstance(data, dict):                       # bench_planners.py: {suite: [records]}
        return [dict(r, method=f"{suite}/{r['method']}") for suite, rs in data.items() for r in rs]
    return data


def _same(x, y, atol: float) -> bool:
    if isinstance(x, float) and isinstance(y, float):
        return x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= atol
    return x == y


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--show", type=int, default=3, help="differences printed per method")
    ap.add_argument("--atol", type=float, default=0.0, help="floats equal within this (default 0: exact)")
    args = ap.parse_args(argv)
    try:
        a, b = _records(args.a), _records(args.b)
    except (OSError, ValueError, KeyError) as exc:
        ap.error(f"cannot read the records: {exc}")
    if [r["method"] for r in a] != [r["method"] for r in b]:
        print("the files hold different methods")
        return 1
    for ra, rb in zip(a, b):
        ta, tb = ra["targets"], rb["targets"]
        if [t["index"] for t in ta] != [t["index"] for t in tb]:
            print(f"{ra['method']}: different targets")
            return 1
        diffs = []
        for x, y in zip(ta, tb):
            keys = [k for k in x if k != "solve_ms" and not _same(x[k], y.get(k), args.atol)]
            if keys:
                diffs.append((x["index"], {k: (x[k], y.get(k)) for k in keys}))
        print(f"{ra['method']}: {len(diffs)} of {len(ta)} targets differ")
        for index, d in diffs[:args.show]:
            print(f"  target {index}: {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
