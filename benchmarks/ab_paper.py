"""gsj_paper against agents/paper.py at a git revision before the split (the same computations moved),
in one process, alternating repeat by repeat (the machine's speed drifts over minutes: only an
interleaved comparison separates a code change from the drift). Checks first that both give the same
results.

    .venv/bin/python benchmarks/ab_paper.py --base ce0065e [--step 0.005] [--repeats 7]

Times Figure 8 at ``--step`` (envelope test), Figure 9 (the l_v4 sweep) and the z path of Figure 12
(0.2 each way at 0.001), and prints the median and best seconds of each. The base revision's
``agents/paper.py`` (which imports gsj_core only) is extracted with ``git show`` into a temporary folder.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import gsj_paper  # noqa: E402
from gsj_core import Chain  # noqa: E402
from gsj_core import paper as P  # noqa: E402


def import_base(rev: str, into: str):
    """``agents/paper.py`` as of ``rev``, imported as the module ``_base_agents_paper``."""
    try:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:agents/paper.py"], check=True,
                             capture_output=True).stdout
    except subprocess.CalledProcessError as exc:
        raise SystemExit(f"--base: git show {rev}:agents/paper.py failed: {exc.stderr.decode().strip()}") from None
    path = os.path.join(into, "base_paper.py")
    with open(path, "wb") as fh:
        fh.write(src)
    spec = importlib.util.spec_from_file_location("_base_agents_paper", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def cases(mod, step: float) -> dict:
    """name -> a call of ``mod``'s figure functions (old and new names alike)."""
    ch, tip, space = Chain.paper(), P.tip_pose(), mod.Cylinder.paper()
    sweep = np.unique(np.round(np.r_[P.FIG9_LV4, mod.FIG9_LAST], 10))
    d = P.DISTANCES.copy()
    d[0] = P.Z_PATH_LV4
    return {
        "figure8": lambda: mod.figure8(ch, tip, space, step),
        "figure9": lambda: mod.figure9(ch, tip, space, sweep, P.DISTANCES[1:]),
        "z path": lambda: mod.straight_path(ch, tip, d, space, 2, 0.001, 0.2),
    }


def same(name: str, a, b) -> None:
    if name == "figure8":
        ok = (a.n_combinations, a.n_solutions, a.per_branch) == (b.n_combinations, b.n_solutions, b.per_branch) \
            and all(np.array_equal(x, y) for x, y in zip(a.histograms, b.histograms)) \
            and np.array_equal(a.sample, b.sample)
    elif name == "figure9":
        ok = np.array_equal(a.joints, b.joints, equal_nan=True) and a.whole_sweep == b.whole_sweep \
            and a.edges == b.edges
    else:
        ok = a.summary() == b.summary()
    if not ok:
        raise SystemExit(f"{name}: the two revisions disagree")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="git revision that still has agents/paper.py")
    ap.add_argument("--step", type=float, default=gsj_paper.DEFAULT_STEP, help="Figure 8 grid step")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        base = import_base(args.base, tmp)
        runs = {"base": cases(base, args.step), "gsj_paper": cases(gsj_paper, args.step)}
        for name in runs["base"]:
            same(name, runs["base"][name](), runs["gsj_paper"][name]())
        times = {(who, name): [] for who in runs for name in runs[who]}
        for _ in range(args.repeats):
            for name in runs["base"]:
                for who in runs:
                    t = time.perf_counter()
                    runs[who][name]()
                    times[who, name].append(time.perf_counter() - t)
    print(f"load average {os.getloadavg()[0]:.1f}; {args.repeats} repeats, interleaved; seconds")
    print(f"{'case':<10} {'base median':>12} {'new median':>12} {'base best':>10} {'new best':>10}")
    for name in runs["base"]:
        b, n = times["base", name], times["gsj_paper", name]
        print(f"{name:<10} {np.median(b):12.3f} {np.median(n):12.3f} {min(b):10.3f} {min(n):10.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
