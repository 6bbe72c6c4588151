"""Compiled elementary functions of the kernels: atan2 and (sin, cos) as inlined polynomials (numba).

The C library's ``atan2``, ``sin`` and ``cos`` are opaque calls from compiled code, each with its own
argument reduction for the whole real line; the kernels call them in every joint of every target
(Eq. 6 takes two atan2 per joint; the forward kinematics of gsj_core.ik_joint a sin and a cos per
angle). These are the classic polynomial forms, as compiled scalar functions (called, not inlined by
numba, where inlining costs more compile time than it saves, benchmarks/README.md; atan2 also inlined,
as :data:`atan2_inline`, into the loops of gsj_core.kernels.solve_batch that vectorize across targets):

* :func:`atan2` (and :data:`atan2_inline`, the same function inlined) : the reduction to
  t = min(|x|, |y|) / max(|x|, |y|) in [0, 1], Cephes' rational approximation of atan on [0, 0.66]
  (and on (0.66, 1] through atan t = pi/4 + atan((t-1)/(t+1)), computed as (min - max) / (min + max):
  two divisions in all), the octant restored with pi/2 and pi split in two doubles; NaN tested last
  (a select, no early return). Within a few units in the last place of the correctly rounded value
  (the tests compare with ``math.atan2``); signed zeros, infinities and NaN as C99's atan2.
* :func:`sin_cos` : fdlibm's kernels (the minimax polynomials of degree 13 and 14 on [-pi/4, pi/4],
  under one unit in the last place there); outside [-pi/4, pi/4] the C library's ``sin`` and ``cos``
  (a joint angle rarely leaves that interval: the kernels' angles are bends of a universal joint).

Compiled with ``cache=True`` and ``error_model="numpy"`` like gsj_core.kernels.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["atan2", "atan2_inline", "sin_cos"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")

_PIO2_HI = 1.5707963267948966              # pi/2 = _PIO2_HI + _PIO2_LO
_PIO2_LO = 6.123233995736766e-17
_PI_HI = 3.141592653589793                 # pi = _PI_HI + _PI_LO
_PI_LO = 1.2246467991473532e-16
_PIO4 = 0.7853981633974483
# Cephes atan.c: atan(x) = x + x^3 P(x^2) / Q(x^2) on |x| <= 0.66
_P0, _P1, _P2, _P3, _P4 = (-8.750608600031904122785e-01, -1.615753718733365076637e+01,
                           -7.500855792314704667340e+01, -1.228866684490136173410e+02,
                           -6.485021904942025371773e+01)
_Q0, _Q1, _Q2, _Q3, _Q4 = (2.485846490142306297962e+01, 1.650270098316988542046e+02,
                           4.328810604912902668951e+02, 4.853903996359136964868e+02,
                           1.945506571482613964425e+02)
# fdlibm k_sin.c / k_cos.c
_S1, _S2, _S3, _S4, _S5, _S6 = (-1.66666666666666324348e-01, 8.33333333332248946124e-03,
                                -1.98412698298579493134e-04, 2.75573137070700676789e-06,
                                -2.50507602534068634195e-08, 1.58969099521155010221e-10)
_C1, _C2, _C3, _C4, _C5, _C6 = (4.16666666666666019037e-02, -1.38888888888741095749e-03,
                                2.48015872894767294178e-05, -2.75573143513906633035e-07,
                                2.08757232129817482790e-09, -1.13596475577881948265e-11)


def _atan2(y, x):
    """The angle of the point (x, y), radians in [-pi, pi] (C99's atan2, polynomial form).

    Parameters
    ----------
    y, x : float
        The coordinates.

    Returns
    -------
    float
        atan2(y, x); NaN if either is NaN.
    """
    ax, ay = abs(x), abs(y)
    mx, mn = (ax, ay) if ax >= ay else (ay, ax)
    if ax == ay:                                   # equal magnitudes (both infinite included), or both zero
        big, s = mx > 0.0, 0.0
    elif mn > 0.66 * mx:                           # atan t = pi/4 + atan s, s = (t - 1) / (t + 1)
        big = True
        s = (mn - mx) / (mn + mx) if mx <= 1e300 else (0.5 * mn - 0.5 * mx) / (0.5 * mn + 0.5 * mx)
    else:
        big, s = False, mn / mx
    z = s * s
    num = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    den = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    a = s * (z * num / den) + s                    # atan s, Cephes
    if big:
        a = _PIO4 + (a + 0.5 * _PIO2_LO)
    neg = x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0)
    if ay > ax:                                    # the octants: pi/2 -+ atan(|x| / |y|)
        r = ((_PIO2_HI + a) if neg else (_PIO2_HI - a)) + _PIO2_LO
    else:
        r = (_PI_HI - a) + _PI_LO if neg else a
    return x + y if (x != x or y != y) else math.copysign(r, y)     # NaN last: no early exit (vectorizes)


#: :func:`_atan2` compiled as a function of its own (called from compiled code)
atan2 = njit(**_JIT)(_atan2)
#: the same function inlined into its callers (numba IR inlining), for the loops that LLVM vectorizes
#: across targets (gsj_core.kernels.solve_batch): a call would keep them scalar
atan2_inline = njit(**_JIT, inline="always")(_atan2)


@njit(**_JIT)
def sin_cos(x):
    """sin x and cos x together (fdlibm's kernels on [-pi/4, pi/4], the C library's elsewhere).

    Parameters
    ----------
    x : float
        Radians.

    Returns
    -------
    tuple of float
        (sin x, cos x).
    """
    if not abs(x) <= _PIO4:                        # NaN too
        return math.sin(x), math.cos(x)
    z = x * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    s = x + z * x * (_S1 + z * r)
    q = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + z * q)
    return s, c
