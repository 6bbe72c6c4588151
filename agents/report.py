"""The records of an evaluation (:func:`agents.evaluate.run_suite`'s runs): one dict per method
(:func:`summarize`, the keys of :data:`RECORD_KEYS`), the JSON file (:func:`write_json`) and the table
(:func:`print_table`); the Wilson interval of a success rate (:func:`wilson`)."""

from __future__ import annotations

import math
import os

import numpy as np

from gsj_core import arm_record
from gsj_core.atomic import write_json_atomic

from .errors import UserError

__all__ = ["RECORD_KEYS", "wilson", "summarize", "write_json", "print_table"]

#: keys of every per-method record of the evaluation JSON (plus ``targets``, the per-target list)
RECORD_KEYS = ("method", "planner", "options", "suite", "arm", "seed", "n_targets", "n_success", "success_rate",
               "success_ci95", "collision_rate", "limit_violation_rate", "dead_end_rate", "mean_clearance",
               "min_clearance", "mean_roll_error", "max_roll_error", "solve_ms", "solve_ms_median",
               "solve_ms_max", "queries", "queries_max", "rays")

def wilson(k: int, n: int, z: float = 1.96) -> tuple:
    """Wilson score interval of k successes in n trials.

    Parameters
    ----------
    k, n : int
    z : float, default 1.96
        The normal quantile (1.96: 95%).

    Returns
    -------
    tuple of float
        (low, high); (NaN, NaN) for n = 0.
    """
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def _mean(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.mean(xs)) if xs else None


def _fin(x):
    return float(x) if x is not None and math.isfinite(float(x)) else None


def summarize(runs, planners=None, suite: str = "", seed: int = 0, with_targets: bool = True,
              arm_file: str | None = None) -> list:
    """One record (dict) per method, the evaluation JSON.

    Parameters
    ----------
    runs : list of Run
    planners : list of agents.planners.Planner, optional
        Their options go into the records (the methods themselves come from ``runs``).
    suite : str
        The suite's name, copied into the records.
    seed : int, default 0
        The evaluation's seed, copied into the records.
    with_targets : bool, default True
        Include the per-target list ``targets``.
    arm_file : str, optional
        The arm file of the runs' arm, copied into ``arm``.

    Returns
    -------
    list of dict
        The keys of :data:`RECORD_KEYS`:
        method, planner (name and options), options, suite, arm (:func:`gsj_core.arm_record` of the arm the runs
        were solved for), seed, n_targets, n_success,
        success_rate (collision-free, within the joint box, target met), success_ci95 (Wilson),
        collision_rate (a complete configuration that touches a wall), limit_violation_rate (a complete
        configuration outside the joint box; a configuration can do both), dead_end_rate (no complete
        configuration), mean_clearance / min_clearance (of the solved targets' configurations),
        mean_roll_error / max_roll_error (|rad|, solved targets), solve_ms (mean decision time per target),
        solve_ms_median, solve_ms_max, queries (mean collision queries per target), queries_max, rays,
        targets (per target: index, world, difficulty, seed, success, reason, min_clearance, roll_error,
        solve_ms, queries).
        Means over an empty set are null.
    """
    if not runs:
        return []
    chains = [r.chain for r in runs]
    if any(c is None for c in chains) or any(not c.same_as(chains[0]) for c in chains):
        raise ValueError("runs: expected runs of run_suite, all for one arm (summarize each arm's runs apart)")
    arm = arm_record(chains[0], arm_file)
    names = list(runs[0].results)
    by_name = {p.name: p for p in (planners or [])}
    records = []
    for name in names:
        res = [r.results[name] for r in runs]
        n = len(res)
        ok = [x for x in res if x.success]
        complete = [x for x in res if x.complete]
        ms = [x.solve_ms for x in res]
        q = [x.queries for x in res]
        planner = by_name.get(name)
        rec = {
            "method": name,
            "planner": planner.describe() if planner else name,
            "options": planner.options() if planner else {},
            "suite": suite, "arm": arm, "seed": int(seed), "n_targets": n, "n_success": len(ok),
            "success_rate": len(ok) / n,
            "success_ci95": list(wilson(len(ok), n)),
            "collision_rate": sum(1 for x in complete if not x.collision_free) / n,
            "limit_violation_rate": sum(1 for x in complete if not x.within_limits) / n,
            "dead_end_rate": sum(1 for x in res if not x.complete) / n,
            "mean_clearance": _mean([x.min_clearance for x in ok]),
            "min_clearance": _fin(min((x.min_clearance for x in ok), default=float("nan"))),
            "mean_roll_error": _mean([abs(x.roll_error) for x in ok]),
            "max_roll_error": _fin(max((abs(x.roll_error) for x in ok), default=float("nan"))),
            "solve_ms": float(np.mean(ms)),
            "solve_ms_median": float(np.median(ms)),
            "solve_ms_max": float(np.max(ms)),
            "queries": float(np.mean(q)),
            "queries_max": int(np.max(q)),
            "rays": float(np.mean([x.rays for x in res])),
        }
        if with_targets:
            rec["targets"] = [{
                "index": r.index, "world": r.name, "difficulty": _fin(r.difficulty), "seed": r.seed,
                "success": bool(x.success), "complete": bool(x.complete), "collision_free": bool(x.collision_free),
                "within_limits": bool(x.within_limits), "reason": x.reason, "min_clearance": _fin(x.min_clearance),
                "roll_error": _fin(x.roll_error), "solve_ms": float(x.solve_ms), "queries": int(x.queries),
            } for r, x in zip(runs, res)]
        records.append(rec)
    return records


def write_json(records, path: str) -> None:
    """Write the records as a JSON list (one object per method).

    Parameters
    ----------
    records : list of dict
    path : str

    Raises
    ------
    UserError
        When the file cannot be written.
    """
    try:
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        write_json_atomic(path, records, indent=1, allow_nan=False)
    except OSError as exc:
        raise UserError(f"--json: cannot write {path}: {exc.strerror or exc}") from None


def _fmt(x, spec, none="-"):
    return none if x is None else format(x, spec)


def print_table(records, title: str = "", console=None) -> None:
    """The records as a rich table (success first; rates in %, clearances in base units, roll in deg).

    Parameters
    ----------
    records : list of dict
    title : str, optional
    console : rich.console.Console, optional
        Default stdout (at least 130 columns when not a terminal).
    """
    from rich.console import Console
    from rich.table import Table

    if console is None:
        console = Console()
        if not console.is_terminal:                # pipes / CI: do not squeeze the table to 80 columns
            console = Console(width=max(console.width, 130))
    table = Table(title=title or None, title_justify="left", header_style="bold")
    for col, just in (("method", "left"), ("success", "right"), ("95% CI", "right"), ("collision", "right"),
                      ("limits", "right"), ("dead end", "right"), ("mean clr", "right"), ("min clr", "right"),
                      ("roll deg", "right"), ("ms/target", "right"), ("queries/target", "right")):
        table.add_column(col, justify=just, no_wrap=True)
    for r in records:
        lo, hi = r["success_ci95"]
        roll = None if r["mean_roll_error"] is None else math.degrees(r["mean_roll_error"])
        table.add_row(
            r["method"], f"{100 * r['success_rate']:.1f}%",
            "-" if lo is None or not math.isfinite(lo) else f"{100 * lo:.0f}-{100 * hi:.0f}%",
            f"{100 * r['collision_rate']:.1f}%", f"{100 * r['limit_violation_rate']:.1f}%",
            f"{100 * r['dead_end_rate']:.1f}%", _fmt(r["mean_clearance"], ".3f"), _fmt(r["min_clearance"], ".3f"),
            _fmt(roll, ".1f"), f"{r['solve_ms']:.2f}", f"{r['queries']:.0f}")
    console.print(table)
