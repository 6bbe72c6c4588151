"""agents.plots: the 3D axes of every picture get the light grid (matplotlib reads it when the axes are made)."""

from __future__ import annotations

import numpy as np

from agents.plots import GRID_3D, add_axes3d, pyplot


def test_add_axes3d_draws_the_light_grid_and_leaves_the_defaults_alone():
    import matplotlib

    plt = pyplot()
    before = matplotlib.rcParams["grid.color"]
    fig = plt.figure()
    try:
        ours = add_axes3d(fig, 1, 2, 1)
        plain = fig.add_subplot(1, 2, 2, projection="3d")
        fig.canvas.draw()
        for axis in (ours.xaxis, ours.yaxis, ours.zaxis):
            assert np.allclose(axis.gridlines.get_color(), [GRID_3D])
        assert not np.allclose(plain.xaxis.gridlines.get_color(), [GRID_3D])   # the default is another grey
        assert matplotlib.rcParams["grid.color"] == before
    finally:
        plt.close(fig)
