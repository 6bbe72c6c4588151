import itertools
import subprocess
import sys

import numpy as np
import pytest

from gsj_core import Chain, paper, solve, zero_roll


def test_zero_roll_on_the_paper_pose():
    """Holding all distances but l_v4, find the l_v4 that also meets n_5 and s_5 (full 6-DOF pose)."""
    c = Chain.paper()
    found = 0
    for br in itertools.product([True, False], repeat=3):
        fix = zero_roll(c, paper.tip_pose(), paper.DISTANCES, br, index=0)
        if not fix.found:
            assert fix.reason
            continue
        found += 1
        assert abs(fix.solution.roll_error) < 1e-8
        assert fix.solution.within_limits and fix.solution.position_error < 1e-12
        # the full pose is met: forward of the angles gives the target rotation
        from gsj_core import forward
        F = forward(c, fix.solution.beta, fix.solution.gamma)
        np.testing.assert_allclose(F[-1], paper.tip_pose(), atol=1e-7)
        assert fix.distances[1:].tolist() == paper.DISTANCES[1:].tolist()
    assert found >= 1


def test_zero_roll_reports_when_there_is_no_root():
    c = Chain.paper()
    fix = zero_roll(c, paper.tip_pose(), paper.DISTANCES, [True] * 3, index=0, interval=(1.99, 1.991), samples=8)
    assert not fix.found and fix.reason and np.isnan(fix.value)


@pytest.mark.parametrize("kwargs, word", [
    (dict(index=5), "index"), (dict(index=-1), "index"), (dict(index=True), "index"),
    (dict(index=0, interval=(2.0, 1.0)), "interval"), (dict(index=0, samples=2), "samples"),
])
def test_zero_roll_bad_input(kwargs, word):
    with pytest.raises(ValueError, match=word):
        zero_roll(Chain.paper(), paper.tip_pose(), paper.DISTANCES, [True] * 3, **kwargs)


def test_gsj_core_imports_neither_pybullet_nor_torch():
    code = "import sys, gsj_core; print(sorted(m for m in ('pybullet', 'torch', 'gymnasium') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"
