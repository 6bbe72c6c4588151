"""The value checks of gsj_core.solve and gsj_core.ik, compiled (numba): finite poses with a proper last
row and rotation block, finite and positive distances.

:func:`check_inputs` returns one of the ``INPUT_*`` codes (the first failure met, in a fixed order of
precedence) with the worst deviation of R^T R from I and the smallest det R; the callers raise on them.
``gsj_core.kernels`` re-exports these names (its :func:`gsj_core.kernels.solve_batch` runs the checks block
by block). Compiled with ``cache=True`` and ``error_model="numpy"`` like gsj_core.kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["check_inputs", "INPUT_OK", "INPUT_NONFINITE_POSE", "INPUT_LAST_ROW", "INPUT_NONFINITE_DISTANCES",
           "INPUT_NONPOSITIVE_DISTANCES"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")

#: the return codes of :func:`check_inputs`
INPUT_OK, INPUT_NONFINITE_POSE, INPUT_LAST_ROW, INPUT_NONFINITE_DISTANCES, INPUT_NONPOSITIVE_DISTANCES = range(5)


@njit(**_JIT)
def check_inputs(tip, dist):
    """The value checks of :func:`gsj_core.solve`, compiled.

    Finite pose, last row [0, 0, 0, 1] (to 1e-3), finite and positive distances; then the rotation
    block: worst |R^T R - I| and smallest det R.

    Parameters
    ----------
    tip : numpy.ndarray
        (B, 16) poses, row-major.
    dist : numpy.ndarray
        (B, 2n-5) distances (or (0, 0) to check poses only).

    Returns
    -------
    tuple
        (code, worst, det_min) with code one of the ``INPUT_*`` constants (the first failure met).
    """
    code = INPUT_OK
    worst, det_min = 0.0, np.inf
    for b in range(tip.shape[0]):
        t = tip[b]
        acc = 0.0
        for k in range(16):                           # x - x is NaN exactly when x is NaN or infinite
            acc += t[k] - t[k]
        if acc != 0.0:
            return INPUT_NONFINITE_POSE, worst, det_min
        if (abs(t[12]) > 1e-3 or abs(t[13]) > 1e-3 or abs(t[14]) > 1e-3 or abs(t[15] - 1.0) > 1e-3) \
                and code == INPUT_OK:
            code = INPUT_LAST_ROW
        for k in range(3):
            for m in range(k, 3):
                s = t[k] * t[m] + t[4 + k] * t[4 + m] + t[8 + k] * t[8 + m]
                worst = max(worst, abs(s - 1.0) if k == m else abs(s))
        det = ((t[4] * t[9] - t[8] * t[5]) * t[2] + (t[8] * t[1] - t[0] * t[9]) * t[6]
               + (t[0] * t[5] - t[4] * t[1]) * t[10])
        det_min = min(det_min, det)
    for b in range(dist.shape[0]):
        acc = 0.0
        for k in range(dist.shape[1]):
            acc += dist[b, k] - dist[b, k]
        if acc != 0.0:
            return INPUT_NONFINITE_DISTANCES, worst, det_min
    if code != INPUT_OK:
        return code, worst, det_min
    for b in range(dist.shape[0]):
        for k in range(dist.shape[1]):
            if not dist[b, k] > 0:
                return INPUT_NONPOSITIVE_DISTANCES, worst, det_min
    return code, worst, det_min
