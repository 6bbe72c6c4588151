"""Section 4 of Lou et al., Appl. Sci. 2021, 11, 1277, recomputed: the data of Figures 8-13 and the claims.

Pure functions over numpy arrays; each figure is one function returning data (plots live in
``agents.cmd_paper``). The arm is ``Chain.paper()`` (n = 5, l_i = 1, alpha_i = 9 deg, +/-25 deg box,
envelope delta = 0.2), the target the Section 4.1 pose (``gsj_core.paper.tip_pose``) and the narrow
space the cylinder of radius 0.55 of ``gsj_core.paper.narrow_space`` (the paper does not say where
its cylinder is).

What is where
-------------
* Eq. (12)-(16), the link/boundary test: :class:`Cylinder`, :func:`point_clearance`,
  :func:`segment_clearance` (exact), :func:`segment_clearance_sampled` (Eq. 15 as printed),
  :func:`link_clearances`.
* Figure 7 / Figure 8, the determination of the distances: :func:`distance_grid`, :func:`figure8`
  (successive narrowing, section by section: Eq. 11 grid, Eq. 10 as an admissible interval, Eq. 16
  on each link as soon as it is fixed, the joint box at the end).
* Section 4.1, one pose, every branch: :func:`check_pose`.
* Figure 9, the l_v4 sweep: :func:`figure9`.
* Figures 10-12 and 13, paths with constant distances: :func:`straight_path`, :func:`circle_path`,
  :func:`follow_path`, :func:`track_branch` (branches followed by continuity).
* Eq. (8)-(9) as printed: :func:`eq8_denominator`, :func:`paper_labels`, :func:`paper_formula_error`.
* Eq. (16) and the cylinder: :func:`enclosing_cylinder`.
* Everything at once, JSON-ready: :func:`reproduce`; the table of claims: :func:`claims`.

Branch combinations are ordered as ``itertools.product([True, False], repeat=n-2)`` (sections
i = n-2 .. 1, True = the positive side of the plane (O_0, O_{i+1}, O_{i+2}), gsj_core's convention)
and written as strings such as ``"+-+"``.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from gsj_core import (Chain, angles_from_joints, distance_bounds, lO_interval, lv2_interval, solve, sphere_intersection,
                      sphere_intersection_paper)
from gsj_core import paper as paper_case

__all__ = [
    "Cylinder", "point_clearance", "segment_clearance", "segment_clearance_sampled", "link_clearances",
    "branch_combinations", "branch_name", "distance_grid", "Fig8Result", "figure8", "PoseCheck",
    "check_pose", "Fig9Result", "figure9", "track_branch", "PathLeg", "PathResult", "follow_path",
    "straight_path", "circle_path", "eq8_denominator", "paper_labels", "paper_formula_error",
    "denominator_crossings", "enclosing_cylinder", "eq11_check", "Reproduction", "reproduce", "claims",
    "claims_markdown", "PAPER_EQ11_LOWER", "PAPER_STEP", "DEFAULT_STEP", "FIG9_LAST",
]

#: the lower bounds of Eq. (11) as printed in Section 4 (l_v4, l_O3, l_v3, l_O2, l_v2)
PAPER_EQ11_LOWER = (0.6282, 2.6431, 0.6282, 1.9086, 0.6282)
#: the grid step of Section 4.1 (Delta l = Delta u = 0.001)
PAPER_STEP = 0.001
#: the coarse step used by default
DEFAULT_STEP = 0.005
#: the printed end of the Figure 9 sweep; 1.9989 - 1.9573 = 0.0416 is not a multiple of the printed 0.001
#: step, so gsj_core.paper.FIG9_LV4 stops at 1.9983 and the sweep here appends 1.9989
FIG9_LAST = 1.9989


def _positive(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a positive number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: expected a positive finite number, got {value!r}")
    return v


def _progress(progress: bool, **kw):
    from tqdm.auto import tqdm
    return tqdm(disable=not progress, leave=False, dynamic_ncols=True, **kw)


# ------------------------------------------------------------------------------ the narrow space
@dataclass(frozen=True)
class Cylinder:
    """A closed cylinder: axis from ``start`` to ``end`` (3-vectors), ``radius`` > 0.

    The boundary of Eq. (12) is its lateral surface and its two caps.
    """

    start: np.ndarray
    end: np.ndarray
    radius: float

    def __post_init__(self):
        start = np.asarray(self.start, float)
        end = np.asarray(self.end, float)
        if start.shape != (3,) or end.shape != (3,) or not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
            raise ValueError("Cylinder: expected finite 3-vectors for start and end")
        if np.linalg.norm(end - start) <= 0:
            raise ValueError("Cylinder: start and end must differ")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "radius", _positive("Cylinder.radius", self.radius))

    @classmethod
    def from_dict(cls, d: dict) -> "Cylinder":
        """From ``{'start', 'end', 'radius'}`` (the form of ``gsj_core.paper.narrow_space()``)."""
        return cls(d["start"], d["end"], d["radius"])

    @classmethod
    def paper(cls) -> "Cylinder":
        """The Section 4.1 narrow space as placed by ``gsj_core.paper.narrow_space``."""
        return cls.from_dict(paper_case.narrow_space())

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
    def axis(self) -> np.ndarray:
        return (self.end - self.start) / self.length

    def as_dict(self) -> dict:
        return {"start": self.start.tolist(), "end": self.end.tolist(), "radius": self.radius}


def point_clearance(space: Cylinder, points) -> np.ndarray:
    """Signed distance from each point (..., 3) to the boundary of ``space``: positive inside.

    For a point inside, the nearest boundary point is on the lateral surface (distance R - rho, rho the
    distance from the axis) or on a cap (distance along the axis), so this is Eq. (12)'s
    ``min_v |A - C_v|``. Eq. (12) as printed is unsigned and cannot tell a point outside from one inside;
    here outside is negative.
    """
    p = np.asarray(points, float)
    (sx, sy, sz), (ux, uy, uz) = space.start, space.axis
    px, py, pz = p[..., 0] - sx, p[..., 1] - sy, p[..., 2] - sz
    t = px * ux + py * uy + pz * uz
    rx, ry, rz = px - t * ux, py - t * uy, pz - t * uz
    rho = np.sqrt(rx * rx + ry * ry + rz * rz)
    return np.minimum(space.radius - rho, np.minimum(t, space.length - t))


def segment_clearance(space: Cylinder, p0, p1) -> np.ndarray:
    """Eq. (12)-(13) exactly: min over u in [0, 1] of the clearance of A(u) = p0 + u (p1 - p0).

    The clearance min(R - rho, t, L - t) is concave along a segment (rho is convex, t linear), so its
    minimum over the link is at an end: the minimum of the two end clearances. Eq. (15)'s sampling
    of u therefore returns the same value (:func:`segment_clearance_sampled`).
    """
    return np.minimum(point_clearance(space, p0), point_clearance(space, p1))


def segment_clearance_sampled(space: Cylinder, p0, p1, du: float = PAPER_STEP) -> np.ndarray:
    """Eq. (15) as printed: u = k du, k = 0..N_u; the minimum clearance over those points."""
    du = _positive("du", du)
    u = np.linspace(0.0, 1.0, int(round(1.0 / du)) + 1)
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    pts = p0[..., None, :] + u[:, None] * (p1 - p0)[..., None, :]
    return point_clearance(space, pts).min(axis=-1)


def link_clearances(space: Cylinder, joints) -> np.ndarray:
    """Clearance of every link (..., n) of configurations with centres ``joints`` (..., n+1, 3):
    link i runs from O_{i-1} to O_i (Eq. 13). NaN where the joints are NaN."""
    j = np.asarray(joints, float)
    return segment_clearance(space, j[..., :-1, :], j[..., 1:, :])


# ------------------------------------------------------------------------------------- branches
def branch_combinations(chain: Chain) -> np.ndarray:
    """All 2^(n-2) branch combinations, (K, n-2) bool, sections i = n-2 .. 1, True first."""
    return np.array(list(itertools.product([True, False], repeat=chain.n_sections)), dtype=bool)


def branch_name(bits) -> str:
    """'+' for True, '-' for False, sections i = n-2 .. 1, e.g. '+-+'."""
    return "".join("+" if b else "-" for b in np.asarray(bits, bool).ravel())


def _branch_code(bits: np.ndarray) -> np.ndarray:
    """Index of a branch combination in :func:`branch_combinations` order (True = 0)."""
    k = bits.shape[-1]
    weights = 1 << np.arange(k - 1, -1, -1)
    return ((~bits).astype(np.int64) * weights).sum(axis=-1)


# ------------------------------------------------------------------------------ Figure 7 / 8
def distance_grid(chain: Chain, step: float, bounds=None) -> list[np.ndarray]:
    """Eq. (11) and (14): for each distance (paper order) the multiples of ``step`` inside its Eq. (11)
    interval [lower, upper] (lower from the joint limits, not the printed 0.6282)."""
    step = _positive("step", step)
    b = bounds if bounds is not None else distance_bounds(chain)
    grids = []
    for lo, hi, name in zip(b.lower, b.upper, b.names):
        k0 = int(np.ceil(lo / step - 1e-9))
        k1 = int(np.floor(hi / step + 1e-9))
        if k1 < k0:
            raise ValueError(f"step: {step:g} leaves no grid value of {name} inside its Eq. (11) interval "
                             f"[{lo:.4f}, {hi:.4f}]")
        grids.append(np.round(np.arange(k0, k1 + 1) * step, 12))
    return grids


def _expand(lo, hi, ok, grid, tol=1e-9):
    """Rows and grid indices of the grid values inside [lo - tol, hi + tol] of each row where ok."""
    jlo = np.searchsorted(grid, lo - tol, side="left")
    jhi = np.searchsorted(grid, hi + tol, side="right")
    cnt = np.where(ok, np.maximum(jhi - jlo, 0), 0)
    total = int(cnt.sum())
    row = np.repeat(np.arange(cnt.size), cnt)
    offs = np.cumsum(cnt) - cnt
    j = np.arange(total) - np.repeat(offs, cnt) + np.repeat(jlo, cnt)
    return row, j


def _splitmix64(x: np.ndarray) -> np.ndarray:
    z = x.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@dataclass
class _Frontier:
    """Candidates after sections n-2 .. i: grid indices of the distances fixed so far (M, k), branch bits
    (M, j) and the joint centres (M, n+1, 3), O_i .. O_n placed (O_0 = 0, the rest not yet)."""

    idx: np.ndarray
    bits: np.ndarray
    joints: np.ndarray
    section: int                  # the section placed last (its O_i is joints[:, section])

    def __len__(self):
        return len(self.idx)

    def take(self, sel):
        return _Frontier(self.idx[sel], self.bits[sel], self.joints[sel], self.section)


@dataclass
class _Stage:
    """Counters of one section of the narrowing."""

    section: int
    grid_points: int = 0       # parents x grid values x 2 branches: what a plain grid would test
    evaluated: int = 0         # candidates inside the Eq. (10) interval, actually computed
    eq10: int = 0              # the spheres meet (Delta >= 0, unique point)
    eq16: int = 0              # and the newly fixed link(s) clear the boundary
    limits: int = 0            # (last section only) and every joint inside the box

    def as_dict(self):
        return dict(self.__dict__)


def _place(chain, front: _Frontier, row, section, r0, lv, space, min_clear, stage: _Stage):
    """O_i = three spheres (Eq. 7) about O_0 (radius r0 = l_{O,i}), O_{i+1} (l_{i+1}), O_{i+2} (lv) for the
    parent rows ``row``, both roots (a tangent point once); keeps the roots whose new link i+1 clears the
    boundary (Eq. 12-16). O_{i+1} was tested with link i+2 already and the clearance of a link is that of
    its worse end (:func:`segment_clearance`), so testing the new point O_i is the link test.
    Returns (parent rows, branch bits, new points) of the survivors."""
    c1 = front.joints[row, section + 1]
    c2 = front.joints[row, section + 2]
    x = sphere_intersection(np.zeros(3), r0, c1, chain.lengths[section], c2, lv)
    good = x.exists & ~x.degenerate
    valid = np.concatenate([good, good & ~x.tangent])
    pts = np.concatenate([x.plus, x.minus])
    clear = np.where(valid, point_clearance(space, pts), -np.inf)
    keep = clear > min_clear
    stage.evaluated += 2 * len(row)
    stage.eq10 += int(valid.sum())
    stage.eq16 += int(keep.sum())
    rows2 = np.concatenate([row, row])[keep]
    branch = np.concatenate([np.ones(len(row), bool), np.zeros(len(row), bool)])[keep]
    return rows2, branch, pts[keep], keep


def _pair_stage(chain, section, front: _Frontier, grid_v, grid_o, bounds, space, min_clear, stage: _Stage):
    """Section i >= 2: l_{v,i+1} from its grid, l_{O,i} from the grid values inside its Eq. (10)
    interval (lO_interval: the spheres cannot miss), O_i by three spheres (Eq. 7), both roots, then
    Eq. (16) on link i+1 = O_i O_{i+1}."""
    m, gv = len(front), len(grid_v)
    c1 = np.repeat(front.joints[:, section + 1], gv, axis=0)
    c2 = np.repeat(front.joints[:, section + 2], gv, axis=0)
    lv = np.tile(grid_v, m)
    stage.grid_points += 2 * m * gv * len(grid_o)
    lo, hi, ok = lO_interval(chain, section, c1, c2, lv, bounds)
    row, j = _expand(lo, hi, ok, grid_o)
    parent, a = row // gv, row % gv
    rows2, branch, pts, keep = _place(chain, front, parent, section, grid_o[j], lv[row], space, min_clear, stage)
    a2 = np.concatenate([a, a])[keep]
    j2 = np.concatenate([j, j])[keep]
    joints = front.joints[rows2].copy()
    joints[:, section] = pts
    return _Frontier(np.column_stack([front.idx[rows2], a2, j2]), np.column_stack([front.bits[rows2], branch]),
                     joints, section)


@dataclass(frozen=True)
class Fig8Result:
    """Figure 8: the distance combinations that satisfy Eq. (10)-(16) and the joint box.

    step, clearance_factor, min_clearance : the grid step, the factor k of d_min > k delta (1 = the
        envelope test, 2 = Eq. 16 as printed) and k delta.
    names, grids : the distances (paper order) and their Eq. (11) grids.
    full_grid : size of the full grid (product of the grid sizes), branches : 2^(n-2) combinations.
    stages : per section, counters (grid_points, evaluated, eq10, eq16, limits).
    evaluated : candidates actually computed (all sections); last_link_clearance : clearance of link n,
        fixed by the pose.
    n_combinations : distance tuples with at least one branch combination passing.
    n_solutions : (distance tuple, branch combination) pairs passing; per_branch : those per combination.
    histograms : per distance, the number of passing tuples at each grid value.
    lower, upper : the smallest and largest passing value of each distance (NaN if none).
    sample : (k, 2n-5) passing tuples, a deterministic sample (bottom-k by hash of the tuple).
    seconds, cpu_seconds : wall and CPU time of this process.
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
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if chain.n < 4:
        raise ValueError("chain: figure8 needs n >= 4 (at least one (l_v, l_O) section)")
    step = _positive("step", step)
    factor = _positive("clearance_factor", clearance_factor)
    if not isinstance(sample_size, (int, np.integer)) or sample_size < 0:
        raise ValueError(f"sample_size: expected a non-negative integer, got {sample_size!r}")
    t0, c0 = time.perf_counter(), time.process_time()
    tip = np.asarray(tip_pose, float)
    if tip.shape != (4, 4):
        raise ValueError(f"tip_pose: expected one 4x4 pose, got shape {tip.shape}")
    bounds = distance_bounds(chain)
    grids = distance_grid(chain, step, bounds)
    sizes = np.array([len(g) for g in grids], dtype=np.int64)
    radix = np.concatenate([np.cumprod(sizes[::-1])[::-1][1:], [1]]).astype(np.int64)
    n = chain.n
    min_clear = factor * chain.link_radius
    a_n = tip[:3, 2] / np.linalg.norm(tip[:3, 2])
    p_n = tip[:3, 3]
    p_n1 = p_n - chain.lengths[-1] * a_n                                            # Eq. (4)
    last_clear = float(segment_clearance(space, p_n1, p_n))
    base_clear = float(point_clearance(space, np.zeros(3)))
    stages = [_Stage(i) for i in range(n - 2, 0, -1)]
    per_branch = np.zeros(2 ** (n - 2), dtype=np.int64)
    hist = [np.zeros(s, dtype=np.int64) for s in sizes]
    n_comb = n_sol = 0
    evaluated = 0
    samp_hash = np.zeros(0, np.uint64)
    samp_code = np.zeros(0, np.int64)

    def result():
        lower = np.array([g[np.nonzero(h)[0][0]] if h.any() else np.nan for g, h in zip(grids, hist)])
        upper = np.array([g[np.nonzero(h)[0][-1]] if h.any() else np.nan for g, h in zip(grids, hist)])
        order = np.argsort(samp_hash, kind="stable")
        codes = np.sort(samp_code[order])
        sample = np.column_stack([g[(codes // r) % s] for g, r, s in zip(grids, radix, sizes)]) \
            if len(codes) else np.zeros((0, len(grids)))
        names = {branch_name(b): int(c) for b, c in zip(branch_combinations(chain), per_branch)}
        return Fig8Result(step, factor, min_clear, bounds.names, grids, int(np.prod(sizes)), 2 ** (n - 2), stages,
                          int(sum(s.evaluated for s in stages)), last_clear, int(n_comb), int(n_sol), names,
                          hist, lower, upper, sample, time.perf_counter() - t0, time.process_time() - c0)

    if not (last_clear > min_clear and base_clear > min_clear):   # link n (fixed by the pose), O_0
        return result()

    # section n-2: its two points are fixed by the pose
    start = np.zeros((1, n + 1, 3))
    start[0, n - 1], start[0, n] = p_n1, p_n
    top = _Frontier(np.zeros((1, 0), np.int64), np.zeros((1, 0), bool), start, n - 1)
    top = _pair_stage(chain, n - 2, top, grids[0], grids[1], bounds, space, min_clear, stages[0])
    # group by the (l_v, l_O) pair of section n-2 so that distinct tuples are counted within a batch
    pair = top.idx[:, 0] * sizes[1] + top.idx[:, 1]
    order = np.argsort(pair, kind="stable")
    top = top.take(order)
    pair = pair[order]
    bounds_of_groups = np.flatnonzero(np.r_[True, pair[1:] != pair[:-1], True])
    groups = list(zip(bounds_of_groups[:-1], bounds_of_groups[1:]))
    per_group = 4                                        # top-level candidates per batch, adapted below
    bar = _progress(progress, total=len(top), desc=f"Figure 8 (step {step:g})", unit="cand")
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
                front = _pair_stage(chain, section, front, grids[2 * k], grids[2 * k + 1], bounds, space,
                                    min_clear, stages[k])
            rows, codes = _final_stage(chain, tip, front, grids, radix, bounds, space, min_clear, stages[-1],
                                       per_branch, final_chunk)
            evaluated += rows
            if len(codes):
                n_sol += len(codes)
                uniq = np.unique(codes)
                n_comb += len(uniq)
                for d, (r, s) in enumerate(zip(radix, sizes)):
                    hist[d] += np.bincount((uniq // r) % s, minlength=s)
                if sample_size:
                    hsh = _splitmix64(uniq)
                    samp_hash = np.concatenate([samp_hash, hsh])
                    samp_code = np.concatenate([samp_code, uniq])
                    if len(samp_hash) > sample_size:
                        keep = np.argpartition(samp_hash, sample_size - 1)[:sample_size]
                        samp_hash, samp_code = samp_hash[keep], samp_code[keep]
            # aim the next batch at ~target_rows candidates in the last section
            per_group = int(max(1, min(4 * per_group, target_rows * n_top / max(rows, 1))))
            bar.update(n_top)
    finally:
        bar.close()
    return result()


#: rows per call of the joint-angle kernel (its temporaries stay in cache)
_ANGLE_CHUNK = 16384


def _final_stage(chain, tip, front: _Frontier, grids, radix, bounds, space, min_clear, stage: _Stage,
                 per_branch, chunk):
    """Section 1: l_{v,2} from the grid values inside its Eq. (10) interval (lv2_interval), O_1 by three
    spheres (Eq. 7, l_{O,1} = l_1), both roots; Eq. (16) on links 2 and 1; then the joint angles
    (Eq. 17-19, 6; gsj_core.angles_from_joints) and the joint box.
    Returns (candidates evaluated, codes of the passing (tuple, branch) pairs)."""
    grid = grids[-1]
    stage.grid_points += 2 * len(front) * len(grid)
    lo, hi, ok = lv2_interval(chain, front.joints[:, 2], front.joints[:, 3], bounds)
    jlo = np.searchsorted(grid, lo - 1e-9, side="left")
    jhi = np.searchsorted(grid, hi + 1e-9, side="right")
    cnt = np.where(ok, np.maximum(jhi - jlo, 0), 0)
    csum = np.cumsum(cnt)
    out = []
    evaluated = 0
    start = 0
    while start < len(front):
        base = csum[start - 1] if start else 0
        stop = max(int(np.searchsorted(csum, base + chunk, side="right")), start + 1)
        sub = slice(start, stop)
        row, j = _expand(lo[sub], hi[sub], ok[sub], grid)
        start = stop
        if not len(row):
            continue
        row = row + sub.start
        evaluated += 2 * len(row)
        rows2, branch, pts, keep = _place(chain, front, row, 1, chain.lengths[0], grid[j], space, min_clear, stage)
        if not len(rows2):
            continue
        joints = front.joints[rows2].copy()
        joints[:, 1] = pts
        inside = np.empty(len(joints), bool)
        for k in range(0, len(joints), _ANGLE_CHUNK):         # cache-sized batches of the angle kernel
            beta, gamma = angles_from_joints(chain, joints[k:k + _ANGLE_CHUNK])
            inside[k:k + _ANGLE_CHUNK] = chain.within_limits(beta, gamma)
        stage.limits += int(inside.sum())
        if inside.any():
            bits = np.column_stack([front.bits[rows2], branch])[inside]
            per_branch += np.bincount(_branch_code(bits), minlength=len(per_branch))
            idx = np.column_stack([front.idx[rows2], np.concatenate([j, j])[keep]])[inside]
            out.append((idx * radix).sum(axis=1))
    return evaluated, (np.concatenate(out) if out else np.zeros(0, np.int64))


# ---------------------------------------------------------------------------------- Section 4.1
@dataclass(frozen=True)
class PoseCheck:
    """One pose, one distance vector, every branch combination (K of them, gsj_core order).

    branches : (K, n-2) bool; names : e.g. '+-+'; solution : the gsj_core Solution (K,).
    paper_names : the same combinations named by the sign of Eq. (9) as printed (:func:`paper_labels`).
    max_angle : (K,) largest |beta|, |gamma| (rad); clearance : (K, n) per link; min_clearance : (K,).
    position_error, approach_error : (K,) against ``reference`` (default: the pose solved).
    """

    branches: np.ndarray
    names: list
    solution: object
    paper_names: list
    max_angle: np.ndarray
    clearance: np.ndarray
    min_clearance: np.ndarray
    position_error: np.ndarray
    approach_error: np.ndarray

    def rows(self, min_clear: float) -> list:
        s = self.solution
        out = []
        for k, name in enumerate(self.names):
            out.append({
                "branch": name, "paper_signs": self.paper_names[k], "feasible": bool(s.feasible[k]), "within_limits": bool(s.within_limits[k]),
                "max_angle_deg": float(np.degrees(self.max_angle[k])),
                "roll_error_deg": float(np.degrees(s.roll_error[k])),
                "min_clearance": float(self.min_clearance[k]),
                "collision_free": bool(self.min_clearance[k] > min_clear),
                "position_error": float(self.position_error[k]), "approach_error": float(self.approach_error[k]),
                "beta_deg": np.degrees(s.beta[k]).round(4).tolist(),
                "gamma_deg": np.degrees(s.gamma[k]).round(4).tolist(),
            })
        return out


def check_pose(chain: Chain, tip_pose, distances, space: Cylinder, reference=None) -> PoseCheck:
    """Solve ``tip_pose`` for ``distances`` in every branch combination (Eq. 4, 7-9, 17-19, 6), with the
    joint box and the link clearances (Eq. 12-16). The errors are measured by the forward kinematics
    of the solved angles against ``reference`` (e.g. the pose as printed, to 4 decimals)."""
    from gsj_core import forward
    br = branch_combinations(chain)
    s = solve(chain, tip_pose, distances, br)
    max_angle = np.maximum(np.abs(s.beta), np.abs(s.gamma)).max(axis=-1)
    clear = link_clearances(space, s.joints)
    ref = np.asarray(tip_pose if reference is None else reference, float)
    with np.errstate(invalid="ignore"):
        fk = forward(chain, np.nan_to_num(s.beta), np.nan_to_num(s.gamma))[:, -1]
    pos = np.where(s.feasible, np.linalg.norm(fk[:, :3, 3] - ref[:3, 3], axis=-1), np.nan)
    app = np.where(s.feasible, np.linalg.norm(fk[:, :3, 2] - ref[:3, 2], axis=-1), np.nan)
    labels = paper_labels(s.joints)
    return PoseCheck(br, [branch_name(b) for b in br], s, [branch_name(b) for b in labels], max_angle, clear,
                     clear.min(axis=-1), pos, app)


# --------------------------------------------------------------------------------------- Figure 9
@dataclass(frozen=True)
class Fig9Result:
    """Figure 9: l_v,n-1 swept, the other distances held, every branch combination.

    values : (S,) the swept l_v,n-1; distances : (S, 2n-5); branches, names : as PoseCheck.
    joints (S, K, n+1, 3), beta, gamma (S, K, n), feasible, within_limits, collision_free (S, K),
    min_clearance (S, K), roll_error (S, K) rad, pose_error (S, K) the larger of the position and approach
    errors of the forward kinematics of the solved angles.
    solvable : (S,) some combination exists at that value; edges : the values (refined by bisection)
        where solvability changes between samples.
    whole_sweep : names of the combinations within the limits at every solvable value (what the paper's
        text says its figure shows); collision_free_range : per name, the (first, last) value of the
        longest run of values that are within the limits and collision-free, or None.
    last_link_motion : largest displacement of O_{n-1} and O_n over the sweep ("link 5 unchanged").
    paper_choice : per combination of Eq. (9) signs as printed (a fixed "+"/"-" per section, what a
        direct implementation of Eq. 9 returns), {'index': (S,) the gsj_core combination it picks at each
        value (-1: none), 'within_limits': how many solvable values are inside the box, 'jumps': [(value
        before, value after, largest joint displacement)] where it switches configuration}.
    """

    values: np.ndarray
    distances: np.ndarray
    branches: np.ndarray
    names: list
    joints: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    feasible: np.ndarray
    within_limits: np.ndarray
    collision_free: np.ndarray
    min_clearance: np.ndarray
    roll_error: np.ndarray
    pose_error: np.ndarray
    solvable: np.ndarray
    edges: list
    whole_sweep: list
    collision_free_range: dict
    last_link_motion: float
    paper_choice: dict


def _longest_run(mask: np.ndarray):
    """(first, last) index of the longest run of True, or None."""
    best, cur, start = None, 0, 0
    for i, m in enumerate(mask):
        if m:
            if cur == 0:
                start = i
            cur += 1
            if best is None or cur > best[1] - best[0] + 1:
                best = (start, i)
        else:
            cur = 0
    return best


def figure9(chain: Chain, tip_pose, space: Cylinder, values, others, index: int = 0) -> Fig9Result:
    """Section 4.1, Figure 9: distances[index] takes ``values`` (the paper: l_v4 = 1.9573 .. 1.9989 step
    0.001), the others are ``others`` (2n-6 values in paper order without that one; the paper: 2.9249,
    1.9706, 1.9730, 1.9690); all branch combinations are solved (Eq. 9) and checked (joint box, Eq. 16)."""
    vals = np.asarray(values, float).ravel()
    oth = np.asarray(others, float).ravel()
    if vals.size == 0:
        raise ValueError("values: expected at least one value")
    if oth.size != chain.n_distances - 1:
        raise ValueError(f"others: expected {chain.n_distances - 1} distances, got {oth.size}")
    dist = np.insert(np.broadcast_to(oth, (vals.size, oth.size)), index, vals, axis=1)
    br = branch_combinations(chain)
    s = solve(chain, tip_pose, dist[:, None, :], br[None])
    clear = link_clearances(space, s.joints).min(axis=-1)
    free = s.feasible & (clear > chain.link_radius)
    names = [branch_name(b) for b in br]
    solvable = s.feasible.any(axis=1)
    edges = []
    for k in np.flatnonzero(solvable[1:] != solvable[:-1]):         # bisection on the swept distance
        a, b = vals[k], vals[k + 1]
        fa = solvable[k]
        for _ in range(60):
            mid = 0.5 * (a + b)
            d = np.insert(oth, index, mid)
            if solve(chain, tip_pose, d, br).feasible.any() == fa:
                a = mid
            else:
                b = mid
        edges.append(float(0.5 * (a + b)))
    whole = [nm for k, nm in enumerate(names) if solvable.any() and s.within_limits[solvable, k].all()]
    rng = {}
    for k, nm in enumerate(names):
        run = _longest_run(s.within_limits[:, k] & free[:, k])
        rng[nm] = None if run is None else (float(vals[run[0]]), float(vals[run[1]]))
    j = s.joints[:, :, -2:, :]
    motion = float(np.nanmax(np.linalg.norm(j - j[:1], axis=-1))) if np.isfinite(j).any() else float("nan")
    labels = _branch_code(paper_labels(s.joints))                      # (S, K) the Eq. (9) signs as printed
    choice = {}
    for c, b in enumerate(br):
        hit = (labels == c) & s.feasible
        idx = np.where(hit.any(axis=1), np.argmax(hit, axis=1), -1)
        rows = np.flatnonzero(idx >= 0)
        inside = int(sum(s.within_limits[r, idx[r]] for r in rows))
        jumps = []
        for r0, r1 in zip(rows[:-1], rows[1:]):
            if idx[r0] != idx[r1]:
                disp = np.linalg.norm(s.joints[r1, idx[r1]] - s.joints[r0, idx[r0]], axis=-1).max()
                jumps.append((float(vals[r0]), float(vals[r1]), float(disp)))
        choice[branch_name(b)] = {"index": idx, "within_limits": inside, "jumps": jumps}
    return Fig9Result(vals, dist, br, names, s.joints, s.beta, s.gamma, s.feasible, s.within_limits, free, clear,
                      s.roll_error, np.maximum(s.position_error, s.approach_error), solvable, edges, whole, rng,
                      motion, choice)


# ---------------------------------------------------------------------------------- Figures 10-13
def track_branch(joints, ok, start: int, jump_tol: float = 0.1):
    """Follow one configuration along a path by continuity.

    joints : (S, K, n+1, 3) the K candidates (branch combinations) at each of S path points, point 0 the
        start; ok : (S, K) the candidate exists there. From candidate ``start`` at point 0, each next
        point takes the existing candidate nearest (largest joint-centre displacement) to the previous
        one; the +/- labels may swap (MATH.md). Stops where no candidate exists ("spheres miss") or the
        nearest is more than ``jump_tol`` away ("branch lost").
    Returns (chosen (S,) int, -1 after the stop; last valid index; reason).
    """
    j = np.asarray(joints, float)
    ok = np.asarray(ok, bool)
    if j.ndim != 4 or ok.shape != j.shape[:2]:
        raise ValueError(f"joints, ok: expected shapes (S, K, n+1, 3) and (S, K), got {j.shape} and {ok.shape}")
    if not 0 <= start < j.shape[1] or not ok[0, start]:
        raise ValueError(f"start: candidate {start!r} does not exist at the first point")
    chosen = np.full(j.shape[0], -1, dtype=int)
    chosen[0] = start
    for s in range(1, j.shape[0]):
        if not ok[s].any():
            return chosen, s - 1, "spheres miss"
        with np.errstate(invalid="ignore"):
            d = np.max(np.linalg.norm(j[s] - j[s - 1, chosen[s - 1]], axis=-1), axis=-1)
        d = np.where(ok[s], d, np.inf)
        k = int(np.argmin(d))
        if d[k] > jump_tol:
            return chosen, s - 1, "branch lost"
        chosen[s] = k
    return chosen, j.shape[0] - 1, "end of path"


def _run_extent(mask: np.ndarray) -> int:
    """Number of leading True values (index of the first False), len if none."""
    bad = np.flatnonzero(~mask)
    return int(bad[0]) if bad.size else int(mask.size)


@dataclass(frozen=True)
class PathLeg:
    """One direction of a path from the start pose, followed from one start branch combination.

    start : name of the start combination; s : (S,) path parameter (0 at the start pose).
    chosen : (S,) candidate index (-1 past the end); names : (S,) its combination name ('' past the end).
    solvable, within, free : how far (in units of s) the followed configuration exists / stays inside the
        joint box from the start / and also clears the Section 4.1 cylinder (d_min > delta); None where
        that fails at the start already.
    reason : why following stopped; limit_reason : what ended ``within`` ('' if it did not end).
    label_swaps : how often the gsj_core +/- label of the followed configuration changed;
    paper_label_swaps : how often the "+"/"-" of Eq. (9) as printed (the larger/smaller p_z root) changed.
    joints (S, n+1, 3), beta, gamma (S, n), ok_limits (S,) bool along the followed configuration.
    solve_error : largest position/approach error of gsj_core.solve along it (forward-kinematics check).
    """

    start: str
    s: np.ndarray
    chosen: np.ndarray
    names: list
    solvable: float
    within: float | None
    free: float | None
    reason: str
    limit_reason: str
    label_swaps: int
    paper_label_swaps: int
    joints: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    ok_limits: np.ndarray
    solve_error: float

    def summary(self) -> dict:
        return {"start": self.start, "solvable": self.solvable, "within_limits": self.within,
                "collision_free": self.free, "reason": self.reason, "limit_reason": self.limit_reason,
                "label_swaps": self.label_swaps, "paper_label_swaps": self.paper_label_swaps,
                "solve_error": self.solve_error}


@dataclass(frozen=True)
class PathResult:
    """A path in both directions from the start pose: legs[sign][start name] -> PathLeg.

    name : e.g. 'x'; unit : 'length' or 'deg'; step : spacing of the path parameter.
    best : per sign, the largest within-limits extent over the start combinations and which one.
    solvable_intervals : [lo, hi] runs of the scanned parameter where some combination exists (whether
        or not connected to the start).
    shown : the start combination drawn (largest total within-limits extent; ties: ``prefer``, then
        gsj_core order).
    """

    name: str
    unit: str
    step: float
    distances: np.ndarray
    legs: dict
    best: dict
    shown: str
    solvable_intervals: list

    def summary(self) -> dict:
        return {"name": self.name, "unit": self.unit, "step": self.step, "distances": self.distances.tolist(),
                "best": self.best, "shown": self.shown, "solvable_intervals": self.solvable_intervals,
                "legs": {sg: {nm: leg.summary() for nm, leg in legs.items()} for sg, legs in self.legs.items()}}


def _limit_reason(chain: Chain, beta, gamma) -> str:
    names = []
    for i in range(chain.n):
        if not (chain.beta_lo[i] - 1e-9 <= beta[i] <= chain.beta_hi[i] + 1e-9):
            names.append(f"beta{i + 1} = {np.degrees(beta[i]):.1f} deg")
        if not (chain.gamma_lo[i] - 1e-9 <= gamma[i] <= chain.gamma_hi[i] + 1e-9):
            names.append(f"gamma{i + 1} = {np.degrees(gamma[i]):.1f} deg")
    return "joint limit: " + ", ".join(names) if names else ""


def follow_path(chain: Chain, targets, distances, space: Cylinder, s_values, jump_tol: float = 0.1,
                starts=None) -> tuple[dict, np.ndarray]:
    """Solve every target of a path (targets (S, 4, 4), targets[0] the start pose) for constant
    ``distances`` in every branch combination, and follow each start combination that exists at the
    start (``starts``: names, default all) by continuity (:func:`track_branch`).
    Returns ({start name: PathLeg}, (S,) some combination exists at that target)."""
    tg = np.asarray(targets, float)
    s_values = np.asarray(s_values, float)
    if tg.ndim != 3 or tg.shape[1:] != (4, 4) or len(tg) != len(s_values):
        raise ValueError(f"targets, s_values: expected (S, 4, 4) and (S,), got {tg.shape} and {s_values.shape}")
    br = branch_combinations(chain)
    names = [branch_name(b) for b in br]
    sol = solve(chain, tg[:, None], distances, br[None])
    clear = link_clearances(space, sol.joints).min(axis=-1)
    labels = paper_labels(sol.joints)                                       # (S, K, n-2) paper's "+"
    legs = {}
    for k0, nm in enumerate(names):
        if starts is not None and nm not in starts:
            continue
        if not sol.feasible[0, k0]:
            continue
        chosen, last, reason = track_branch(sol.joints, sol.feasible, k0, jump_tol)
        idx = np.arange(last + 1)
        c = chosen[: last + 1]
        within = sol.within_limits[idx, c]
        free = within & (clear[idx, c] > chain.link_radius)
        n_in, n_free = _run_extent(within), _run_extent(free)
        ext = lambda m: float(abs(s_values[m - 1])) if m > 0 else None       # noqa: E731
        limit_reason = ""
        if n_in <= last:
            limit_reason = _limit_reason(chain, sol.beta[n_in, c[n_in]], sol.gamma[n_in, c[n_in]])
        if reason == "spheres miss" and last + 1 < len(s_values):
            sec = sol.section_feasible[last + 1, c[-1]]
            first_bad = int(np.flatnonzero(~sec)[0]) if (~sec).any() else None
            if first_bad is not None:
                reason = f"spheres miss (section {chain.n - 2 - first_bad})"
        lab = labels[idx, c]
        label_swaps = int(np.sum(np.any(br[c[1:]] != br[c[:-1]], axis=-1)))
        paper_swaps = int(np.sum(np.any(lab[1:] != lab[:-1], axis=-1)))
        legs[nm] = PathLeg(nm, s_values[: last + 1], c, [names[i] for i in c], ext(last + 1), ext(n_in), ext(n_free),
                           reason, limit_reason, label_swaps, paper_swaps, sol.joints[idx, c], sol.beta[idx, c],
                           sol.gamma[idx, c], within,
                           float(max(sol.position_error[idx, c].max(), sol.approach_error[idx, c].max())))
    return legs, sol.feasible.any(axis=1)


def _intervals(s_values: np.ndarray, mask: np.ndarray) -> list:
    """[first, last] parameter of each run of True (s_values increasing)."""
    out = []
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        out.append([float(s_values[a]), float(s_values[b - 1])])
    return out


def _summarise_path(name, unit, step, distances, legs: dict, masks: dict, prefer=None) -> PathResult:
    best = {}
    totals = {}
    for sg, by_start in legs.items():
        ext = {nm: (leg.within if leg.within is not None else 0.0) for nm, leg in by_start.items()}
        top = max(ext.values()) if ext else 0.0
        winner = next((nm for nm, v in ext.items() if v == top), None)
        solv = max((leg.solvable for leg in by_start.values()), default=0.0)
        best[sg] = {"within_limits": top, "start": winner, "solvable": solv}
        for nm, v in ext.items():
            totals[nm] = totals.get(nm, 0.0) + v
    order = list(totals)
    rank = lambda nm: (totals[nm], nm == prefer, -order.index(nm))                     # noqa: E731
    shown = max(totals, key=rank) if totals else None
    (sp, mp), (sm, mm) = masks["+"], masks["-"]
    s_all = np.r_[sm[::-1], sp[1:]]
    m_all = np.r_[mm[::-1], mp[1:]]
    return PathResult(name, unit, step, np.asarray(distances, float), legs, best, shown,
                      _intervals(s_all + 0.0, m_all))


def straight_path(chain: Chain, tip_pose, distances, space: Cylinder, axis: int, step: float = 0.001,
                  max_travel: float = 1.0, jump_tol: float = 0.1, prefer: str | None = None) -> PathResult:
    """Figures 10-12: the tip moves along base axis ``axis`` (0, 1, 2 = x, y, z) from ``tip_pose``, the
    orientation and ``distances`` held (Section 4.2). Both directions, up to ``max_travel`` in steps of
    ``step``; every start combination followed by continuity; extents per direction."""
    if axis not in (0, 1, 2):
        raise ValueError(f"axis: expected 0, 1 or 2 (x, y, z), got {axis!r}")
    step = _positive("step", step)
    max_travel = _positive("max_travel", max_travel)
    if step > max_travel:
        raise ValueError(f"step: {step:g} is larger than max_travel {max_travel:g}")
    m = int(np.floor(max_travel / step + 1e-9))
    tip = np.asarray(tip_pose, float)
    legs, masks = {}, {}
    for sign, label in ((1, "+"), (-1, "-")):
        s = sign * step * np.arange(m + 1)
        tg = np.repeat(tip[None], m + 1, axis=0)
        tg[:, axis, 3] += s
        legs[label], mask = follow_path(chain, tg, distances, space, s, jump_tol)
        masks[label] = (s, mask)
    return _summarise_path("xyz"[axis], "length", step, distances, legs, masks, prefer)


def circle_path(chain: Chain, tip_pose, distances, space: Cylinder, step_deg: float = 0.1,
                max_deg: float = 180.0, jump_tol: float = 0.1, prefer: str | None = None) -> PathResult:
    """Figure 13: the tip moves on the horizontal circle about the base z axis through p_n (radius
    sqrt(x^2 + y^2), z constant), the orientation and ``distances`` held (Section 4.3). Both directions
    (+ = counter-clockwise seen from +z) up to ``max_deg``."""
    step_deg = _positive("step_deg", step_deg)
    max_deg = _positive("max_deg", max_deg)
    if step_deg > max_deg:
        raise ValueError(f"step_deg: {step_deg:g} is larger than max_deg {max_deg:g}")
    tip = np.asarray(tip_pose, float)
    r = float(np.hypot(tip[0, 3], tip[1, 3]))
    if r <= 0:
        raise ValueError("tip_pose: the target is on the z axis; the circle has radius 0")
    th0 = float(np.arctan2(tip[1, 3], tip[0, 3]))
    m = int(np.floor(max_deg / step_deg + 1e-9))
    legs, masks = {}, {}
    for sign, label in ((1, "+"), (-1, "-")):
        s = sign * step_deg * np.arange(m + 1)
        th = th0 + np.radians(s)
        tg = np.repeat(tip[None], m + 1, axis=0)
        tg[:, 0, 3] = r * np.cos(th)
        tg[:, 1, 3] = r * np.sin(th)
        legs[label], mask = follow_path(chain, tg, distances, space, s, jump_tol)
        masks[label] = (s, mask)
    return _summarise_path("circle", "deg", step_deg, distances, legs, masks, prefer)


# ----------------------------------------------------------------------------- Eq. (8)-(9) printed
def eq8_denominator(joints, relative: bool = True) -> np.ndarray:
    """D_i = p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x} of Eq. (8)-(10) per section (..., n-2), order
    i = n-2 .. 1 (with relative: divided by |p_{i+1}| |p_{i+2}|). D_i = -(O_{i+1} x O_{i+2})_z: zero
    whenever O_0, O_{i+1}, O_{i+2} lie in one vertical plane, whatever the links do."""
    j = np.asarray(joints, float)
    n = j.shape[-2] - 1
    out = []
    for i in range(n - 2, 0, -1):
        p1, p2 = j[..., i + 1, :], j[..., i + 2, :]
        d = p2[..., 0] * p1[..., 1] - p2[..., 1] * p1[..., 0]
        if relative:
            d = d / (np.linalg.norm(p1, axis=-1) * np.linalg.norm(p2, axis=-1))
        out.append(d)
    return np.stack(out, axis=-1)


def paper_labels(joints) -> np.ndarray:
    """The sign of Eq. (9) that gives each O_i (..., n-2), sections i = n-2 .. 1: True for "+",
    p_z = (-b + sqrt(Delta)) / 2a, the root with the larger z (a > 0). The mirror root is O_i reflected
    through the plane (O_0, O_{i+1}, O_{i+2}) with normal m = O_{i+1} x O_{i+2}, so "+" is
    (O_i . m) m_z >= 0: the paper's label is gsj_core's branch (O_i . m >= 0) flipped where m_z = -D_i < 0,
    i.e. it swaps wherever the denominator of Eq. (8) changes sign."""
    j = np.asarray(joints, float)
    n = j.shape[-2] - 1
    out = []
    for i in range(n - 2, 0, -1):
        m = np.cross(j[..., i + 1, :], j[..., i + 2, :])
        side = np.sum(j[..., i, :] * m, axis=-1)
        out.append(side * m[..., 2] >= 0)
    return np.stack(out, axis=-1)


def paper_formula_error(chain: Chain, joints) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (8)-(9) as printed (gsj_core.sphere_intersection_paper) against the joints it should give:
    for each section (..., n-2) the distance from O_i to the nearer of the paper's two roots (NaN where
    the formula is undefined, D = 0) and whether it is defined."""
    j = np.asarray(joints, float)
    n = chain.n
    err, defined = [], []
    for i in range(n - 2, 0, -1):
        p_i, p1, p2 = j[..., i, :], j[..., i + 1, :], j[..., i + 2, :]
        lv = np.linalg.norm(p2 - p_i, axis=-1)
        lo = np.linalg.norm(p_i, axis=-1)
        plus, minus, exists, dfn = sphere_intersection_paper(p1, chain.lengths[i], p2, lv, lo)
        e = np.minimum(np.linalg.norm(plus - p_i, axis=-1), np.linalg.norm(minus - p_i, axis=-1))
        err.append(np.where(dfn, e, np.nan))
        defined.append(dfn)
    return np.stack(err, axis=-1), np.stack(defined, axis=-1)


def denominator_crossings(chain: Chain, path: PathResult, tip_pose, axis: int | None) -> list:
    """Where the Eq. (8) denominator of a followed configuration changes sign while it is inside the joint
    box; each crossing refined by bisection of the path parameter (straight paths: ``axis``; circle:
    None), then Eq. (8)-(9) as printed evaluated there. Returns dicts (direction, start, section, s,
    relative D, paper formula error or None where undefined, the bend between links i+1 and i+2)."""
    tip = np.asarray(tip_pose, float)
    out = []

    def target(s):
        t = tip.copy()
        if axis is None:
            r = np.hypot(tip[0, 3], tip[1, 3])
            th = np.arctan2(tip[1, 3], tip[0, 3]) + np.radians(s)
            t[0, 3], t[1, 3] = r * np.cos(th), r * np.sin(th)
        else:
            t[axis, 3] += s
        return t

    br = branch_combinations(chain)
    names = [branch_name(b) for b in br]
    for sg, legs in path.legs.items():
        for nm, leg in legs.items():
            if len(leg.s) < 2:
                continue
            d = eq8_denominator(leg.joints)
            for c in range(d.shape[-1]):
                flips = np.flatnonzero((np.sign(d[1:, c]) * np.sign(d[:-1, c]) < 0)
                                       & leg.ok_limits[1:] & leg.ok_limits[:-1])
                for f in flips:
                    a, b = leg.s[f], leg.s[f + 1]
                    k = names.index(leg.names[f + 1])
                    da = d[f, c]
                    for _ in range(60):                              # bisection on the path parameter
                        mid = 0.5 * (a + b)
                        sm = solve(chain, target(mid), path.distances, br[k])
                        dm = eq8_denominator(sm.joints[None])[0, c]
                        if not np.isfinite(dm):
                            break
                        if np.sign(dm) == np.sign(da):
                            a, da = mid, dm
                        else:
                            b = mid
                    sm = solve(chain, target(0.5 * (a + b)), path.distances, br[k])
                    jm = sm.joints
                    err, dfn = paper_formula_error(chain, jm[None])
                    i = chain.n - 2 - c
                    u1 = jm[i + 1] - jm[i]
                    u2 = jm[i + 2] - jm[i + 1]
                    bend = np.degrees(np.arccos(np.clip(u1 @ u2 / (np.linalg.norm(u1) * np.linalg.norm(u2)), -1, 1)))
                    out.append({"direction": sg, "start": nm, "section": i, "s": float(0.5 * (a + b)),
                                "relative_D": float(eq8_denominator(jm[None])[0, c]),
                                "paper_formula_defined": bool(dfn[0, c]),
                                "paper_formula_error": None if not dfn[0, c] else float(err[0, c]),
                                "bend_deg": float(bend), "within_limits": bool(sm.within_limits)})
    return out


# ------------------------------------------------------------------------------- Eq. (16), cylinder
def _circumcircles(a, b, c):
    den = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    sa, sb, sc = (a * a).sum(-1), (b * b).sum(-1), (c * c).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (sa * (b[:, 1] - c[:, 1]) + sb * (c[:, 1] - a[:, 1]) + sc * (a[:, 1] - b[:, 1])) / den
        uy = (sa * (c[:, 0] - b[:, 0]) + sb * (a[:, 0] - c[:, 0]) + sc * (b[:, 0] - a[:, 0])) / den
    cen = np.stack([ux, uy], -1)
    return cen, np.linalg.norm(a - cen, axis=-1)


def _mec_support(q):
    """Smallest enclosing circle of 4 points per row, q (D, 4, 2), by trying the 6 pairs and 4 triples:
    (radius, centre, the 3 support indices (a pair repeats one))."""
    d_ = q.shape[0]
    best = np.full(d_, np.inf)
    cen_best = np.zeros((d_, 2))
    sup = np.zeros((d_, 3), dtype=int)
    cands = [((i, j, j), 0.5 * (q[:, i] + q[:, j]), 0.5 * np.linalg.norm(q[:, i] - q[:, j], axis=-1))
             for i, j in itertools.combinations(range(4), 2)]
    cands += [((i, j, k),) + _circumcircles(q[:, i], q[:, j], q[:, k]) for i, j, k in itertools.combinations(range(4), 3)]
    for idx, cen, r in cands:
        with np.errstate(invalid="ignore"):
            inside = np.all(np.linalg.norm(q - cen[:, None], axis=-1) <= r[:, None] * (1 + 1e-12) + 1e-12, axis=-1)
            better = inside & np.isfinite(r) & (r < best)
        best = np.where(better, r, best)
        cen_best = np.where(better[:, None], cen, cen_best)
        sup = np.where(better[:, None], np.array(idx), sup)
    return best, cen_best, sup


def _mec(q, max_iter: int = 200):
    """Smallest enclosing circle radius of q (D, m, 2), exact: the iterative support-set method (keep the
    <= 3 points that define the current circle, add the point farthest outside it, solve those 4 exactly;
    the radius grows every step and the loop ends when no point is outside), all rows at once."""
    d_, m = q.shape[:2]
    rows = np.arange(d_)
    i0 = np.argmax(np.linalg.norm(q - q.mean(axis=1, keepdims=True), axis=-1), axis=1)
    i1 = np.argmax(np.linalg.norm(q - q[rows, i0][:, None], axis=-1), axis=1)
    support = np.stack([i0, i1, i1], axis=1)
    far = i1.copy()
    radius = np.zeros(d_)
    active = np.ones(d_, bool)
    for _ in range(max_iter):
        cand = np.concatenate([support, far[:, None]], axis=1)
        pts = np.take_along_axis(q, cand[..., None], axis=1)
        r, cen, sup = _mec_support(pts)
        dist = np.linalg.norm(q - cen[:, None], axis=-1) - r[:, None]
        far_new = np.argmax(dist, axis=1)
        done = dist[rows, far_new] <= 1e-12 * (1 + r)
        support = np.where(active[:, None], np.take_along_axis(cand, sup, axis=1), support)
        radius = np.where(active, r, radius)
        far = np.where(active, far_new, far)
        active &= ~done
        if not active.any():
            return radius
    raise RuntimeError("enclosing circle: no convergence")


def enclosing_cylinder(points, guess=None, span: float = 0.5, grid: int = 41, rounds: int = 7):
    """The thinnest infinite cylinder containing ``points`` (m, 3): min over axis directions of the
    smallest enclosing circle of the points projected on the plane normal to the direction.

    A link axis is a segment and the distance to a line is convex along it, so a cylinder contains the
    link axes iff it contains the joint centres. Directions are searched on a grid of tilts up to
    ``span`` rad around ``guess`` (default: the direction from the first to the last point), zoomed
    ``rounds`` times. Returns (radius, unit direction)."""
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) < 2:
        raise ValueError("points: expected at least two points")
    u = np.asarray(guess, float) if guess is not None else p[-1] - p[0]
    u = u / np.linalg.norm(u)
    best_r = np.inf
    g = np.linspace(-1.0, 1.0, grid)
    for _ in range(rounds):
        helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = np.cross(u, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        a, b = np.meshgrid(g * span, g * span, indexing="ij")
        dirs = u + a.reshape(-1, 1) * e1 + b.reshape(-1, 1) * e2
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        h = np.where(np.abs(dirs[:, :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
        f1 = np.cross(dirs, h)
        f1 /= np.linalg.norm(f1, axis=-1, keepdims=True)
        f2 = np.cross(dirs, f1)
        q = np.stack([p @ f1.T, p @ f2.T], axis=-1).transpose(1, 0, 2)      # (D, m, 2)
        r = _mec(q)
        k = int(np.argmin(r))
        if r[k] < best_r:
            best_r, u = float(r[k]), dirs[k]
        span *= 3.0 / (grid - 1)
    return best_r, u


# ----------------------------------------------------------------------------------- Eq. (11)
def eq11_check(chain: Chain, samples: int = 200_000, seed: int = 0) -> dict:
    """Eq. (11)'s lower bounds computed from the joint limits (gsj_core.distance_bounds) beside the
    printed ones, with an independent check: the smallest |O_{i+2} - O_i| and |O_i| seen over
    ``samples`` joint vectors drawn from the box (seeded), which can only be >= the true minimum."""
    from gsj_core import joint_centres
    b = distance_bounds(chain)
    rng = np.random.default_rng(seed)
    lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
    hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
    x = lo + (hi - lo) * rng.random((samples, 2 * chain.n))
    corners = np.where(rng.random((samples // 10, 2 * chain.n)) < 0.5, lo, hi)   # the box's corners matter
    x = np.concatenate([x, corners])
    j = joint_centres(chain, x[:, : chain.n], x[:, chain.n:])
    sampled = []
    for i in range(chain.n - 2, 0, -1):
        sampled.append(float(np.linalg.norm(j[:, i + 2] - j[:, i], axis=-1).min()))
        if i > 1:
            sampled.append(float(np.linalg.norm(j[:, i], axis=-1).min()))
    printed = list(PAPER_EQ11_LOWER) if chain.n == 5 else [None] * chain.n_distances
    return {"names": list(b.names), "computed_lower": b.lower.tolist(), "upper": b.upper.tolist(),
            "printed_lower": printed, "sampled_min": sampled, "samples": int(len(x)),
            "max_bend_deg": float(np.degrees(chain.max_bend.max()))}


# ------------------------------------------------------------------------------- everything
@dataclass
class Reproduction:
    """All of Section 4: the JSON summary and the arrays behind the pictures."""

    summary: dict
    fig8: Fig8Result
    fig8_printed: Fig8Result
    pose: PoseCheck
    fig9: Fig9Result
    paths: dict = field(default_factory=dict)


def reproduce(step: float = DEFAULT_STEP, path_step: float = 0.001, max_travel: float = 1.0,
              circle_step_deg: float = 0.1, progress: bool = False) -> Reproduction:
    """Recompute Section 4 for the paper's arm, pose, distances and (our placement of) narrow space:
    Section 4.1 in every branch combination, Figure 8 at ``step`` (with d_min > delta and, for comparison,
    d_min > 2 delta as Eq. 16 prints it), Figure 9, the x/y/z paths (``path_step``, up to ``max_travel``
    each way) and the circle (``circle_step_deg``), the thinnest cylinders, the Eq. (8) checks."""
    step = _positive("step", step)
    path_step = _positive("path_step", path_step)
    max_travel = _positive("max_travel", max_travel)
    circle_step_deg = _positive("circle_step_deg", circle_step_deg)
    ch = Chain.paper()
    pose, raw = paper_case.tip_pose(), paper_case.tip_pose(raw=True)
    space = Cylinder.paper()
    dist = paper_case.DISTANCES
    timings = {}

    t = time.perf_counter()
    pc = check_pose(ch, pose, dist, space, reference=raw)
    pc_raw = check_pose(ch, raw, dist, space, reference=raw)
    timings["pose"] = time.perf_counter() - t
    within = pc.solution.within_limits

    t = time.perf_counter()
    fig8 = figure8(ch, pose, space, step, 1.0, progress=progress)
    fig8_printed = figure8(ch, pose, space, step, 2.0, progress=progress)
    timings["figure8"] = fig8.seconds
    timings["figure8_printed_eq16"] = fig8_printed.seconds

    t = time.perf_counter()
    sweep = np.unique(np.round(np.r_[paper_case.FIG9_LV4, FIG9_LAST], 10))
    fig9 = figure9(ch, pose, space, sweep, dist[1:])
    timings["figure9"] = time.perf_counter() - t
    prefer = fig9.whole_sweep[0] if fig9.whole_sweep else None

    t = time.perf_counter()
    paths = {}
    crossings = {}
    for axis, nm in enumerate("xyz"):
        d = dist.copy()
        if nm == "z":
            d[0] = paper_case.Z_PATH_LV4
        paths[nm] = straight_path(ch, pose, d, space, axis, path_step, max_travel, prefer=prefer)
        crossings[nm] = denominator_crossings(ch, paths[nm], pose, axis)
    paths["circle"] = circle_path(ch, pose, dist, space, circle_step_deg, 180.0, prefer=prefer)
    crossings["circle"] = denominator_crossings(ch, paths["circle"], pose, None)
    timings["paths"] = time.perf_counter() - t
    path_err = []                      # Eq. (8)-(9) as printed at every sample of every followed path
    for p in paths.values():
        for legs in p.legs.values():
            for leg in legs.values():
                e, dfn = paper_formula_error(ch, leg.joints)
                path_err.append((np.nanmax(e) if np.isfinite(e).any() else np.nan, int((~dfn).sum()), e.size,
                                 leg.solve_error))

    t = time.perf_counter()
    per_branch_cyl = {}
    for k, nm in enumerate(pc.names):
        r, u = enclosing_cylinder(pc.solution.joints[k], guess=pose[:3, 3])
        per_branch_cyl[nm] = {"radius": r, "tilt_from_space_axis_deg":
                              float(np.degrees(np.arccos(np.clip(abs(u @ space.axis), -1, 1))))}
    pts = pc.solution.joints[within].reshape(-1, 3)
    common_r, common_u = enclosing_cylinder(pts, guess=pose[:3, 3])
    fig9_cyl = {nm: enclosing_cylinder(fig9.joints[fig9.solvable, fig9.names.index(nm)].reshape(-1, 3),
                                       guess=pose[:3, 3])[0] for nm in fig9.whole_sweep}
    timings["cylinders"] = time.perf_counter() - t

    d8 = eq8_denominator(pc.solution.joints)
    err8, def8 = paper_formula_error(ch, pc.solution.joints)
    lO_lo, lO_hi, _ = lO_interval(ch, ch.n - 2, pose[:3, 3] - pose[:3, 2], pose[:3, 3], dist[0])
    summary = {
        "arm": {"n": ch.n, "lengths": ch.lengths.tolist(), "twist_deg": np.degrees(ch.twists).tolist(),
                "limit_deg": float(np.degrees(ch.beta_hi.max())), "delta": ch.link_radius},
        "pose": {"printed": raw.tolist(), "projected": pose.tolist(),
                 "printed_rotation_error": float(np.abs(raw[:3, :3].T @ raw[:3, :3] - np.eye(3)).max()),
                 "printed_a5_norm": float(np.linalg.norm(raw[:3, 2]))},
        "space": space.as_dict(),
        "distances": dist.tolist(),
        "eq11": eq11_check(ch),
        "section_4_1": {
            "projected_pose": pc.rows(ch.link_radius), "printed_pose": pc_raw.rows(ch.link_radius),
            "within_limits": int(within.sum()), "branches": len(pc.names),
            "roll_error_deg_within": [float(np.degrees(abs(v))) for v in pc.solution.roll_error[within]],
            "lO3_interval_at_lv4": [float(lO_lo), float(lO_hi)],
            "eq8_relative_denominator": d8.tolist(), "eq8_paper_formula_error": err8.tolist(),
            "eq8_paper_formula_defined": def8.tolist(),
            "pass_all_tests": int((within & (pc.min_clearance > ch.link_radius)).sum()),
        },
        "eq8_paths": {"paper_formula_max_error": float(np.nanmax([p[0] for p in path_err])),
                      "undefined_samples": int(sum(p[1] for p in path_err)),
                      "samples": int(sum(p[2] for p in path_err)),
                      "solve_max_error": float(max(p[3] for p in path_err))},
        "eq16": {"delta": ch.link_radius, "printed_threshold": 2 * ch.link_radius,
                 "min_clearance_within": float(pc.min_clearance[within].min()),
                 "max_clearance_within": float(pc.min_clearance[within].max()),
                 "last_link_clearance": fig8.last_link_clearance,
                 "thinnest_cylinder_per_branch": per_branch_cyl,
                 "thinnest_cylinder_all_within": {"radius": common_r, "tilt_from_space_axis_deg":
                                                  float(np.degrees(np.arccos(np.clip(abs(common_u @ space.axis),
                                                                                     -1, 1))))},
                 "thinnest_cylinder_figure9": fig9_cyl,
                 "radius": space.radius},
        "figure8": fig8.summary(),
        "figure8_printed_eq16": fig8_printed.summary(),
        "figure9": {"values": [float(fig9.values[0]), float(fig9.values[-1]), len(fig9.values)],
                    "shown": fig9.whole_sweep,
                    "paper_sign_choices": {nm: {"within_limits": v["within_limits"], "jumps": v["jumps"],
                                                "picks": sorted({fig9.names[i] for i in v["index"] if i >= 0})}
                                           for nm, v in fig9.paper_choice.items()},
                    "solvable_values": int(fig9.solvable.sum()), "unsolvable_values":
                        [float(v) for v in fig9.values[~fig9.solvable]], "solvability_edges": fig9.edges,
                    "paper_signs_at_start": {nm: pc.paper_names[k] for k, nm in enumerate(pc.names)},
                    "whole_sweep_within_limits": fig9.whole_sweep,
                    "within_limits_count": {nm: int(fig9.within_limits[:, k].sum()) for k, nm in enumerate(fig9.names)},
                    "collision_free_range": fig9.collision_free_range,
                    "min_clearance": {nm: float(np.nanmin(fig9.min_clearance[:, k])) for k, nm in enumerate(fig9.names)},
                    "max_angle_deg": {nm: float(np.degrees(np.nanmax(np.maximum(np.abs(fig9.beta[:, k]),
                                                                                 np.abs(fig9.gamma[:, k])))))
                                      for k, nm in enumerate(fig9.names)},
                    "roll_deg_range": {nm: [float(np.degrees(np.nanmin(fig9.roll_error[:, k]))),
                                            float(np.degrees(np.nanmax(fig9.roll_error[:, k])))]
                                       for k, nm in enumerate(fig9.names)},
                    "tip_error": float(np.nanmax(fig9.pose_error)),
                    "last_link_motion": fig9.last_link_motion},
        "paths": {nm: p.summary() for nm, p in paths.items()},
        "eq8_crossings": crossings,
        "timings_s": timings,
    }
    return Reproduction(summary, fig8, fig8_printed, pc, fig9, paths)


# --------------------------------------------------------------------------------------- claims
def _fmt(v, nd=4):
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


def claims(summary: dict) -> list[dict]:
    """The paper's claims beside the values measured here: rows {'claim', 'paper', 'measured', 'verdict'}
    ('holds', 'wrong', 'partly', 'unstated'), all read from a :func:`reproduce` summary."""
    rows = []
    e11 = summary["eq11"]
    names = e11["names"]
    for k, nm in enumerate(names):
        pr, cm, sm = e11["printed_lower"][k], e11["computed_lower"][k], e11["sampled_min"][k]
        ok = pr is not None and abs(pr - cm) < 5e-4
        rows.append({"claim": f"Eq. (11) lower bound of {nm}", "paper": _fmt(pr),
                     "measured": f"{cm:.4f} (joint limits; smallest of {e11['samples']} samples {sm:.4f})",
                     "verdict": "holds" if ok else "wrong"})
    s41 = summary["section_4_1"]
    pos = max(r["position_error"] for r in s41["printed_pose"])
    app = max(r["approach_error"] for r in s41["printed_pose"])
    rows.append({"claim": "Section 4.1: the distances solve the given pose (position, approach)",
                 "paper": "solved", "measured": f"position error {pos:.1e}, approach error {app:.1e} against the "
                 f"printed a5 (|a5| = {summary['pose']['printed_a5_norm']:.7f})", "verdict": "holds"})
    rolls = s41["roll_error_deg_within"]
    rows.append({"claim": "Section 4.1: the given pose (n5, s5 as well) is reached", "paper": "implied",
                 "measured": f"roll about a5 off by {min(rolls):.1f} to {max(rolls):.1f} deg on the "
                 f"{len(rolls)} within-limit branches: only 5 of 6 DOF are met", "verdict": "wrong"})
    rows.append({"claim": "Section 4.1: the pose lies in a narrow space bounded by a cylinder of radius 0.55",
                 "paper": "placement not given", "measured": "axis placed from O_0 through p5, extended 0.5 both ways "
                 "(gsj_core.paper.narrow_space); every clearance below depends on that choice", "verdict": "unstated"})
    rows_p = s41["projected_pose"]
    inside = [r for r in rows_p if r["within_limits"]]
    outside = [r for r in rows_p if not r["within_limits"]]
    rows.append({"claim": "Section 4.1 / Discussion: the joint angles are within +/-25 deg",
                 "paper": "all", "measured": f"{len(inside)} of {len(rows_p)} branch combinations (largest angle "
                 f"{min(r['max_angle_deg'] for r in inside):.1f}-{max(r['max_angle_deg'] for r in inside):.1f} deg); "
                 + ", ".join(f"{r['branch']}: {r['max_angle_deg']:.1f} deg" for r in outside),
                 "verdict": "partly"})
    e16 = summary["eq16"]
    f8, f8p = summary["figure8"], summary["figure8_printed_eq16"]
    cyl = e16["thinnest_cylinder_per_branch"]
    inside_r = [cyl[r["branch"]]["radius"] for r in inside]
    rows.append({"claim": "Eq. (16): a link is collision-free if d_min > 2 delta (= 0.4)", "paper": "d_min > 2 delta",
                 "measured": f"the paper's own distances give d_min {e16['min_clearance_within']:.3f}-"
                 f"{e16['max_clearance_within']:.3f} (> delta, < 2 delta) in this cylinder; link 5, fixed by the pose, "
                 f"{e16['last_link_clearance']:.3f}; with 2 delta Figure 8 is empty ({f8p['n_combinations']} "
                 f"combinations). Thinnest cylinder around one configuration: radius {min(inside_r):.3f}-"
                 f"{max(inside_r):.3f} (0.55 minus that: {e16['radius'] - max(inside_r):.3f}-"
                 f"{e16['radius'] - min(inside_r):.3f}); around all {len(inside)}: "
                 f"{e16['thinnest_cylinder_all_within']['radius']:.3f}; around the Figure 9 sweep of one branch: "
                 + ", ".join(f"{v:.3f}" for v in e16["thinnest_cylinder_figure9"].values()) +
                 f" (so no placement of a 0.55 cylinder gives them d_min > 2 delta). d_min > delta is the envelope test",
                 "verdict": "wrong"})
    rng = ", ".join(f"{nm} {lo:.3f}-{hi:.3f}" for nm, lo, hi in zip(f8["names"], f8["lower"], f8["upper"])
                    if lo is not None)
    rows.append({"claim": "Figure 8: the admissible ranges shrink a lot and lie close to the upper bounds",
                 "paper": "close to upper bounds",
                 "measured": f"step {f8['step']:g}: {f8['n_combinations']} distance tuples "
                 f"({f8['n_solutions']} with branches) of {f8['full_grid']}; ranges {rng} (Eq. 11 from joint "
                 f"limits: l_v >= 1.9086): a large shrink only against the printed 0.6282",
                 "verdict": "partly"})
    s41_lo = s41["lO3_interval_at_lv4"]
    rows.append({"claim": "Section 4.1: l_O3 = 2.9249 is a valid value", "paper": "valid",
                 "measured": f"valid, but only {summary['distances'][1] - s41_lo[0]:.5f} above the smallest l_O3 "
                 f"({s41_lo[0]:.5f}) for which section 3's spheres meet at l_v4 = {summary['distances'][0]}", "verdict": "holds"})
    f9 = summary["figure9"]
    v0, v1 = f9["values"][0], f9["values"][1]
    free = [f"{nm}: l_v4 {r[0]:.4f}-{r[1]:.4f}" for nm, r in f9["collision_free_range"].items()
            if nm in f9["whole_sweep_within_limits"] and r is not None]
    unsolv = ", ".join(f"{v:.4f}" for v in f9["unsolvable_values"])
    edge = f"; l_v4 = {unsolv} has no solution at all (section 3 misses beyond {f9['solvability_edges'][0]:.5f})" \
        if f9["unsolvable_values"] else ""
    rows.append({"claim": f"Figure 9 / Discussion: along l_v4 = {v0:.4f}..{v1:.4f} all joint angles are within limits",
                 "paper": "all", "measured": f"{len(f9['whole_sweep_within_limits'])} of 8 branch combinations ("
                 + ", ".join(f9["whole_sweep_within_limits"]) + ")" + edge + "; collision-free (d_min > delta) only "
                 "for " + "; ".join(free), "verdict": "partly"})
    allp = f9["paper_sign_choices"]["+" * len(next(iter(f9["paper_sign_choices"])))]
    rows.append({"claim": "Figure 9, if drawn with a fixed sign of Eq. (9) (all '+'): continuous and within limits",
                 "paper": "continuous (\"changes in law\"), within limits",
                 "measured": f"within the limits at {allp['within_limits']} of {f9['solvable_values']} solvable values, "
                 f"but it is not one configuration: it switches {len(allp['jumps'])} times ("
                 + ", ".join(f"between l_v4 {a:.4f} and {b:.4f}, joints move {d:.2f}" for a, b, d in allp["jumps"])
                 + ") where the Eq. (8) denominator changes sign", "verdict": "partly"})
    rolls = [f9["roll_deg_range"][nm] for nm in f9["whole_sweep_within_limits"]]
    rows.append({"claim": "Discussion: the end-effector poses of the Figure 9 configurations remain unchanged",
                 "paper": "unchanged", "measured": f"position and approach met to {f9['tip_error']:.1e} (forward kinematics), but the "
                 "roll about a5 moves: " + "; ".join(f"{nm} {lo:+.1f} to {hi:+.1f} deg" for nm, (lo, hi)
                                                    in zip(f9["whole_sweep_within_limits"], rolls)),
                 "verdict": "partly"})
    rows.append({"claim": "Figure 9: link 5 does not move", "paper": "unchanged",
                 "measured": f"O_4, O_5 move by at most {f9['last_link_motion']:.1e}", "verdict": "holds"})
    crossing_rows = [c for v in summary["eq8_crossings"].values() for c in v if c["within_limits"]]
    if crossing_rows:
        c = min(crossing_rows, key=lambda c: abs(c["s"]))
        where = next(nm for nm, v in summary["eq8_crossings"].items() if c in v)
        rows.append({"claim": "Eq. (10): D = p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x} = 0 means links i+1, i+2 "
                     "parallel", "paper": "links parallel",
                     "measured": f"D = 0 wherever O_0, O_{{i+1}}, O_{{i+2}} share a vertical plane: on the {where} path "
                     f"(start {c['start']}, section {c['section']}) at s = {c['s']:+.4f} within limits with a "
                     f"{c['bend_deg']:.1f} deg bend; Eq. (8) as printed is "
                     + ("undefined there" if not c["paper_formula_defined"] else
                        f"off by {c['paper_formula_error']:.1e} there") +
                     f" ({sum(len(v) for v in summary['eq8_crossings'].values())} sign changes on the followed paths; "
                     f"on the path samples it is off by up to {summary['eq8_paths']['paper_formula_max_error']:.1e}, "
                     f"gsj_core.solve by {summary['eq8_paths']['solve_max_error']:.1e})",
                     "verdict": "wrong"})
    for nm in ("x", "y", "z", "circle"):
        p = summary["paths"][nm]
        unit = " deg" if p["unit"] == "deg" else ""
        b = p["best"]
        others = [iv for iv in p["solvable_intervals"] if not iv[0] <= 0 <= iv[1]]
        extra = ("; also solvable, not connected to the start: " + ", ".join(f"{a:+.3f}..{b_:+.3f}{unit}"
                                                                           for a, b_ in others)) if others else ""
        rows.append({"claim": f"Figure {dict(x=10, y=11, z=12, circle=13)[nm]}: the {nm} path is solved with "
                     f"the distances held", "paper": "solved (extent not stated)",
                     "measured": f"within limits for {b['+']['within_limits']:.3f}{unit} in + "
                     f"(solvable {b['+']['solvable']:.3f}), {b['-']['within_limits']:.3f}{unit} in - "
                     f"(solvable {b['-']['solvable']:.3f})" + extra, "verdict": "unstated"})
    swaps = sum(leg["paper_label_swaps"] for p in summary["paths"].values() for legs in p["legs"].values()
                for leg in legs.values())
    rows.append({"claim": "Section 4.2: the solution changes continuously along the paths", "paper": "continuous",
                 "measured": f"holds when the configuration is followed by continuity; the Eq. (9) sign of a "
                 f"followed configuration changes {swaps} times over all paths and start branches (where D "
                 f"changes sign), so a fixed +/- choice jumps", "verdict": "partly"})
    return rows


def claims_markdown(rows: list[dict]) -> str:
    """The claims as a markdown table."""
    out = ["| claim | paper | measured here | verdict |", "|---|---|---|---|"]
    cell = lambda v: str(v).replace("|", "\\|")                                     # noqa: E731
    for r in rows:
        out.append(f"| {cell(r['claim'])} | {cell(r['paper'])} | {cell(r['measured'])} | {cell(r['verdict'])} |")
    return "\n".join(out) + "\n"
