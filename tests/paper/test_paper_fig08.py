"""Figure 8 (gsj_paper.fig08, gsj_paper.narrowing): the successive narrowing against the full grid."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import gsj_paper as G
from gsj_core import solve
from gsj_core import paper as P


def test_figure8_successive_narrowing_equals_the_full_grid(chain, space):
    tip = P.tip_pose()
    f8 = G.figure8(chain, tip, space, step=0.02)
    grid = np.array(list(itertools.product(*f8.grids)))
    br = G.branch_combinations(chain)
    s = solve(chain, tip, grid[:, None, :], br[None])
    ok = s.within_limits & (G.link_axis_clearances(space, s.joints).min(axis=-1) > chain.link_radius)
    assert f8.full_grid == len(grid)
    assert f8.n_combinations == int(ok.any(axis=1).sum()) > 0
    assert f8.n_solutions == int(ok.sum())
    assert f8.per_branch == {G.branch_name(b): int(c) for b, c in zip(br, ok.sum(axis=0))}
    assert f8.evaluated < 2 * f8.full_grid * len(br) / 10           # the narrowing pays
    passing = grid[ok.any(axis=1)]
    np.testing.assert_allclose(f8.lower, passing.min(axis=0))
    np.testing.assert_allclose(f8.upper, passing.max(axis=0))
    for d in range(grid.shape[1]):
        vals, counts = np.unique(passing[:, d], return_counts=True)
        np.testing.assert_array_equal(f8.histograms[d][np.searchsorted(f8.grids[d], vals)], counts)
    # the sample is made of passing tuples
    assert len(f8.sample) == f8.n_combinations
    assert {tuple(r) for r in np.round(f8.sample, 9)} == {tuple(r) for r in np.round(passing, 9)}


def test_figure8_with_printed_eq16_is_empty(chain, space):
    f8 = G.figure8(chain, P.tip_pose(), space, step=0.02, clearance_factor=2.0)
    assert f8.last_link_clearance < 0.4
    assert f8.n_combinations == 0 and f8.n_solutions == 0


def test_figure8_rejects_bad_arguments(chain, space):
    with pytest.raises(ValueError, match="step"):
        G.figure8(chain, P.tip_pose(), space, step=0)
    with pytest.raises(ValueError, match="step"):
        G.figure8(chain, P.tip_pose(), space, step=0.3)         # no grid value inside [1.9086, 2]
    with pytest.raises(ValueError, match="tip_pose"):
        G.figure8(chain, np.eye(3), space, step=0.02)
