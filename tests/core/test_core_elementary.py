"""gsj_core.elementary (the kernels' atan2 and sin/cos) against the C library through Python's math."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core.elementary import atan2, sin_cos


def _ulps(a: float, b: float) -> float:
    """|a - b| in units of the last place of b."""
    return abs(a - b) / math.ulp(b) if b != 0 else (0.0 if a == 0 else math.inf)


finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=2000, deadline=None)
@given(y=finite, x=finite)
def test_atan2_within_two_ulps_of_the_c_library(y, x):
    assert _ulps(atan2(y, x), math.atan2(y, x)) <= 2.0


@settings(max_examples=500, deadline=None)
@given(angle=st.floats(-math.pi, math.pi), r=st.floats(1e-6, 1e6))
def test_atan2_of_points_on_circles(angle, r):
    """The kernels' use: the angle of (r cos a, r sin a), every octant."""
    y, x = r * math.sin(angle), r * math.cos(angle)
    assert _ulps(atan2(y, x), math.atan2(y, x)) <= 2.0


SPECIAL = [0.0, -0.0, math.inf, -math.inf, 1.0, -1.0, 5e-324, -5e-324, 1.7976931348623157e308]


@pytest.mark.parametrize("y", SPECIAL)
@pytest.mark.parametrize("x", SPECIAL)
def test_atan2_special_values_as_c99(y, x):
    """Signed zeros, infinities, the smallest subnormal and the largest double: the value and its sign
    as C99 (math.atan2) to 2 ulps."""
    got, want = atan2(y, x), math.atan2(y, x)
    assert math.copysign(1.0, got) == math.copysign(1.0, want)
    assert _ulps(got, want) <= 2.0


@pytest.mark.parametrize("y, x", [(math.nan, 1.0), (1.0, math.nan), (math.nan, math.nan), (math.inf, math.nan)])
def test_atan2_nan_in_nan_out(y, x):
    assert math.isnan(atan2(y, x))


@settings(max_examples=2000, deadline=None)
@given(x=st.floats(-math.pi / 4, math.pi / 4))
def test_sin_cos_within_one_ulp_on_the_kernel_interval(x):
    s, c = sin_cos(x)
    assert _ulps(s, math.sin(x)) <= 1.0 and _ulps(c, math.cos(x)) <= 1.0


@settings(max_examples=500, deadline=None)
@given(x=finite)
def test_sin_cos_outside_the_kernel_interval_is_the_c_library(x):
    if abs(x) > math.pi / 4:
        assert sin_cos(x) == (math.sin(x), math.cos(x))


def test_sin_cos_of_nan_and_inf():
    for x in (math.nan, math.inf, -math.inf):
        s, c = sin_cos(x)
        assert math.isnan(s) and math.isnan(c)


def test_sin_cos_dense_grid_matches_numpy():
    """A dense grid over [-pi/4, pi/4] compiled in a loop (the inlined form the kernels use)."""
    from numba import njit

    @njit
    def both(x, s, c):
        for i in range(x.shape[0]):
            s[i], c[i] = sin_cos(x[i])

    x = np.linspace(-math.pi / 4, math.pi / 4, 200_001)
    s, c = np.empty_like(x), np.empty_like(x)
    both(x, s, c)
    assert np.all(np.abs(s - np.sin(x)) <= np.spacing(np.abs(np.sin(x))))
    assert np.all(np.abs(c - np.cos(x)) <= np.spacing(np.abs(np.cos(x))))
