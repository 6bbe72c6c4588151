"""Figure 8: the distance combinations that satisfy Eq. (10)-(16) and the joint box, and its drawing.

:func:`figure8` runs the determination algorithm of Figure 7 to completion over the grid of Eq. (14),
section by section (:mod:`.narrowing`); :class:`Fig8Result` holds the counts, the per-distance
histograms and a deterministic sample of the passing tuples; :func:`draw` draws them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import time
from dataclasses import dataclass, field

import numpy as np

from gsj_core import Chain, distance_bounds

from .common import DEFAULT_STEP, branch_combinations, branch_name, positive, progress_bar
from .narrowing import Frontier, StageCounts, distance_grid, final_stage, pair_stage, splitmix64
from .space import Cylinder, axis_clearance, point_clearance

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Fig8Result", "figure8", "draw"]


@dataclass(frozen=True)
class Fig8Result:
    """Figure 8: the distance combinations that satisfy Eq. (10)-(16) and the joint box.

    Attributes
    ----------
    step : float
        The grid step.
    clearance_factor : float
        The factor k of d_min > k delta (1 = the envelope test, 2 = Eq. 16 as printed).
    min_clearance : float
        k delta.
    names : tuple of str
        The distances, paper order.
    grids : list of float arrays
        Their Eq. (11) grids.
    full_grid : int
        The size of the full grid (the product of the grid sizes).
    branches : int
        2^(n-2), the branch combinations.
    stages : list of StageCounts
        Per section, the counters (grid_points, evaluated, eq10, eq16, limits).
    evaluated : int
        Candidates actually computed (all sections).
    last_link_clearance : float
        The clearance of link n, fixed by the pose.
    n_combinations : int
        Distance tuples with at least one branch combination passing.
    n_solutions : int
        (Distance tuple, branch combination) pairs passing.
    per_branch : dict
        Passing pairs per branch combination name.
    histograms : list of int arrays
        Per distance, the number of passing tuples at each grid value.
    lower, upper : float arrays
        The smallest and largest passing value of each distance (NaN if none).
    sample : (k, 2n-5) float array
        Passing tuples, a deterministic sample (bottom-k by hash of the tuple).
    seconds, cpu_seconds : float
        Wall and CPU time of this process.
    """

    step: float
    clearance_factor: float
    min_clearance: float
    names: tuple
    grids: list
    full_grid: int
    branches: int
    stages: list
    evaluated: int
    last_link_clearance: float
    n_combinations: int
    n_solutions: int
    per_branch: dict
    histograms: list
    lower: np.ndarray
    upper: np.ndarray
    sample: np.ndarray
    seconds: float
    cpu_seconds: float

    def summary(self) -> dict:
        """The result without its arrays, JSON-ready.

        Returns
        -------
        dict
        """
        return {
            "step": self.step, "clearance_factor": self.clearance_factor, "min_clearance": self.min_clearance,
            "names": list(self.names), "grid_sizes": [len(g) for g in self.grids],
            "grid_ranges": [[float(g[0]), float(g[-1])] for g in self.grids],
            "full_grid": self.full_grid, "full_grid_with_branches": self.full_grid * self.branches,
            "evaluated": self.evaluated, "stages": [s.as_dict() for s in self.stages],
            "last_link_clearance": self.last_link_clearance, "n_combinations": self.n_combinations,
            "n_solutions": self.n_solutions, "per_branch": self.per_branch,
            "lower": [None if np.isnan(v) else float(v) for v in self.lower],
            "upper": [None if np.isnan(v) else float(v) for v in self.upper],
            "seconds": self.seconds, "cpu_seconds": self.cpu_seconds,
        }


@dataclass
class _Tally:
    """What the passing (tuple, branch) codes add up to: counts, histograms, the bottom-k sample."""

    grids: list
    radix: np.ndarray
    sizes: np.ndarray
    sample_size: int
    per_branch: np.ndarray
    hist: list = field(init=False)
    n_comb: int = 0
    n_sol: int = 0
    samp_hash: np.ndarray = field(default_factory=lambda: np.zeros(0, np.uint64))
    samp_code: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    def __post_init__(self):
        self.hist = [np.zeros(s, dtype=np.int64) for s in self.sizes]

    def add(self, codes: np.ndarray) -> None:
        """Count the codes of one batch (a tuple's codes all fall in one batch)."""
        if not len(codes):
            return
        self.n_sol += len(codes)
        uniq = np.unique(codes)
        self.n_comb += len(uniq)
        for d, (r, s) in enumerate(zip(self.radix, self.sizes)):
            self.hist[d] += np.bincount((uniq // r) % s, minlength=s)
        if self.sample_size:
            self.samp_hash = np.concatenate([self.samp_hash, splitmix64(uniq)])
            self.samp_code = np.concatenate([self.samp_code, uniq])
            if len(self.samp_hash) > self.sample_size:
                keep = np.argpartition(self.samp_hash, self.sample_size - 1)[:self.sample_size]
                self.samp_hash, self.samp_code = self.samp_hash[keep], self.samp_code[keep]

    def sample(self) -> np.ndarray:
        """The sampled tuples (k, 2n-5), in code order."""
        order = np.argsort(self.samp_hash, kind="stable")
        codes = np.sort(self.samp_code[order])
        if not len(codes):
            return np.zeros((0, len(self.grids)))
        return np.column_stack([g[(codes // r) % s] for g, r, s in zip(self.grids, self.radix, self.sizes)])

    def extremes(self) -> tuple[np.ndarray, np.ndarray]:
        """The smallest and largest passing value of each distance (NaN if none)."""
        lower = np.array([g[np.nonzero(h)[0][0]] if h.any() else np.nan for g, h in zip(self.grids, self.hist)])
        upper = np.array([g[np.nonzero(h)[0][-1]] if h.any() else np.nan for g, h in zip(self.grids, self.hist)])
        return lower, upper


def _check_args(chain, tip_pose, step, clearance_factor, sample_size):
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if chain.n < 4:
        raise ValueError("chain: figure8 needs n >= 4 (at least one (l_v, l_O) section)")
    step = positive("step", step)
    factor = positive("clearance_factor", clearance_factor)
    if not isinstance(sample_size, (int, np.integer)) or sample_size < 0:
        raise ValueError(f"sample_size: expected a non-negative integer, got {sample_size!r}")
    tip = np.asarray(tip_pose, float)
    if tip.shape != (4, 4):
        raise ValueError(f"tip_pose: expected one 4x4 pose, got shape {tip.shape}")
    return step, factor, tip


def _top_groups(top: Frontier, sizes: np.ndarray) -> tuple[Frontier, list]:
    """The section n-2 candidates sorted by their (l_v, l_O) pair, and the row range of each pair."""
    pair = top.idx[:, 0] * sizes[1] + top.idx[:, 1]
    order = np.argsort(pair, kind="stable")
    top = top.take(order)
    pair = pair[order]
    edges = np.flatnonzero(np.r_[True, pair[1:] != pair[:-1], True])
    return top, list(zip(edges[:-1], edges[1:]))


def _narrow(chain, top, grids, radix, bounds, space, min_clear, stages, tally, progress, step, final_chunk,
            target_rows):
    """Sections n-3 .. 1 on batches of whole (l_v, l_O) groups of the section n-2 candidates, each batch
    aimed at ~``target_rows`` candidates in the last section; the passing codes go to ``tally``."""
    n = chain.n
    top, groups = _top_groups(top, np.array([len(g) for g in grids]))
    per_group = 4                                        # top-level candidates per batch, adapted below
    bar = progress_bar(progress, total=len(top), desc=f"Figure 8 (step {step:g})", unit="cand")
    g = 0
    try:
        while g < len(groups):
            lo_row = groups[g][0]
            g_end = g + 1
            while g_end < len(groups) and groups[g_end][1] - lo_row <= per_group:
                g_end += 1
            front = top.take(slice(lo_row, groups[g_end - 1][1]))
            n_top = len(front)
            g = g_end
            for k, section in enumerate(range(n - 3, 1, -1), start=1):          # middle sections
                front = pair_stage(chain, section, front, grids[2 * k], grids[2 * k + 1], bounds, space,
                                   min_clear, stages[k])
            rows, codes = final_stage(chain, front, grids, radix, bounds, space, min_clear, stages[-1],
                                      tally.per_branch, final_chunk)
            tally.add(codes)
            per_group = int(max(1, min(4 * per_group, target_rows * n_top / max(rows, 1))))
            bar.update(n_top)
    finally:
        bar.close()


def figure8(chain: Chain, tip_pose, space: Cylinder, step: float = DEFAULT_STEP, clearance_factor: float = 1.0,
            sample_size: int = 3000, progress: bool = False, final_chunk: int = 1 << 15,
            target_rows: int = 1 << 20) -> Fig8Result:
    """The determination algorithm of Figure 7, run to completion over the grid of Eq. (14).

    Every distance takes the multiples of ``step`` inside its Eq. (11) interval. A plain grid would
    test all of them (for the paper's arm at 0.001 about 2.6e10 tuples x 8 branch combinations); the
    algorithm narrows section by section instead, i = n-2 down to 1, and keeps only what can still pass:

    1. Eq. (10): for each l_{v,i+1}, only the l_{O,i} grid values inside the interval where the three
       spheres meet (``lO_interval``; ``lv2_interval`` for l_{v,2}) are computed; Delta >= 0 is then
       checked on each (both roots of Eq. 9, a tangent point once).
    2. Eq. (12)-(16): the link fixed by this section (link i+1; links 2 and 1 in section 1; link n by the
       pose) must have clearance d_min > clearance_factor * delta (``clearance_factor=2`` is Eq. 16 as
       printed, 1 the envelope test: the link's points lie within delta of its axis).
    3. Last, the joint box |beta_i|, |gamma_i| <= limit (Eq. 11's "considering the joint limits"), which
       needs all frames from the base: the joint angles of the section-1 candidates are computed in
       batches (Eq. 17-19 and 6, :func:`gsj_core.angles_from_joints`).

    Each test uses only joints already placed, so the result equals testing the full grid (the tests
    compare both at a coarse step). Work is grouped by the (l_{v,n-1}, l_{O,n-2}) pair of the first
    section so that distinct tuples can be counted exactly.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm, n >= 4.
    tip_pose : (4, 4) array_like
        The target ^0T_n.
    space : Cylinder
        The narrow space.
    step : float, optional
        The grid step of every distance (> 0).
    clearance_factor : float, optional
        k of d_min > k delta (> 0).
    sample_size : int, optional
        How many passing tuples to keep as a sample (>= 0).
    progress : bool, optional
        Show a progress bar over the section n-2 candidates.
    final_chunk : int, optional
        Candidates per batch of the last section.
    target_rows : int, optional
        Candidates aimed at per batch in the last section.

    Returns
    -------
    Fig8Result
    """
    step, factor, tip = _check_args(chain, tip_pose, step, clearance_factor, sample_size)
    t0, c0 = time.perf_counter(), time.process_time()
    bounds = distance_bounds(chain)
    grids = distance_grid(chain, step, bounds)
    sizes = np.array([len(g) for g in grids], dtype=np.int64)
    radix = np.concatenate([np.cumprod(sizes[::-1])[::-1][1:], [1]]).astype(np.int64)
    n = chain.n
    min_clear = factor * chain.link_radius
    a_n = tip[:3, 2] / np.linalg.norm(tip[:3, 2])
    p_n = tip[:3, 3]
    p_n1 = p_n - chain.lengths[-1] * a_n                                            # Eq. (4)
    last_clear = float(axis_clearance(space, p_n1, p_n))
    base_clear = float(point_clearance(space, np.zeros(3)))
    stages = [StageCounts(i) for i in range(n - 2, 0, -1)]
    tally = _Tally(grids, radix, sizes, sample_size, np.zeros(2 ** (n - 2), dtype=np.int64))
    if last_clear > min_clear and base_clear > min_clear:         # link n (fixed by the pose), O_0
        start = np.zeros((1, n + 1, 3))                           # section n-2: its two points are fixed
        start[0, n - 1], start[0, n] = p_n1, p_n
        top = Frontier(np.zeros((1, 0), np.int64), np.zeros((1, 0), bool), start, n - 1)
        top = pair_stage(chain, n - 2, top, grids[0], grids[1], bounds, space, min_clear, stages[0])
        _narrow(chain, top, grids, radix, bounds, space, min_clear, stages, tally, progress, step,
                final_chunk, target_rows)
    lower, upper = tally.extremes()
    names = {branch_name(b): int(c) for b, c in zip(branch_combinations(chain), tally.per_branch)}
    return Fig8Result(step, factor, min_clear, bounds.names, grids, int(np.prod(sizes)), 2 ** (n - 2), stages,
                      int(sum(s.evaluated for s in stages)), last_clear, int(tally.n_comb), int(tally.n_sol), names,
                      tally.hist, lower, upper, tally.sample(), time.perf_counter() - t0, time.process_time() - c0)


def draw(f8: Fig8Result, f8_printed: Fig8Result, summary: dict) -> "Figure":
    """Figure 8 drawn: parallel coordinates of the sample of passing tuples (each axis scaled to its
    Eq. (11) grid) with the Section 4.1 distances, and the histogram of each distance.

    Parameters
    ----------
    f8 : Fig8Result
        Figure 8 with the envelope test (d_min > delta).
    f8_printed : Fig8Result
        Figure 8 with Eq. (16) as printed (d_min > 2 delta), for the title.
    summary : dict
        The :func:`gsj_paper.reproduce.reproduce` summary (its ``distances``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    names = list(f8.names)
    lo = np.array([g[0] for g in f8.grids])
    hi = np.array([g[-1] for g in f8.grids])
    fig = plt.figure(figsize=(12, 7.5), layout="constrained")
    gs = fig.add_gridspec(2, len(names), height_ratios=[1.4, 1])
    ax = fig.add_subplot(gs[0, :])
    x = np.arange(len(names))
    paper = np.array(summary["distances"])
    if len(f8.sample):
        y = (f8.sample - lo) / (hi - lo)
        ax.plot(x, y.T, color="tab:blue", alpha=min(0.5, 30.0 / len(y)), lw=0.6)
    ax.plot(x, (paper - lo) / (hi - lo), color="tab:red", lw=2.5, marker="o", label="Section 4.1 distances")
    for k in x:
        ax.axvline(k, color="0.3", lw=0.8)
        ax.text(k, -0.06, f"{lo[k]:.3f}", ha="center", va="top", fontsize=8)
        ax.text(k, 1.06, f"{hi[k]:.3f}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, names)
    ax.set_yticks([])
    ax.set_ylim(-0.15, 1.15)
    ax.set_xlim(-0.3, len(names) - 0.7)
    ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"Figure 8: {f8.n_combinations:,} distance tuples ({f8.n_solutions:,} with branch combinations) pass "
                 f"Eq. (10)-(15), d_min > delta and the joint box (grid step {f8.step:g})\n"
                 f"top: {len(f8.sample)} of them, each axis spanning its Eq. (11) grid; bottom: how many tuples take "
                 f"each value. With d_min > 2 delta (Eq. 16 as printed): {f8_printed.n_combinations} tuples.",
                 fontsize=10)
    for k, nm in enumerate(names):
        a = fig.add_subplot(gs[1, k])
        a.bar(f8.grids[k], f8.histograms[k], width=f8.step, color="tab:blue")
        a.axvline(paper[k], color="tab:red", lw=1.5)
        a.set_xlim(lo[k] - f8.step, hi[k] + f8.step)
        a.set_xlabel(nm)
        a.tick_params(labelsize=7)
        if k == 0:
            a.set_ylabel("passing tuples")
    return fig
