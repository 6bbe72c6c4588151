"""Where a path planner's time goes: per phase and per path, on a path suite.

    .venv/bin/python benchmarks/path_phases.py --suite validation-hard --method policy-search [--limit N]

Follows every path of the suite (the first ``--limit``) with the method (a spec, e.g.
``policy-search:repair=none``) in its own Problem (warmed by one follow outside the clock on the first
path) while timing the planner's parts: the path ``policy-search``'s passes (``pass forward`` /
``pass backward``, including their parts), its searches (``ps search``), its restarts with the reach
planner (``ps restart``) and its repair (``repair``, including its parts); ``continuation``'s start
planner (``cont start``), fallback (``cont fallback``), centring (``cont centre``) and waypoint steps
(``cont steps``). Each part's time is inclusive (a pass includes its searches and restarts). Prints per
path the followed flag, ms per waypoint and the parts' ms, then the parts' totals over the suite in ms
per waypoint, and the load average before and after.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

PHASES = ("pass forward", "pass backward", "ps search", "ps restart", "repair", "cont start", "cont fallback",
          "cont centre", "cont steps")


class Clock:
    """Inclusive wall time (ms) and calls of named parts, per path."""

    def __init__(self):
        self.ms = defaultdict(float)
        self.calls = defaultdict(int)

    def wrap(self, owner, attr, name_of):
        """Replace ``owner.attr`` (a bound method or function attribute) by a timed one; ``name_of(args)``
        names the part of each call."""
        inner = getattr(owner, attr)

        def timed(*args, **kw):
            name = name_of(args)
            t0 = time.perf_counter()
            try:
                return inner(*args, **kw)
            finally:
                self.ms[name] += (time.perf_counter() - t0) * 1e3
                self.calls[name] += 1

        setattr(owner, attr, timed)


def instrument(planner, clock: Clock) -> None:
    """Wrap the parts of a ``policy-search`` or ``continuation`` path planner (module doc)."""
    from agents.paths.continuation import ContinuationPlanner
    from agents.paths.policy_search import PathPolicySearchPlanner

    if isinstance(planner, PathPolicySearchPlanner):
        seen = {"passes": 0}

        def pass_name(args):
            seen["passes"] += 1
            return "pass forward" if seen["passes"] % 2 == 1 else "pass backward"

        first = planner.propose_path

        def propose(problem, tips, rng):
            seen["passes"] = 0
            return first(problem, tips, rng)

        planner.propose_path = propose
        clock.wrap(planner, "_pass", pass_name)
        clock.wrap(planner, "_search", lambda a: "ps search")
        if planner.start is not None:
            clock.wrap(planner.start, "plan", lambda a: "ps restart")
        if planner.repair is not None:
            clock.wrap(planner.repair, "propose_path", lambda a: "repair")
            instrument(planner.repair, clock)
    elif isinstance(planner, ContinuationPlanner):
        clock.wrap(planner.start, "plan", lambda a: "cont start")
        if planner.fallback is not None:
            clock.wrap(planner.fallback, "plan", lambda a: "cont fallback")
        clock.wrap(planner, "centred", lambda a: "cont centre")
        clock.wrap(planner, "_waypoint", lambda a: "cont steps")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="validation-hard")
    ap.add_argument("--method", default="policy-search")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    from gsj_env import Problem

    from agents.evaluate import target_seed
    from agents.evaluate_path import load_path_suite
    from agents.paths import make_path_planner

    suite = load_path_suite(args.suite, limit=args.limit)
    planner = make_path_planner(args.method)
    clock = Clock()
    instrument(planner, clock)
    print(f"{args.method} on {args.suite}: load {os.getloadavg()}", flush=True)
    total = defaultdict(float)
    wps, all_ms, followed, per_path = 0, 0.0, 0, []
    for k, world in enumerate(suite.worlds):
        with Problem(world) as prob:
            if k == 0:
                planner.follow(prob, world.path, seed=0)                 # warm-up (imports, caches)
            clock.ms.clear()
            clock.calls.clear()
            r = planner.follow(prob, world.path, seed=target_seed(args.seed, k))
        W = r.n_waypoints
        wps += W
        all_ms += r.solve_ms
        followed += r.followed()
        per_path.append(r.ms_per_waypoint)
        for name, v in clock.ms.items():
            total[name] += v
        parts = "  ".join(f"{name} {clock.ms[name]:.0f}/{clock.calls[name]}" for name in PHASES if name in clock.ms)
        info = {k2: v for k2, v in r.info.items() if k2 in ("reversed", "repaired", "restarts", "stopped", "attempts",
                                                            "fallback_starts")}
        print(f"path {k:2d} {'followed' if r.followed() else 'NOT followed':12s} {r.ms_per_waypoint:8.1f} ms/wp "
              f"{r.queries_per_waypoint:7.0f} q/wp | {parts} | {info}", flush=True)
    n = len(suite.worlds)
    print(f"followed {followed}/{n}  ms/waypoint {all_ms / wps:.1f} (median over paths {statistics.median(per_path):.1f})")
    for name in PHASES:
        if name in total:
            print(f"  {name:14s} {total[name] / wps:8.2f} ms/waypoint (inclusive)")
    print(f"load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
