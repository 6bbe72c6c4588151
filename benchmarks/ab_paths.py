"""A path planner of this tree against the same planner at another git revision, in one process, path by
path (the order alternating), on a path suite: followed paths and time per waypoint side by side (the
machine's load drifts: only an interleaved comparison separates a code change from the drift).

    .venv/bin/python benchmarks/ab_paths.py --base 06ce5b7 --method continuation --suite validation-hard [--limit N]

The base revision's ``agents/paths/MODULE.py`` is read with ``git show`` and imported as a sibling module
of this tree's ``agents.paths`` (its relative imports resolve to this tree's ``agents.paths.base``,
``agents.planners``, ...; so it measures a change of that one module, and of the path modules it uses by
name, :data:`SIBLINGS`: ``policy-search``'s repair is the base's ``continuation``). Both planners are built with the
module's ``make()`` defaults (``--model`` for the learned ones); path k is followed with the seed
``agents.evaluate.target_seed(seed, k)`` by both. Prints per side the followed paths, the median and mean
ms per waypoint over paths and the mean queries per waypoint, and the load average before and after.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import importlib  # noqa: E402
import importlib.util  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

MODULES = {"continuation": "continuation", "policy-search": "policy_search", "independent": "independent",
           "policy": "policy"}

#: path modules a method's module uses by name (``from . import continuation``): the base's own are
#: imported too and put in its place, so that the base side is the base revision's method as a whole
SIBLINGS = {"policy-search": ("continuation",)}


def import_base(rev: str, module: str, folder: str):
    """``agents.paths.MODULE`` as of ``rev``, imported as ``agents.paths.ab_base_MODULE``."""
    try:
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:agents/paths/{module}.py"], check=True,
                              capture_output=True, text=True).stdout
    except subprocess.CalledProcessError as exc:
        raise SystemExit(f"--base: git show {rev}:agents/paths/{module}.py failed: {exc.stderr.strip()}") from None
    path = os.path.join(folder, f"ab_base_{module}.py")
    with open(path, "w") as fh:
        fh.write(text)
    importlib.import_module("agents.paths")
    spec = importlib.util.spec_from_file_location(f"agents.paths.ab_base_{module}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="the git revision to compare against")
    ap.add_argument("--method", default="continuation", choices=sorted(MODULES))
    ap.add_argument("--suite", default="validation-hard")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--model", default=None)
    args = ap.parse_args(argv)

    from gsj_env import Problem

    from agents.evaluate import target_seed
    from agents.evaluate_path import load_path_suite

    module = MODULES[args.method]
    new_mod = importlib.import_module(f"agents.paths.{module}")
    kw = {} if args.model is None or args.method not in ("policy", "policy-search") else {"model": args.model}
    with tempfile.TemporaryDirectory() as folder:
        base_mod = import_base(args.base, module, folder)
        for sib in SIBLINGS.get(args.method, ()):
            setattr(base_mod, sib, import_base(args.base, sib, folder))
        sides = {"base": base_mod.make(**kw), "new": new_mod.make(**kw)}
    suite = load_path_suite(args.suite, limit=args.limit)
    ms = {k: [] for k in sides}
    q = {k: [] for k in sides}
    fol = {k: [] for k in sides}
    print(f"{args.method} {args.base} vs this tree on {args.suite}: load {os.getloadavg()}", flush=True)
    names = list(sides)
    for k in range(len(suite.worlds)):
        world = suite.worlds[k]
        for name in (names if k % 2 == 0 else names[::-1]):
            with Problem(world) as prob:
                if k == 0:
                    sides[name].follow(prob, world.path, seed=0)         # warm-up (imports, caches)
                r = sides[name].follow(prob, world.path, seed=target_seed(args.seed, k))
            ms[name].append(r.ms_per_waypoint)
            q[name].append(r.queries_per_waypoint)
            fol[name].append(r.followed())
        print(f"  path {k}: " + "  ".join(f"{n} {'followed' if fol[n][-1] else 'not followed'} {ms[n][-1]:.1f} ms/wp"
                                          for n in names), flush=True)
    n = len(suite.worlds)
    for name in names:
        print(f"{name:5s} followed {sum(fol[name])}/{n}  ms/waypoint median {statistics.median(ms[name]):8.2f}  "
              f"mean {statistics.mean(ms[name]):8.2f}  queries/waypoint {statistics.mean(q[name]):8.1f}")
    print(f"load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
