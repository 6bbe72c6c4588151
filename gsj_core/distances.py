"""The free distances of the closed form, their order, their bounds (Eq. 11) and admissible intervals.

Order (as the paper lists them, Section 3.3.1 and Section 4): for sections i = n-2 down to 2 the pair
``l_{v,i+1}, l_{O,i}``, then ``l_{v,2}``; ``l_{O,1} = l_1`` is fixed. That is ``2n - 5`` values, for
n = 5: ``l_v4, l_O3, l_v3, l_O2, l_v2``. Branches: one per section, in the same order (i = n-2 .. 1).

* ``l_{v,i+1} = |O_{i+2} - O_i|`` spans links i+1 and i+2:
  ``l_v^2 = l_{i+1}^2 + l_{i+2}^2 + 2 l_{i+1} l_{i+2} cos(theta)``, theta the bend at UJ i+2, so the
  Eq. (11) lower bound is exactly the bend-cone limit (1.9086 for the paper's arm, not the printed
  0.6282; MATH.md).
* ``l_{O,i} = |O_i - O_0|`` depends on joints 2..i only; its lower bound is the minimum over the joint
  box (2.6430 for l_O,3 of the paper's arm), upper bound the sum of the first i lengths.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array, trailing_shape
from ._vec import cross, dot, norm
from .chain import Chain
from .rotations import gsj_rotation
from .spheres import SphereCircle, circle_distance_range, sphere_circle

__all__ = [
    "distance_index",
    "distance_names",
    "distances_from_joints",
    "check_joints",
    "DistanceBounds",
    "distance_bounds",
    "lv_bounds",
    "lO_bounds",
    "placing_circle",
    "lO_interval",
    "lv2_interval",
]


def distance_index(chain: Chain, section: int) -> tuple[int, int | None]:
    """Indices of (l_{v,i+1}, l_{O,i}) of section i in the distances vector.

    Parameters
    ----------
    chain : Chain
        The arm.
    section : int
        i, 1 <= i <= n-2.

    Returns
    -------
    tuple of (int, int or None)
        The l_v index and the l_O index (None for i = 1, where l_O,1 = l_1 is fixed).
    """
    if not (1 <= section <= chain.n - 2):
        raise ValueError(f"section: expected an integer in [1, {chain.n - 2}], got {section!r}")
    k = chain.n - 2 - section
    if section == 1:
        return 2 * k, None
    return 2 * k, 2 * k + 1


def distance_names(chain: Chain) -> list[str]:
    """Names in the order of the distances vector.

    Parameters
    ----------
    chain : Chain
        The arm.

    Returns
    -------
    list of str
        For n = 5: ['l_v4', 'l_O3', 'l_v3', 'l_O2', 'l_v2'].
    """
    names = []
    for i in range(chain.n - 2, 0, -1):
        names.append(f"l_v{i + 1}")
        if i > 1:
            names.append(f"l_O{i}")
    return names


def check_joints(chain: Chain, joints, name: str = "joints", tol: float = 1e-6) -> np.ndarray:
    """Validate joint centres: finite, O_0 at the origin, consecutive centres the chain's link lengths apart.

    Parameters
    ----------
    chain : Chain
        The arm.
    joints : array_like
        (..., n+1, 3) joint centres O_0 .. O_n.
    name : str, optional
        The argument's name in error messages.
    tol : float, optional
        Tolerance, relative to max(1, reach).

    Returns
    -------
    numpy.ndarray
        The centres as a float array.

    Raises
    ------
    ValueError
        Naming ``name``.
    """
    arr = finite_array(name, joints)
    trailing_shape(name, arr, (chain.n + 1, 3), "joint centres O_0..O_n")
    scale = max(1.0, chain.reach)
    if arr.size and np.abs(arr[..., 0, :]).max() > tol * scale:
        raise ValueError(f"{name}: expected O_0 (row 0) at the base origin [0, 0, 0]")
    seg = norm(np.diff(arr, axis=-2))
    if arr.size:
        err = np.abs(seg - chain.lengths).max()
        if err > tol * scale:
            raise ValueError(f"{name}: consecutive joint centres must be the chain's link lengths apart "
                             f"(worst mismatch {err:.3g})")
    return arr


def distances_from_joints(chain: Chain, joints) -> tuple[np.ndarray, np.ndarray]:
    """The inverse map of :func:`gsj_core.solve`: joint centres -> (distances, branches).

    Parameters
    ----------
    chain : Chain
        The arm.
    joints : array_like
        (..., n+1, 3) joint centres, O_0 = 0.

    Returns
    -------
    distances : numpy.ndarray
        (..., 2n-5) in the paper's order (module doc).
    branches : numpy.ndarray
        (..., n-2) bool, True where O_i lies on the positive side of the plane (O_0, O_{i+1}, O_{i+2}):
        ``O_i . (O_{i+1} x O_{i+2}) >= 0`` (the convention of gsj_core.spheres).
    """
    p = check_joints(chain, joints)
    n = chain.n
    dist = np.empty(p.shape[:-2] + (2 * n - 5,))
    branch = np.empty(p.shape[:-2] + (n - 2,), dtype=bool)
    for i in range(n - 2, 0, -1):
        iv, io = distance_index(chain, i)
        dist[..., iv] = norm(p[..., i + 2, :] - p[..., i, :])
        if io is not None:
            dist[..., io] = norm(p[..., i, :])
        branch[..., n - 2 - i] = dot(p[..., i, :], cross(p[..., i + 1, :], p[..., i + 2, :])) >= 0
    return dist, branch


# ----------------------------------------------------------------------------------------- bounds
def lv_bounds(chain: Chain, section: int) -> tuple[float, float]:
    """Eq. (11) for l_{v,i+1}: [sqrt(l1^2 + l2^2 + 2 l1 l2 cos(theta_max)), l1 + l2].

    l1 = l_{i+1}, l2 = l_{i+2}, theta_max the largest bend of UJ i+2 inside the box.

    Parameters
    ----------
    chain : Chain
        The arm.
    section : int
        i, 1 <= i <= n-2.

    Returns
    -------
    tuple of float
        (lower, upper).
    """
    distance_index(chain, section)
    l1, l2 = chain.lengths[section], chain.lengths[section + 1]
    theta = chain.max_bend[section + 1]
    return float(np.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * np.cos(theta))), float(l1 + l2)


def _prefix_norm(chain: Chain, i: int, beta, gamma):
    """|O_i| for joint angles of joints 2..i (arrays (..., i-1)); joint 1 does not change it."""
    rot = np.broadcast_to(np.eye(3), beta.shape[:-1] + (3, 3))
    pos = np.zeros(beta.shape[:-1] + (3,))
    pos = pos + chain.lengths[0] * rot[..., :, 2]
    for k in range(1, i):
        rot = rot @ gsj_rotation(beta[..., k - 1], gamma[..., k - 1], chain.twists[k])
        pos = pos + chain.lengths[k] * rot[..., :, 2]
    return norm(pos)


def _min_prefix_norm(chain: Chain, i: int, samples: int = 4096, iters: int = 60) -> float:
    """min |O_i| over the joint box of joints 2..i: corners + seeded samples, then projected gradient
    descent from the best starts (deterministic: fixed seed)."""
    if i == 1:
        return float(chain.lengths[0])
    m = i - 1
    lo = np.concatenate([chain.beta_lo[1:i], chain.gamma_lo[1:i]])
    hi = np.concatenate([chain.beta_hi[1:i], chain.gamma_hi[1:i]])
    rng = np.random.default_rng(12345)
    cands = [lo + (hi - lo) * rng.random((samples, 2 * m))]
    if 2 * m <= 14:
        bits = (np.arange(2 ** (2 * m))[:, None] >> np.arange(2 * m)) & 1
        cands.append(np.where(bits == 1, hi, lo))
    x = np.concatenate(cands)
    f = _prefix_norm(chain, i, x[:, :m], x[:, m:])
    x = x[np.argsort(f)[:32]]
    step = 0.05 * (hi - lo)
    eye = np.eye(2 * m)
    h = 1e-6
    for _ in range(iters):
        f0 = _prefix_norm(chain, i, x[:, :m], x[:, m:])
        xp = x[:, None, :] + h * eye
        grad = (_prefix_norm(chain, i, xp[..., :m], xp[..., m:]) - f0[:, None]) / h
        trial = np.clip(x - step * np.sign(grad), lo, hi)
        ft = _prefix_norm(chain, i, trial[:, :m], trial[:, m:])
        better = ft < f0
        x = np.where(better[:, None], trial, x)
        step = step * np.where(np.any(better), 0.8, 0.5)
    return float(_prefix_norm(chain, i, x[:, :m], x[:, m:]).min())


def lO_bounds(chain: Chain, section: int) -> tuple[float, float]:
    """Eq. (11) for l_{O,i}: the minimum of |O_i| over the joint box (exact for i = 2, numerical and
    deterministic beyond) and the sum of the first i lengths.

    Parameters
    ----------
    chain : Chain
        The arm.
    section : int
        i, 1 <= i <= n-2 (for i = 1 both bounds are l_1: l_O,1 is fixed).

    Returns
    -------
    tuple of float
        (lower, upper).
    """
    distance_index(chain, section)
    if section == 1:
        return float(chain.lengths[0]), float(chain.lengths[0])
    if section == 2:   # |O_2| = |l1 z1 + l2 z2| depends on the bend at UJ 2 only: exact
        lo = np.sqrt(chain.lengths[0] ** 2 + chain.lengths[1] ** 2
                     + 2 * chain.lengths[0] * chain.lengths[1] * np.cos(chain.max_bend[1]))
        return float(lo), float(chain.lengths[:2].sum())
    return _min_prefix_norm(chain, section), float(chain.lengths[:section].sum())


@dataclass(frozen=True)
class DistanceBounds:
    """Eq. (11) per distance (paper order) and per section.

    Attributes
    ----------
    lower, upper : numpy.ndarray
        (2n-5,) bounds of the distances vector.
    names : tuple of str
        Distance names in order.
    lv_min, lv_max : dict
        Section -> l_v bound.
    lO_min, lO_max : dict
        Section -> l_O bound (sections >= 2).
    """

    lower: np.ndarray
    upper: np.ndarray
    names: tuple
    lv_min: dict
    lv_max: dict
    lO_min: dict
    lO_max: dict

    def as_dict(self) -> dict:
        """The bounds by name.

        Returns
        -------
        dict
            name -> (lower, upper) as floats.
        """
        return {k: (float(a), float(b)) for k, a, b in zip(self.names, self.lower, self.upper)}


def distance_bounds(chain: Chain) -> DistanceBounds:
    """Eq. (11) computed from the joint limits (MATH.md).

    For the paper's arm l_v >= 1.9086 (the printed 0.6282 is wrong), l_O,2 >= 1.9086, l_O,3 >= 2.6430.
    The l_O lower bounds of sections >= 3 are minima over the joint box found numerically
    (deterministic).

    Parameters
    ----------
    chain : Chain
        The arm.

    Returns
    -------
    DistanceBounds
    """
    lower = np.empty(chain.n_distances)
    upper = np.empty(chain.n_distances)
    lv_min, lv_max, lO_min, lO_max = {}, {}, {}, {}
    for i in range(chain.n - 2, 0, -1):
        iv, io = distance_index(chain, i)
        lv_min[i], lv_max[i] = lv_bounds(chain, i)
        lower[iv], upper[iv] = lv_min[i], lv_max[i]
        if io is not None:
            lO_min[i], lO_max[i] = lO_bounds(chain, i)
            lower[io], upper[io] = lO_min[i], lO_max[i]
    return DistanceBounds(lower, upper, tuple(distance_names(chain)), lv_min, lv_max, lO_min, lO_max)


# ------------------------------------------------------------------------- admissible intervals
def placing_circle(chain: Chain, section: int, p_next, p_next2, l_v) -> SphereCircle:
    """The circle on which O_i lies for a chosen l_{v,i+1}: spheres (O_{i+1}, l_{i+1}) and (O_{i+2}, l_v)
    (MATH.md, "an equivalent view"). For section 1 use the circle (O_0, l_1), (O_2, l_2) instead
    (see :func:`lv2_interval`).

    Parameters
    ----------
    chain : Chain
        The arm.
    section : int
        i, 1 <= i <= n-2.
    p_next, p_next2 : array_like
        (..., 3) O_{i+1} and O_{i+2}.
    l_v : array_like
        (...) l_{v,i+1}.

    Returns
    -------
    SphereCircle
    """
    distance_index(chain, section)
    return sphere_circle(p_next, chain.lengths[section], p_next2, l_v)


def lO_interval(chain: Chain, section: int, p_next, p_next2, l_v, bounds: DistanceBounds | None = None):
    """Admissible l_{O,i} for section i >= 2 given O_{i+1}, O_{i+2} and l_v (Eq. 10-11).

    The range of distances from O_0 to the placing circle, intersected with the Eq. (11) interval of
    l_{O,i}. Any l_O inside (lo <= hi) gives Delta >= 0 in Eq. (9): the spheres cannot miss.

    Parameters
    ----------
    chain : Chain
        The arm.
    section : int
        i, 2 <= i <= n-2.
    p_next, p_next2 : array_like
        (..., 3) O_{i+1} and O_{i+2}.
    l_v : array_like
        (...) l_{v,i+1}.
    bounds : DistanceBounds, optional
        Precomputed :func:`distance_bounds` (computed when None).

    Returns
    -------
    lo, hi : numpy.ndarray
        (...) the interval.
    nonempty : numpy.ndarray
        (...) bool: the circle exists and lo <= hi.
    """
    if section < 2:
        raise ValueError("section: l_O is fixed (= l_1) for section 1; use lv2_interval")
    circle = placing_circle(chain, section, p_next, p_next2, l_v)
    dmin, dmax = circle_distance_range(circle, np.zeros(3))
    b = bounds if bounds is not None else None
    omin, omax = (b.lO_min[section], b.lO_max[section]) if b is not None else lO_bounds(chain, section)
    lo = np.maximum(dmin, omin)
    hi = np.minimum(dmax, omax)
    ok = circle.exists & (lo <= hi)
    return lo, hi, ok


def lv2_interval(chain: Chain, p2, p3, bounds: DistanceBounds | None = None):
    """Admissible l_{v,2} for section 1 given O_2, O_3.

    O_1 lies on the circle of the spheres (O_0, l_1), (O_2, l_2); l_{v,2} = |O_3 - O_1| ranges over the
    distances from O_3 to that circle, intersected with the Eq. (11) (bend-cone) interval.

    Parameters
    ----------
    chain : Chain
        The arm.
    p2, p3 : array_like
        (..., 3) O_2 and O_3.
    bounds : DistanceBounds, optional
        Precomputed :func:`distance_bounds` (computed when None).

    Returns
    -------
    lo, hi : numpy.ndarray
        (...) the interval.
    nonempty : numpy.ndarray
        (...) bool.
    """
    circle = sphere_circle(np.zeros(3), chain.lengths[0], p2, chain.lengths[1])
    dmin, dmax = circle_distance_range(circle, p3)
    vmin, vmax = (bounds.lv_min[1], bounds.lv_max[1]) if bounds is not None else lv_bounds(chain, 1)
    lo = np.maximum(dmin, vmin)
    hi = np.minimum(dmax, vmax)
    ok = circle.exists & (lo <= hi)
    return lo, hi, ok
