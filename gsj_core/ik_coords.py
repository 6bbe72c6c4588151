"""The search space of :func:`gsj_core.ik`: coordinates in [0, 1]^(2n-5) -> configurations (compiled).

* :func:`build` : the configuration of coordinates u (Eq. 4, 7-9; the intervals of Eq. 10-11 given
  the centres already placed), the never-miss draws of :func:`gsj_core.ik` (its module doc).
* :func:`reference_curve` (:func:`reference_curve_in`), :func:`coords_near` : the reference-curve draws for long arms: centres along
  a cubic Hermite curve from O_0 to O_{n-1}, and the coordinates and branches that follow them.
* :func:`splitmix_uniform` : the per-target random stream.

Compiled with ``cache=True`` like gsj_core.kernels; the chain enters as
:func:`gsj_core.kernels.chain_params`, the intervals as :func:`gsj_core.ik.ik_bounds`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import place_section, place_tip

__all__ = ["build", "reference_curve", "reference_curve_in", "coords_near", "splitmix_uniform", "CURVE_SAMPLES"]

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_JIT)
def splitmix_uniform(state):
    """splitmix64: the next float in [0, 1) of the stream ``state``.

    Parameters
    ----------
    state : numpy.ndarray
        (1,) uint64, advanced in place.

    Returns
    -------
    float
    """
    z = state[0] + np.uint64(0x9E3779B97F4A7C15)
    state[0] = z
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(**_JIT)
def _range_to_circle(cx, cy, cz, ax, ay, az, rad, qx, qy, qz):
    """Smallest and largest distance from q to the circle (centre c, unit axis a, radius rad)."""
    mx, my, mz = cx - qx, cy - qy, cz - qz
    mm = mx * mx + my * my + mz * mz
    h = mx * ax + my * ay + mz * az
    rho = np.sqrt(max(mm - h * h, 0.0))
    base = mm + rad * rad
    two = 2.0 * rad * rho
    return np.sqrt(max(base - two, 0.0)), np.sqrt(max(base + two, 0.0))


@njit(**_JIT, _nrt=False)
def _section_range(params, bnd, p, i, k, lv):
    """The interval the coordinate of section i draws from, given the centres already placed.

    For i >= 2: the l_{O,i} interval (Eq. 10-11) on the placing circle of l_v = ``lv``; for i = 1: the
    l_{v,2} interval (``distances.lv2_interval``). Returns (ok, lo, hi); ok False when the circle lies
    beyond reach. Where the interval is empty because the circle comes no farther than the Eq. (11)
    lower bound, lo = hi = the farthest distance (module doc)."""
    c1x, c1y, c1z = p[i + 1, 0], p[i + 1, 1], p[i + 1, 2]
    if i > 1:
        r1 = params[0, i]
        vx, vy, vz = p[i + 2, 0] - c1x, p[i + 2, 1] - c1y, p[i + 2, 2] - c1z
        dd = np.sqrt(vx * vx + vy * vy + vz * vz)
        vx, vy, vz = vx / dd, vy / dd, vz / dd
        h = (r1 * r1 - lv * lv + dd * dd) / (2.0 * dd)           # placing circle (distances.placing_circle)
        rad = np.sqrt(max(r1 * r1 - h * h, 0.0))
        dmin, dmax = _range_to_circle(c1x + h * vx, c1y + h * vy, c1z + h * vz, vx, vy, vz, rad, 0.0, 0.0, 0.0)
        lo, hi = max(dmin, bnd[2, k]), min(dmax, bnd[3, k])                          # Eq. (10)-(11)
        floor = bnd[2, k]
    else:
        r0, r1 = params[0, 0], params[0, 1]
        dd = np.sqrt(c1x * c1x + c1y * c1y + c1z * c1z)
        vx, vy, vz = c1x / dd, c1y / dd, c1z / dd
        h = (r0 * r0 - r1 * r1 + dd * dd) / (2.0 * dd)           # circle (O_0, l_1), (O_2, l_2)
        rad = np.sqrt(max(r0 * r0 - h * h, 0.0))
        dmin, dmax = _range_to_circle(h * vx, h * vy, h * vz, vx, vy, vz, rad, p[3, 0], p[3, 1], p[3, 2])
        lo, hi = max(dmin, bnd[0, k]), min(dmax, bnd[1, k])                          # distances.lv2_interval
        floor = bnd[0, k]
    if not lo <= hi:
        if not dmax < floor:                  # out of reach of the first i links
            return False, lo, hi
        lo = hi = dmax                        # below the Eq. (11) bound: the nearest, left to the box
    return True, lo, hi


@njit(**_JIT, _nrt=False)
def build(params, bnd, t, u, br, p, dist, ctr):
    """Place O_{n-1} .. O_1 (Eq. 4, 7-9) from the coordinates ``u`` in [0, 1] (module doc).

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`gsj_core.kernels.chain_params`.
    bnd : numpy.ndarray
        (5, n-2) from :func:`gsj_core.ik.ik_bounds`.
    t : numpy.ndarray
        (16,) the target, row-major.
    u : numpy.ndarray
        (2n-5,) coordinates, one per distance in the paper's order.
    br : numpy.ndarray
        (n-2,) bool branches; the entry of section 1 is written (module doc).
    p : numpy.ndarray
        (n+1, 3) output: the joint centres.
    dist : numpy.ndarray
        (2n-5,) output: the distances.
    ctr : numpy.ndarray
        (1,) int64, incremented: the count of configurations built.

    Returns
    -------
    bool
        False when a placing circle lies beyond reach or a section fails.
    """
    n = params.shape[1]
    ctr[0] += 1
    place_tip(params, t, p)
    for i in range(n - 2, 0, -1):
        k = n - 2 - i
        if i > 1:
            lv = bnd[0, k] + u[2 * k] * (bnd[1, k] - bnd[0, k])
            ok, lo, hi = _section_range(params, bnd, p, i, k, lv)
            if not ok:
                return False
            r0 = lo + u[2 * k + 1] * (hi - lo)
            dist[2 * k + 1] = r0
        else:
            r0 = params[0, 0]
            ok, lo, hi = _section_range(params, bnd, p, i, k, 0.0)
            if not ok:
                return False
            lv = lo + u[2 * k] * (hi - lo)
            # the branch of section 1: the side of the plane (O_0, O_2, O_3) nearer the base axis z (joint 1
            # bends least there); written into br, the branch drawn for it is not used
            br[k] = p[2, 0] * p[3, 1] - p[2, 1] * p[3, 0] >= 0.0       # z component of O_2 x O_3
        dist[2 * k] = lv
        ok, _ = place_section(params, i, p, r0, lv, br[k])
        if not ok:
            return False
    return True


@njit(**_JIT)
def reference_curve(params, t, s0, s1, ref):
    """Reference centres along a cubic Hermite curve from O_0 to O_{n-1} (the shape to draw around).

    The curve leaves O_0 along the base axis z with a tangent of length s0 and reaches O_{n-1}
    (Eq. 4) along the approach a with a tangent of length s1; ref[k] is its point at the fraction
    (l_1 + ... + l_k) / (l_1 + ... + l_{n-1}) of the parameter, k = 0 .. n-1.

    Parameters
    ----------
    params : numpy.ndarray
        (7, n) from :func:`gsj_core.kernels.chain_params`.
    t : numpy.ndarray
        (16,) the target, row-major.
    s0, s1 : float
        The tangent lengths at O_0 and O_{n-1}.
    ref : numpy.ndarray
        (n+1, 3) output (rows 0 .. n-1 written).
    """
    reference_curve_in(params, t, s0, s1, ref, np.empty(CURVE_SAMPLES + 1))


@njit(**_JIT, _nrt=False)
def reference_curve_in(params, t, s0, s1, ref, arc):
    """:func:`reference_curve` with its scratch given (compiled without reference counting, as
    gsj_core.ik's kernels called per draw).

    Parameters
    ----------
    params, t, s0, s1, ref
        As :func:`reference_curve`.
    arc : numpy.ndarray
        (CURVE_SAMPLES + 1,) float scratch: the curve's arc length at the ends of its chords.
    """
    n = params.shape[1]
    place_tip(params, t, ref)
    inv_a = 1.0 / np.sqrt(t[2] * t[2] + t[6] * t[6] + t[10] * t[10])
    ax, ay, az = t[2] * inv_a, t[6] * inv_a, t[10] * inv_a
    qx, qy, qz = ref[n - 1, 0], ref[n - 1, 1], ref[n - 1, 2]
    total = 0.0
    for k in range(n - 1):
        total += params[0, k]
    # the curve's arc length at SAMPLES + 1 parameters (the reference points are spaced by arc length)
    arc[0] = 0.0
    x0 = y0 = z0 = 0.0
    for j in range(1, CURVE_SAMPLES + 1):
        x1, y1, z1 = _hermite(j / CURVE_SAMPLES, s0, s1, qx, qy, qz, ax, ay, az)
        arc[j] = arc[j - 1] + np.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
        x0, y0, z0 = x1, y1, z1
    acc = 0.0
    j = 0
    for k in range(1, n - 1):
        acc += params[0, k - 1]
        want = acc / total * arc[CURVE_SAMPLES]
        while j < CURVE_SAMPLES - 1 and arc[j + 1] < want:
            j += 1
        seg = arc[j + 1] - arc[j]
        s = (j + ((want - arc[j]) / seg if seg > 0 else 0.0)) / CURVE_SAMPLES
        ref[k, 0], ref[k, 1], ref[k, 2] = _hermite(s, s0, s1, qx, qy, qz, ax, ay, az)


#: the reference curve's arc length is summed over this many chords
CURVE_SAMPLES = 16


@njit(**_JIT)
def _hermite(s, s0, s1, qx, qy, qz, ax, ay, az):
    """The cubic Hermite curve from the origin (tangent s0 z) to q (tangent s1 a) at parameter s."""
    s2, s3 = s * s, s * s * s
    h10, h01, h11 = s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2
    return h01 * qx + h11 * s1 * ax, h01 * qy + h11 * s1 * ay, h10 * s0 + h01 * qz + h11 * s1 * az


@njit(**_JIT, _nrt=False)
def coords_near(params, bnd, t, ref, u, br, p, dist, ctr):
    """The coordinates u and branches whose configuration follows the reference centres ``ref``.

    Section by section (i = n-2 .. 1, as :func:`build`): the distances the reference point R_i would
    give from the centres already placed (l_v = |R_i - O_{i+2}|, l_O = |R_i|), clamped to the
    section's intervals, and the branch on the side of the plane (O_0, O_{i+1}, O_{i+2}) where R_i
    lies (section 1 keeps :func:`build`'s rule). Builds the configuration on the way.

    Parameters
    ----------
    params, bnd, t, p, dist, ctr
        As :func:`build`.
    ref : numpy.ndarray
        (n+1, 3) reference centres (:func:`reference_curve`).
    u, br : numpy.ndarray
        (2n-5,) and (n-2,) outputs.

    Returns
    -------
    bool
        As :func:`build`.
    """
    n = params.shape[1]
    ctr[0] += 1
    place_tip(params, t, p)
    for i in range(n - 2, 0, -1):
        k = n - 2 - i
        rx, ry, rz = ref[i, 0], ref[i, 1], ref[i, 2]
        lv_t = np.sqrt((rx - p[i + 2, 0]) ** 2 + (ry - p[i + 2, 1]) ** 2 + (rz - p[i + 2, 2]) ** 2)
        if i > 1:
            span = bnd[1, k] - bnd[0, k]
            u[2 * k] = min(max((lv_t - bnd[0, k]) / span, 0.0), 1.0) if span > 0 else 1.0
            lv = bnd[0, k] + u[2 * k] * span
            ok, lo, hi = _section_range(params, bnd, p, i, k, lv)
            if not ok:
                return False
            r_t = np.sqrt(rx * rx + ry * ry + rz * rz)
            u[2 * k + 1] = min(max((r_t - lo) / (hi - lo), 0.0), 1.0) if hi > lo else 1.0
            r0 = lo + u[2 * k + 1] * (hi - lo)
            dist[2 * k + 1] = r0
            cx = p[i + 1, 1] * p[i + 2, 2] - p[i + 1, 2] * p[i + 2, 1]
            cy = p[i + 1, 2] * p[i + 2, 0] - p[i + 1, 0] * p[i + 2, 2]
            cz = p[i + 1, 0] * p[i + 2, 1] - p[i + 1, 1] * p[i + 2, 0]
            br[k] = rx * cx + ry * cy + rz * cz >= 0.0
        else:
            r0 = params[0, 0]
            ok, lo, hi = _section_range(params, bnd, p, i, k, 0.0)
            if not ok:
                return False
            u[2 * k] = min(max((lv_t - lo) / (hi - lo), 0.0), 1.0) if hi > lo else 1.0
            lv = lo + u[2 * k] * (hi - lo)
            br[k] = p[2, 0] * p[3, 1] - p[2, 1] * p[3, 0] >= 0.0
        dist[2 * k] = lv
        ok, _ = place_section(params, i, p, r0, lv, br[k])
        if not ok:
            return False
    return True
