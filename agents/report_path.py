"""The records of a path evaluation (:func:`agents.evaluate_path.run_path_suite`'s runs): one dict per method
(:func:`summarize_paths`, the keys of :data:`PATH_RECORD_KEYS`) and the table (:func:`print_path_table`);
the JSON file is written by :func:`agents.report.write_json` (atomically)."""

from __future__ import annotations

import math

import numpy as np

from gsj_core import arm_record

from .paths.base import MAX_STEP_DEG
from .report import wilson

__all__ = ["PATH_RECORD_KEYS", "PATH_KEYS", "summarize_paths", "print_path_table"]

#: keys of every per-method record of the path-evaluation JSON (plus ``paths``, the per-path list)
PATH_RECORD_KEYS = ("env", "method", "planner", "options", "suite", "arm", "seed", "max_step_deg", "n_paths",
                    "n_waypoints", "n_followed", "followed_rate", "followed_ci95", "success_rate",
                    "completed_fraction", "max_joint_step_deg_median", "max_joint_step_deg_max",
                    "ms_per_waypoint", "ms_per_waypoint_median", "queries_per_waypoint", "rays_per_waypoint")
#: keys of each object of a record's ``paths``
PATH_KEYS = ("index", "world", "difficulty", "seed", "n_waypoints", "followed", "success", "completed",
             "max_joint_step_deg", "ms_per_waypoint", "queries_per_waypoint", "reason")


def _fin(x):
    return float(x) if x is not None and math.isfinite(float(x)) else None


def summarize_paths(runs, planners=None, suite: str = "", seed: int = 0, with_paths: bool = True,
                    max_step_deg: float = MAX_STEP_DEG) -> list:
    """One record (dict) per method, the path-evaluation JSON.

    Parameters
    ----------
    runs : list of agents.evaluate_path.PathRun
    planners : list of agents.paths.PathPlanner, optional
        Their options go into the records.
    suite : str
    seed : int, default 0
    with_paths : bool, default True
        Include the per-path list ``paths`` (keys :data:`PATH_KEYS`).
    max_step_deg : float, default agents.paths.base.MAX_STEP_DEG
        A path counts as *followed* when every waypoint is solved and no joint moves more than this
        between consecutive waypoints (:meth:`agents.paths.base.PathResult.followed`).

    Returns
    -------
    list of dict
        The keys of :data:`PATH_RECORD_KEYS`: env ("path"), method, planner, options, suite, arm, seed,
        max_step_deg, n_paths, n_waypoints (all paths), n_followed, followed_rate, followed_ci95 (Wilson),
        success_rate (every waypoint solved, whatever the steps), completed_fraction (mean over paths of
        the waypoints solved in order from the first / W), max_joint_step_deg_median / _max (over paths,
        of the largest joint step inside the completed part), ms_per_waypoint (all decision time / all
        waypoints), ms_per_waypoint_median (median over paths), queries_per_waypoint,
        rays_per_waypoint; and ``paths``.
    """
    if not runs:
        return []
    chains = [r.chain for r in runs]
    if any(c is None for c in chains) or any(not c.same_as(chains[0]) for c in chains):
        raise ValueError("runs: expected runs of run_path_suite, all for one arm")
    arm = arm_record(chains[0])
    by_name = {p.name: p for p in (planners or [])}
    records = []
    for name in runs[0].results:
        res = [r.results[name] for r in runs]
        n = len(res)
        W = np.array([x.n_waypoints for x in res])
        fol = [x.followed(max_step_deg) for x in res]
        steps = np.array([x.max_joint_step_deg for x in res], float)
        planner = by_name.get(name)
        rec = {
            "env": "path", "method": name, "planner": planner.describe() if planner else name,
            "options": planner.options() if planner else {}, "suite": suite, "arm": arm, "seed": int(seed),
            "max_step_deg": float(max_step_deg), "n_paths": n, "n_waypoints": int(W.sum()),
            "n_followed": int(sum(fol)), "followed_rate": sum(fol) / n, "followed_ci95": list(wilson(sum(fol), n)),
            "success_rate": sum(bool(x.success) for x in res) / n,
            "completed_fraction": float(np.mean([x.completed / x.n_waypoints for x in res])),
            "max_joint_step_deg_median": float(np.median(steps)), "max_joint_step_deg_max": float(np.max(steps)),
            "ms_per_waypoint": float(sum(x.solve_ms for x in res) / W.sum()),
            "ms_per_waypoint_median": float(np.median([x.ms_per_waypoint for x in res])),
            "queries_per_waypoint": float(sum(x.queries for x in res) / W.sum()),
            "rays_per_waypoint": float(sum(x.rays for x in res) / W.sum()),
        }
        if with_paths:
            rec["paths"] = [{
                "index": r.index, "world": r.world_name, "difficulty": _fin(r.difficulty), "seed": r.seed,
                "n_waypoints": x.n_waypoints, "followed": bool(f), "success": bool(x.success),
                "completed": int(x.completed), "max_joint_step_deg": float(x.max_joint_step_deg),
                "ms_per_waypoint": float(x.ms_per_waypoint), "queries_per_waypoint": float(x.queries_per_waypoint),
                "reason": x.reason} for r, x, f in zip(runs, res, fol)]
        records.append(rec)
    return records


def print_path_table(records, title: str = "", console=None) -> None:
    """The records as a rich table (followed first; rates in %, steps in degrees).

    Parameters
    ----------
    records : list of dict
        :func:`summarize_paths`.
    title : str, optional
    console : rich.console.Console, optional
        Default stdout (at least 130 columns when not a terminal).
    """
    from rich.console import Console
    from rich.table import Table

    if console is None:
        console = Console()
        if not console.is_terminal:
            console = Console(width=max(console.width, 130))
    step = records[0]["max_step_deg"] if records else MAX_STEP_DEG
    table = Table(title=title or None, title_justify="left", header_style="bold")
    for col in ("method", f"followed <={step:g}deg", "95% CI", "solved", "completed", "max step deg med/max",
                "ms/wp", "queries/wp"):
        table.add_column(col, justify="left" if col == "method" else "right", no_wrap=True)
    for r in records:
        lo, hi = r["followed_ci95"]
        table.add_row(r["method"], f"{100 * r['followed_rate']:.1f}%", f"{100 * lo:.0f}-{100 * hi:.0f}%",
                      f"{100 * r['success_rate']:.1f}%", f"{100 * r['completed_fraction']:.1f}%",
                      f"{r['max_joint_step_deg_median']:.1f} / {r['max_joint_step_deg_max']:.1f}",
                      f"{r['ms_per_waypoint']:.2f}", f"{r['queries_per_waypoint']:.1f}")
    console.print(table)
