"""Figure 9, the l_v4 sweep (gsj_paper.fig09)."""

from __future__ import annotations

import numpy as np
import pytest

import gsj_paper as G
from gsj_core import paper as P


def test_figure9_sweep(chain, space):
    vals = np.unique(np.round(np.r_[P.FIG9_LV4, G.FIG9_LAST], 10))
    f9 = G.figure9(chain, P.tip_pose(), space, vals, P.DISTANCES[1:])
    assert f9.whole_sweep == ["+-+", "-++"]
    assert f9.last_link_motion < 1e-12                         # link 5 does not move
    assert not f9.solvable[-1] and f9.solvable[:-1].all()      # the printed end 1.9989 has no solution
    assert len(f9.edges) == 1 and 1.9983 < f9.edges[0] < 1.9989
    # a fixed all-'+' sign of Eq. (9) stays within the limits but switches configuration twice
    plus = f9.paper_choice["+++"]
    assert plus["within_limits"] == int(f9.solvable.sum())
    assert len(plus["jumps"]) == 2 and all(d > 0.2 for _, _, d in plus["jumps"])
    with pytest.raises(ValueError, match="others"):
        G.figure9(chain, P.tip_pose(), space, vals, P.DISTANCES)
