"""Record a fixed TunnelReach replay, or compare two recordings: the check that a change to the
environment's hot path left its behaviour as it was (not a test: run it before and after the change).

    .venv/bin/python benchmarks/replay.py record before.pkl     # on the old code
    .venv/bin/python benchmarks/replay.py record after.pkl      # on the new code
    .venv/bin/python benchmarks/replay.py compare before.pkl after.pkl
    .venv/bin/python benchmarks/replay.py compare before.pkl after.pkl --atol 1e-12   # floats within 1e-12

A recording: 3,000 steps (``--env gsj/TunnelPath-v0``: of the path env, actions of its size) of seeded uniform actions in [-1.2, 1.2]^3 (so some are clipped; every 97th
has a NaN, an invalid action) in each of the default training family, ``heldout`` and ``heldout-hard``,
with every reset and step's observation, reward, flags and info. ``compare`` reports the first record
and key that differ (exact equality, or floats within ``--atol``; NaN equals NaN) and, for floats, the
largest difference; with ``--atol`` also the largest difference over all records.
"""

from __future__ import annotations

import argparse
import pickle
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402


def record(path: str, steps: int = 3000, env_id: str = "gsj/TunnelReach-v0") -> int:
    import gymnasium as gym

    import gsj_env  # noqa: F401  (registers the envs)

    rec = []
    for kw in ({}, {"suite": "heldout"}, {"suite": "heldout-hard"}):
        env = gym.make(env_id, **kw)
        size = env.action_space.shape[0]
        rng = np.random.default_rng(1)
        rec.append(env.reset(seed=3))
        for t in range(steps):
            a = rng.uniform(-1.2, 1.2, size).astype(np.float32)
            if t % 97 == 5:
                a[1] = np.nan
            out = env.step(a)
            rec.append(out)
            if out[2] or out[3]:
                rec.append(env.reset())
        env.close()
    with open(path, "wb") as fh:
        pickle.dump(rec, fh)
    print(f"{len(rec)} records -> {path}")
    return 0


def _diff(x, y, where, atol=0.0, seen=None):
    """None if equal (floats within ``atol``), else (where, largest float difference or None); ``seen``
    (a one-element list) collects the largest float difference that was tolerated."""
    if isinstance(x, dict):
        if not isinstance(y, dict) or list(x) != list(y):
            return where + " (keys)", None
        for k in x:
            d = _diff(x[k], y[k], f"{where}/{k}", atol, seen)
            if d:
                return d
        return None
    if isinstance(x, (tuple, list)):
        if not isinstance(y, (tuple, list)) or len(x) != len(y):
            return where + " (length)", None
        for i, (u, v) in enumerate(zip(x, y)):
            d = _diff(u, v, f"{where}[{i}]", atol, seen)
            if d:
                return d
        return None
    if isinstance(x, np.ndarray):
        if not isinstance(y, np.ndarray) or x.dtype != y.dtype or x.shape != y.shape:
            return where + " (type)", None
        if np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
            return None
        if x.dtype.kind != "f":
            return where, None
        if not np.array_equal(np.isnan(x), np.isnan(y)) or not np.array_equal(np.isinf(x), np.isinf(y)):
            return where, None
        fin = np.isfinite(x)
        if not np.array_equal(x[~fin], y[~fin], equal_nan=True):
            return where, None
        big = float(np.max(np.abs(x[fin].astype(float) - y[fin].astype(float)))) if fin.any() else 0.0
        if big <= atol:
            if seen is not None:
                seen[0] = max(seen[0], big)
            return None
        return where, big
    if isinstance(x, float) and isinstance(y, float) and x == x and y == y and abs(x - y) <= atol:
        if seen is not None:
            seen[0] = max(seen[0], abs(x - y))
        return None
    same = type(x) is type(y) and (x == y or (x != x and y != y))
    if not same and isinstance(x, float) and isinstance(y, float):
        return where, abs(x - y)
    return None if same else (where, None)


def compare(a_path: str, b_path: str, atol: float = 0.0) -> int:
    with open(a_path, "rb") as fh:
        a = pickle.load(fh)
    with open(b_path, "rb") as fh:
        b = pickle.load(fh)
    if len(a) != len(b):
        print(f"different lengths: {len(a)} and {len(b)} records")
        return 1
    seen = [0.0]
    for i, (x, y) in enumerate(zip(a, b)):
        d = _diff(x, y, f"record {i}", atol, seen)
        if d:
            where, big = d
            print(f"first difference: {where}" + (f" (largest {big:.3g})" if big is not None else ""))
            return 1
    print(f"identical: {len(a)} records" + (f" (floats within {atol:g}; the largest difference {seen[0]:.3g})"
                                             if atol > 0 else ""))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("out")
    r.add_argument("--steps", type=int, default=3000)
    r.add_argument("--env", default="gsj/TunnelReach-v0", help="the env id (default gsj/TunnelReach-v0; "
                   "gsj/TunnelPath-v0 records the path env the same way, on its path suites)")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--atol", type=float, default=0.0, help="floats equal within this (default 0: exact)")
    args = ap.parse_args(argv)
    if args.cmd == "compare" and not args.atol >= 0.0:
        ap.error(f"--atol: expected a number >= 0, got {args.atol}")
    return record(args.out, args.steps, args.env) if args.cmd == "record" else compare(args.a, args.b, args.atol)


if __name__ == "__main__":
    raise SystemExit(main())
