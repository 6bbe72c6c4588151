"""The determination of the distances (Figure 7), section by section: the machinery of :mod:`.fig08`.

A :class:`Frontier` holds the candidates after sections n-2 .. i; :func:`pair_stage` extends it by one
(l_{v,i+1}, l_{O,i}) section (Eq. 10 as an admissible interval, Eq. 7 three spheres, Eq. 12-16 on the new
link), :func:`final_stage` by section 1 (l_{v,2}) with the joint box at the end (Eq. 17-19, 6).
:class:`StageCounts` counts what each section tested. The grids are those of Eq. (11) and (14)
(:func:`distance_grid`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gsj_core import Chain, DistanceBounds, angles_from_joints, distance_bounds, lO_interval, lv2_interval, \
    sphere_intersection

from .common import branch_code, positive
from .space import Cylinder, point_clearance

__all__ = ["distance_grid", "expand_grid", "splitmix64", "Frontier", "StageCounts", "place_joint", "pair_stage",
           "final_stage", "ANGLE_CHUNK"]

#: rows per call of the joint-angle kernel (its temporaries stay in cache)
ANGLE_CHUNK = 16384


def distance_grid(chain: Chain, step: float, bounds: DistanceBounds | None = None) -> list[np.ndarray]:
    """Eq. (11) and (14): for each distance (paper order) the multiples of ``step`` inside its Eq. (11)
    interval [lower, upper] (lower from the joint limits, not the printed 0.6282).

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    step : float
        The grid step (> 0).
    bounds : gsj_core.DistanceBounds, optional
        The Eq. (11) intervals (default ``distance_bounds(chain)``).

    Returns
    -------
    list of (m_d,) float arrays
        One increasing grid per distance, l_v,n-1 first.
    """
    step = positive("step", step)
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


def expand_grid(lo: np.ndarray, hi: np.ndarray, ok: np.ndarray, grid: np.ndarray,
                tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Every (row, grid value) pair with the value inside [lo - tol, hi + tol] of its row, rows where ok.

    Parameters
    ----------
    lo, hi : (M,) float arrays
        Admissible interval of each row.
    ok : (M,) bool array
        The row has an interval at all.
    grid : (m,) float array
        Increasing grid values.
    tol : float, optional
        Slack at both ends.

    Returns
    -------
    row, j : (P,) int arrays
        Row and grid index of each pair, rows increasing.
    """
    jlo = np.searchsorted(grid, lo - tol, side="left")
    jhi = np.searchsorted(grid, hi + tol, side="right")
    cnt = np.where(ok, np.maximum(jhi - jlo, 0), 0)
    total = int(cnt.sum())
    row = np.repeat(np.arange(cnt.size), cnt)
    offs = np.cumsum(cnt) - cnt
    j = np.arange(total) - np.repeat(offs, cnt) + np.repeat(jlo, cnt)
    return row, j


def splitmix64(x: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser: a deterministic hash of integers (the Figure 8 sample is its bottom-k).

    Parameters
    ----------
    x : int array
        Values to hash.

    Returns
    -------
    uint64 array
        Their hashes, same shape.
    """
    z = x.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@dataclass
class Frontier:
    """The candidates after sections n-2 .. i.

    Attributes
    ----------
    idx : (M, k) int64 array
        Grid indices of the distances fixed so far (paper order).
    bits : (M, j) bool array
        Branch bits of the sections placed so far.
    joints : (M, n+1, 3) float array
        Joint centres, O_i .. O_n placed (O_0 = 0, the rest not yet).
    section : int
        The section placed last (its O_i is ``joints[:, section]``).
    """

    idx: np.ndarray
    bits: np.ndarray
    joints: np.ndarray
    section: int

    def __len__(self):
        return len(self.idx)

    def take(self, sel) -> "Frontier":
        """The candidates ``sel`` (an index, slice or mask) of this frontier.

        Parameters
        ----------
        sel : int array, slice or bool array
            Which rows.

        Returns
        -------
        Frontier
        """
        return Frontier(self.idx[sel], self.bits[sel], self.joints[sel], self.section)


@dataclass
class StageCounts:
    """Counters of one section of the narrowing.

    Attributes
    ----------
    section : int
        The section i.
    grid_points : int
        Parents x grid values x 2 branches: what a plain grid would test.
    evaluated : int
        Candidates inside the Eq. (10) interval, actually computed.
    eq10 : int
        Those whose spheres meet (Delta >= 0, a unique point).
    eq16 : int
        And whose newly fixed link(s) clear the boundary.
    limits : int
        (Last section only) and every joint inside the box.
    """

    section: int
    grid_points: int = 0
    evaluated: int = 0
    eq10: int = 0
    eq16: int = 0
    limits: int = 0

    def as_dict(self) -> dict:
        """The counters as a dict (the JSON form).

        Returns
        -------
        dict
        """
        return dict(self.__dict__)


def place_joint(chain: Chain, front: Frontier, row: np.ndarray, section: int, r0, lv, space: Cylinder,
                min_clear: float, stage: StageCounts) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """O_i = three spheres (Eq. 7) about O_0 (radius r0 = l_{O,i}), O_{i+1} (l_{i+1}), O_{i+2} (lv), both
    roots (a tangent point once); keeps the roots whose new link i+1 clears the boundary (Eq. 12-16).

    O_{i+1} was tested with link i+2 already and the clearance of a link is that of its worse end
    (:func:`gsj_paper.space.axis_clearance`), so testing the new point O_i is the link test.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    front : Frontier
        The parents.
    row : (P,) int array
        The parent of each candidate.
    section : int
        The section i placed.
    r0, lv : float or (P,) float arrays
        l_{O,i} and l_{v,i+1} of each candidate.
    space : Cylinder
        The narrow space.
    min_clear : float
        The clearance a link must exceed.
    stage : StageCounts
        Counters, updated in place.

    Returns
    -------
    rows2 : (Q,) int array
        Parent of each survivor (``row`` twice, + roots then - roots, filtered).
    branch : (Q,) bool array
        Its branch bit (True = the + root).
    pts : (Q, 3) float array
        Its O_i.
    keep : (2P,) bool array
        Which of the 2P roots survived.
    """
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


def pair_stage(chain: Chain, section: int, front: Frontier, grid_v: np.ndarray, grid_o: np.ndarray,
               bounds: DistanceBounds, space: Cylinder, min_clear: float, stage: StageCounts) -> Frontier:
    """Section i >= 2: l_{v,i+1} from its grid, l_{O,i} from the grid values inside its Eq. (10) interval
    (``gsj_core.lO_interval``: the spheres cannot miss), O_i by three spheres (Eq. 7), both roots, then
    Eq. (16) on link i+1 = O_i O_{i+1}.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    section : int
        The section i (>= 2).
    front : Frontier
        The candidates after section i+1 (or the pose, for i = n-2).
    grid_v, grid_o : float arrays
        The Eq. (14) grids of l_{v,i+1} and l_{O,i}.
    bounds : gsj_core.DistanceBounds
        The Eq. (11) intervals.
    space : Cylinder
        The narrow space.
    min_clear : float
        The clearance a link must exceed.
    stage : StageCounts
        Counters of this section, updated in place.

    Returns
    -------
    Frontier
        The survivors, two more grid indices and one more branch bit each.
    """
    m, gv = len(front), len(grid_v)
    c1 = np.repeat(front.joints[:, section + 1], gv, axis=0)
    c2 = np.repeat(front.joints[:, section + 2], gv, axis=0)
    lv = np.tile(grid_v, m)
    stage.grid_points += 2 * m * gv * len(grid_o)
    lo, hi, ok = lO_interval(chain, section, c1, c2, lv, bounds)
    row, j = expand_grid(lo, hi, ok, grid_o)
    parent, a = row // gv, row % gv
    rows2, branch, pts, keep = place_joint(chain, front, parent, section, grid_o[j], lv[row], space, min_clear,
                                           stage)
    a2 = np.concatenate([a, a])[keep]
    j2 = np.concatenate([j, j])[keep]
    joints = front.joints[rows2].copy()
    joints[:, section] = pts
    return Frontier(np.column_stack([front.idx[rows2], a2, j2]), np.column_stack([front.bits[rows2], branch]),
                    joints, section)


def final_stage(chain: Chain, front: Frontier, grids: list, radix: np.ndarray, bounds: DistanceBounds,
                space: Cylinder, min_clear: float, stage: StageCounts, per_branch: np.ndarray,
                chunk: int) -> tuple[int, np.ndarray]:
    """Section 1: l_{v,2} from the grid values inside its Eq. (10) interval (``gsj_core.lv2_interval``),
    O_1 by three spheres (Eq. 7, l_{O,1} = l_1), both roots; Eq. (16) on links 2 and 1; then the joint
    angles (Eq. 17-19, 6; ``gsj_core.angles_from_joints``) and the joint box.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    front : Frontier
        The candidates after section 2.
    grids : list of float arrays
        The Eq. (14) grids of every distance.
    radix : (2n-5,) int64 array
        Place values of the grid indices in a tuple's code.
    bounds : gsj_core.DistanceBounds
        The Eq. (11) intervals.
    space : Cylinder
        The narrow space.
    min_clear : float
        The clearance a link must exceed.
    stage : StageCounts
        Counters of section 1, updated in place.
    per_branch : (2^(n-2),) int64 array
        Passing pairs per branch combination, updated in place.
    chunk : int
        Candidates per batch (memory bound).

    Returns
    -------
    evaluated : int
        Candidates computed.
    codes : (P,) int64 array
        Codes (sum of grid index x radix) of the passing (tuple, branch) pairs.
    """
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
        row, j = expand_grid(lo[sub], hi[sub], ok[sub], grid)
        start = stop
        if not len(row):
            continue
        row = row + sub.start
        evaluated += 2 * len(row)
        rows2, branch, pts, keep = place_joint(chain, front, row, 1, chain.lengths[0], grid[j], space, min_clear,
                                               stage)
        if not len(rows2):
            continue
        joints = front.joints[rows2].copy()
        joints[:, 1] = pts
        inside = np.empty(len(joints), bool)
        for k in range(0, len(joints), ANGLE_CHUNK):          # cache-sized batches of the angle kernel
            beta, gamma = angles_from_joints(chain, joints[k:k + ANGLE_CHUNK])
            inside[k:k + ANGLE_CHUNK] = chain.within_limits(beta, gamma)
        stage.limits += int(inside.sum())
        if inside.any():
            bits = np.column_stack([front.bits[rows2], branch])[inside]
            per_branch += np.bincount(branch_code(bits), minlength=len(per_branch))
            idx = np.column_stack([front.idx[rows2], np.concatenate([j, j])[keep]])[inside]
            out.append((idx * radix).sum(axis=1))
    return evaluated, (np.concatenate(out) if out else np.zeros(0, np.int64))
