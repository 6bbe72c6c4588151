"""``grid``: the paper's determination algorithm for the distances (Lou et al. 2021, Figure 7), made a
complete search.

What Figure 7 does (Section 3.3.2), per section i (placing O_i, i.e. link i+1):

1. Eq. (11): the rough range of each distance from the joint limits, l_{v,i+1} in [lv_min, lv_max]
   (the bend-cone bound, 1.9086 for the paper's arm; MATH.md corrects the printed 0.6282) and l_{O,i}
   in [lO_min, lO_max];
2. Eq. (14): grids over those ranges, l = l_min + k * step, k = 0, 1, ..., N (l_min + N step <= l_max);
   the paper uses step = 0.001;
3. Eq. (10): keep the pairs (l_v, l_O) for which the spheres meet (Delta >= 0 in Eq. 9); here via
   ``gsj_core.lO_interval`` / ``lv2_interval``, which give exactly the l_O (l_v,2 for section 1) for which
   they meet, so a grid point is kept iff it lies in that interval; both roots (branches) of Eq. (9);
4. Eq. (12)-(16): the collision test of the link being fixed. The paper samples points A_i(u) on the link
   axis at u = k3 * du (Eq. 13, 15) and demands a distance to the boundary points C_{i,v} above the
   envelope (Eq. 16). Here the link is a capsule of radius delta (``chain.link_radius``) and pybullet gives
   its exact distance to the walls (``Problem.links_clearance``): a candidate passes iff
   clearance > ``min_clearance`` (default 0, i.e. axis distance > delta; the text of Eq. 16 prints 2 delta,
   which the paper's own Section 4.1 solution does not meet, see docs/planners.md), and never less than
   gsj_env's ``COLLISION_TOL`` (0.001), the verification's test (``base.clearance_floor``). For section 1 the
   candidate also fixes link 1, and both links are tested.
5. The successive narrowing: the set kept for section i is the starting point of section i-1 (its sphere
   centres are the joints just placed), and the joint box, which can only be checked once every joint is
   placed (MATH.md), is tested last.

Figure 7 enumerates every combination that passes (its Figure 8) and leaves the choice to the user. As a
planner that has to return one configuration, this module walks the same tree depth-first: at each
section the grid candidates that pass steps 3-4 are sorted by decreasing clearance and visited in that
order, and the search stops at the first complete configuration that is inside the joint box (checked
before the last section's two queries, so a candidate outside it costs none: ``info["out_of_box"]``). The
answer is deterministic (no random numbers). ``budget`` caps the collision queries (the full tree at the
paper's step is far too large to walk), ``branch`` (0 = all, the paper's exhaustive choice) optionally
caps the children visited per node.
"""

from __future__ import annotations

import numpy as np

from gsj_core import distance_bounds, lO_interval, lv2_interval

from .base import Planner, Proposal, Walk, clearance_floor, float_option, int_option
from .depth_first import DepthFirst
from .options import Option

__all__ = ["GridPlanner", "make", "OPTIONS", "grid_points", "grid_pairs", "MAX_GRID_PAIRS"]

#: the most (l_v, l_O) grid pairs one node may hold: a node builds arrays of ~100 bytes per pair (the
#: Eq. 10 mask, both branches, the placements), so this keeps a node under ~1 GB
MAX_GRID_PAIRS = 10_000_000


def grid_points(lo: float, hi: float, step: float) -> np.ndarray:
    """Eq. (14): lo + k step for k = 0..N with lo + N step <= hi.

    A tiny tolerance keeps hi itself when (hi - lo) is a multiple of step.

    Parameters
    ----------
    lo, hi : float
    step : float
        > 0.

    Returns
    -------
    numpy.ndarray
        (N+1,); empty when hi < lo.
    """
    if hi < lo:
        return np.zeros(0)
    count = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return lo + step * np.arange(count)


def grid_pairs(bounds, step: float) -> int:
    """The most (l_v, l_O) grid points one node of the search holds (Eq. 14 over the Eq. 11 ranges).

    Section i >= 2 crosses the l_{v,i+1} grid with the l_{O,i} grid; section 1 has the l_{v,2} grid only.

    Parameters
    ----------
    bounds : gsj_core.DistanceBounds
        Eq. (11) ranges (``lv_min``, ``lv_max``, ``lO_min``, ``lO_max``: dicts section -> bound).
    step : float
        > 0.

    Returns
    -------
    int
        Max over the sections (a Python int: no overflow for any step).
    """
    def count(lo, hi):
        lo, hi = float(lo), float(hi)
        return 0 if not hi >= lo else int((hi - lo) // step) + 1

    best = 0
    for s in bounds.lv_min:
        nv = count(bounds.lv_min[s], bounds.lv_max[s])
        no = count(bounds.lO_min[s], bounds.lO_max[s]) if s in bounds.lO_min else 1
        best = max(best, nv * no)
    return best


def place_distances_batch(problem, section: int, J: np.ndarray, lv, lO, br):
    """``Problem.place_distances`` over K grid points in one batched call (Eq. 7-9).

    Parameters
    ----------
    problem : gsj_env.Problem
    section : int
    J : numpy.ndarray
        (n+1, 3) joints, O_section and below unplaced.
    lv, lO : array_like
        (K,) distances l_{v,section+1}, l_{O,section}.
    br : array_like
        (K,) branches.

    Returns
    -------
    ok : numpy.ndarray
        (K,) bool, False where the spheres miss.
    joints : numpy.ndarray
        (K, 3) placed O_section (NaN where not ok).
    """
    pls = problem.place_distances(section, J, np.asarray(lv, float).reshape(-1), np.asarray(lO, float).reshape(-1),
                                  np.asarray(br, bool).reshape(-1))
    return np.asarray(pls.ok, bool), pls.joints


class _Search(DepthFirst):
    """One grid search (DepthFirst over the grid candidates of Figure 7)."""

    def __init__(self, planner, problem, bounds):
        super().__init__(planner, problem)
        self.bounds = bounds
        self.chain = problem.chain

    def grid(self, section: int, J: np.ndarray):
        """Steps 1-3: the grid candidates (l_v, l_O, branch) of ``section`` whose spheres meet."""
        step, b = self.p.step, self.bounds
        lv = grid_points(b.lv_min[section], b.lv_max[section], step)
        if section == 1:
            lo, hi, ok = lv2_interval(self.chain, J[2], J[3], bounds=b)
            lv = lv[bool(ok) & (lv >= lo) & (lv <= hi)] if lv.size else lv
            lO = np.full(lv.shape, float(self.chain.lengths[0]))
        else:
            lO_grid = grid_points(b.lO_min[section], b.lO_max[section], step)
            if lv.size == 0 or lO_grid.size == 0:
                return np.zeros(0), np.zeros(0), np.zeros(0, bool)
            lo, hi, ok = lO_interval(self.chain, section, np.broadcast_to(J[section + 1], lv.shape + (3,)),
                                     np.broadcast_to(J[section + 2], lv.shape + (3,)), lv, bounds=b)
            keep = ok[:, None] & (lO_grid[None, :] >= lo[:, None]) & (lO_grid[None, :] <= hi[:, None])
            iv, io = np.nonzero(keep)
            lv, lO = lv[iv], lO_grid[io]
        m = lv.size
        return np.concatenate([lv, lv]), np.concatenate([lO, lO]), np.concatenate([np.ones(m, bool), np.zeros(m, bool)])

    def candidates_at(self, section: int, J: np.ndarray) -> np.ndarray:
        """Steps 1-3 on the grid, then the placements of the points whose spheres meet."""
        lv, lO, br = self.grid(section, J)
        if lv.size == 0:
            return np.zeros((0, 3))
        ok, joints = place_distances_batch(self.problem, section, J, lv, lO, br)
        return joints[ok]


class GridPlanner(Planner):
    """Figure 7's grids (``step``), Eq. (10) and (12)-(16) filters, depth-first by clearance.

    Parameters
    ----------
    step : float, default 0.005
        Grid step of the distances (Eq. 14; the paper's is 0.001).
    budget : int, default 100000
        Collision queries at most.
    branch : int, default 0
        Children visited per node (0: all).
    min_clearance : float, default 0.0
        Links must clear by more than :func:`~agents.planners.base.clearance_floor` of it.
    """

    name = "grid"
    stochastic = False

    def __init__(self, step: float = 0.005, budget: int = 100000, branch: int = 0, min_clearance: float = 0.0):
        self.step = float_option("step", step)
        self.budget = int_option("budget", budget)
        self.branch = int_option("branch", branch, minimum=0)
        self.min_clearance = float_option("min_clearance", min_clearance, low=0.0, strict=False)
        self._bounds = {}          # Eq. (11) per chain: derived data only, does not change any answer

    def options(self) -> dict:
        """The planner's settings: ``step``, ``budget``, ``branch``, ``min_clearance``."""
        return {"step": self.step, "budget": self.budget, "branch": self.branch, "min_clearance": self.min_clearance}

    def bounds(self, chain):
        """Eq. (11) bounds of ``chain`` (computed once per chain geometry).

        Parameters
        ----------
        chain : gsj_core.Chain

        Returns
        -------
        gsj_core.DistanceBounds
        """
        key = (chain.n, chain.lengths.tobytes(), chain.twists.tobytes(), chain.beta_lo.tobytes(),
               chain.beta_hi.tobytes(), chain.gamma_lo.tobytes(), chain.gamma_hi.tobytes())
        if key not in self._bounds:
            self._bounds[key] = distance_bounds(chain)
        return self._bounds[key]

    def propose(self, problem, rng: np.random.Generator) -> Proposal:
        """The grid search of Figure 7 (see :meth:`Planner.propose` for the parameters).

        Raises
        ------
        ValueError
            Naming ``step``, before any query, when one node's grid would exceed MAX_GRID_PAIRS.
        """
        bounds = self.bounds(problem.chain)
        pairs = grid_pairs(bounds, self.step)
        if pairs > MAX_GRID_PAIRS:
            finest = self.step * (pairs / MAX_GRID_PAIRS) ** 0.5
            raise ValueError(f"step: {self.step:g} makes {pairs:.3g} grid points per node for this arm, more than "
                             f"the {MAX_GRID_PAIRS:.0e} that fit in memory; use step >= {finest:.2g}")
        search = _Search(self, problem, bounds)
        tip = Walk.measure_tip_clearance(problem)
        if tip <= clearance_floor(self.min_clearance):
            return Proposal(None, reason=f"link {problem.n} (fixed by the target) touches a wall (clearance {tip:.3g})",
                            dead_end=True, attempts=0)
        found = search.expand(0, problem.start())
        info = {"nodes": search.nodes, "candidates": search.candidates, "budget_cut": search.budget_cut,
                "out_of_box": search.out_of_box}
        if found is not None:
            return Proposal(found, attempts=search.nodes, info=info)
        budget_hit = search.spent() >= self.budget
        why = (f"budget of {self.budget} queries spent" if budget_hit else
               f"the grid (step {self.step:g}) holds no collision-free configuration inside the joint box")
        if search.best is None:
            return Proposal(None, reason=why, dead_end=True, attempts=search.nodes, info=info)
        return Proposal(search.best, reason=why, attempts=search.nodes, info=info)


def make(step: float = 0.005, budget: int = 100000, branch: int = 0, min_clearance: float = 0.0) -> GridPlanner:
    """Registry factory of ``grid`` (``grid:step=0.001``).

    Parameters
    ----------
    step : float, default 0.005
    budget : int, default 100000
    branch : int, default 0
    min_clearance : float, default 0.0

    Returns
    -------
    GridPlanner
    """
    return GridPlanner(step=step, budget=budget, branch=branch, min_clearance=min_clearance)


#: the options of :func:`make`, checked by :func:`agents.planners.make_planner` (:mod:`agents.planners.options`)
OPTIONS = {"step": Option("float", low=0.0, strict=True), "budget": Option("int", low=1),
           "branch": Option("int", low=0), "min_clearance": Option("float", low=0.0)}
