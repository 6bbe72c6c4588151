"""The picture of a path evaluation (``gsj evaluate --env path --out DIR``): one figure, three panels, one
colour per method (matplotlib, Agg)."""

from __future__ import annotations

import numpy as np

from .plots import METHOD_COLOURS, pyplot, save_figure

__all__ = ["plot_path_evaluation", "PATH_METHOD_COLOURS"]

#: the path methods' colours (the reach methods' where the names agree)
PATH_METHOD_COLOURS = {**METHOD_COLOURS, "independent": "#2ca02c", "continuation": "#1f77b4"}
_CYCLE = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#ff7f0e")


def _colour(name: str, k: int) -> str:
    return PATH_METHOD_COLOURS.get(name.split(":")[0], _CYCLE[k % len(_CYCLE)])


def plot_path_evaluation(records, path: str, title: str = "") -> str:
    """How far and how smoothly each method follows the suite's paths, and at what cost.

    Left: the share of paths completed at least up to each fraction of their waypoints (a line per
    method; 1.0 is the whole path). Middle: per method the share of paths followed (every waypoint
    solved, every joint step within the records' ``max_step_deg``), all solved (steps not counted) and
    the mean completed fraction (bars). Right: followed rate against decision time per waypoint (log),
    with the 95% interval and the collision queries per waypoint.

    Parameters
    ----------
    records : list of dict
        :func:`agents.report_path.summarize_paths` (with ``paths``).
    path : str
        The PNG to write.
    title : str, optional

    Returns
    -------
    str
        ``path``.
    """
    plt = pyplot()
    fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.4), gridspec_kw={"width_ratios": [1.1, 1.1, 1]})
    xs = np.linspace(0.0, 1.0, 101)
    for k, rec in enumerate(records):
        frac = np.array([p["completed"] / p["n_waypoints"] for p in rec["paths"]], float)
        ys = [100.0 * np.mean(frac >= x - 1e-12) for x in xs]
        ax.plot(xs, ys, color=_colour(rec["method"], k), lw=2, label=rec["method"])
    ax.set_xlabel("fraction of the path's waypoints completed in order")
    ax.set_ylabel("paths (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left", framealpha=0.9)
    ax.set_title("how far along the paths", fontsize=10)

    names = [r["method"] for r in records]
    step = records[0]["max_step_deg"] if records else 5.0
    groups = ((f"followed (steps <= {step:g} deg)", "followed_rate", 1.0), ("all waypoints solved", "success_rate", 0.6),
              ("completed fraction", "completed_fraction", 0.3))
    width = 0.8 / len(groups)
    x0 = np.arange(len(names))
    for g, (label, key, alpha) in enumerate(groups):
        vals = [100 * r[key] for r in records]
        bars = ax2.bar(x0 + (g - 1) * width, vals, width, alpha=alpha, label=label,
                       color=[_colour(nm, k) for k, nm in enumerate(names)], edgecolor="black", linewidth=0.4)
        for bar, v in zip(bars, vals):
            ax2.annotate(f"{v:.0f}", (bar.get_x() + bar.get_width() / 2, bar.get_height()), textcoords="offset points",
                         xytext=(0, 2), ha="center", fontsize=7)
    ax2.set_xticks(x0)
    ax2.set_xticklabels(names, rotation=15 if max((len(n) for n in names), default=0) > 8 else 0, ha="right"
                        if max((len(n) for n in names), default=0) > 8 else "center", fontsize=8)
    ax2.set_ylabel("%")
    ax2.set_ylim(0, 130)
    ax2.set_yticks(range(0, 101, 20))
    ax2.grid(alpha=0.3, axis="y")
    ax2.legend(fontsize=7, loc="upper center", ncol=3, framealpha=0.9)
    ax2.set_title("followed / solved / completed per method", fontsize=10)

    for k, rec in enumerate(records):
        lo, hi = rec["followed_ci95"]
        y = 100 * rec["followed_rate"]
        x = max(rec["ms_per_waypoint"], 1e-3)
        ax3.errorbar([x], [y], yerr=[[max(0.0, y - 100 * lo)], [max(0.0, 100 * hi - y)]], fmt="o", color=_colour(rec["method"], k),
                     ms=8, capsize=3)
        ax3.annotate(f"{rec['method']}\n{rec['queries_per_waypoint']:.0f} q/wp", (x, y), textcoords="offset points",
                     xytext=(6, 6 + 10 * (k % 3)), fontsize=7)
    ax3.set_xscale("log")
    tx = [max(r["ms_per_waypoint"], 1e-3) for r in records]
    if tx:
        ax3.set_xlim(min(tx) / 2.5, max(tx) * 4)
    ax3.set_xlabel("decision time per waypoint (ms, log)")
    ax3.set_ylabel("paths followed (%)")
    ax3.set_ylim(-3, 112)
    ax3.grid(alpha=0.3, which="both")
    ax3.set_title("followed against cost", fontsize=10)
    n = records[0]["n_paths"] if records else 0
    fig.suptitle(f"{title}  ({n} paths)" if title else f"{n} paths", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path)
