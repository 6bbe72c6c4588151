"""The closed form with the branches chosen by continuity: along a path, each section's root of Eq. (9) is
the one nearest the previous configuration's joint (MATH.md: the +/- label is not continuous along a
path, the same physical branch can swap sign).

For sections i = n-2 .. 1 (Eq. 4 gives O_{n-1}; Eq. 7): O_i lies at l_{O,i} from O_0, l_{i+1} from O_{i+1}
and l_{v,i+1} from O_{i+2}; of the two mirror roots (gsj_core.spheres) the one nearer the reference
O_i is kept, and the next section is intersected from it. The angles then follow from the joints
(Eq. 17-19, 6: :func:`gsj_core.angles_from_joints`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array, pose_array, trailing_shape
from .chain import Chain
from .distances import distance_index
from .spheres import sphere_intersection

__all__ = ["ContinuousSolution", "solve_continuous"]


@dataclass(frozen=True)
class ContinuousSolution:
    """Result of :func:`solve_continuous` (leading shape ``...`` of the distances).

    Attributes
    ----------
    joints : numpy.ndarray
        (..., n+1, 3) O_0..O_n, NaN rows where not feasible.
    branches : numpy.ndarray
        (..., n-2) bool, gsj_core's label (gsj_core.spheres) of the root kept in each section (i = n-2 .. 1).
    feasible : numpy.ndarray
        (...) bool: every section's spheres meet in a point (not a whole circle).
    """

    joints: np.ndarray
    branches: np.ndarray
    feasible: np.ndarray


def solve_continuous(chain: Chain, tip_pose, distances, reference) -> ContinuousSolution:
    """Eq. (4), (7)-(9) for one target and a batch of distances, each root nearest ``reference``.

    Parameters
    ----------
    chain : Chain
        The arm.
    tip_pose : array_like
        (4, 4) the target ^0T_n (p_n and a_n are used).
    distances : array_like
        (..., 2n-5) in the paper's order (gsj_core.distances), all > 0.
    reference : array_like
        (n+1, 3) the previous configuration's joint centres (rows 1..n-2 are the references).

    Returns
    -------
    ContinuousSolution

    Raises
    ------
    ValueError
        Naming the argument: a bad pose, wrong shapes, NaN/inf, a distance <= 0.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    T = pose_array("tip_pose", tip_pose)
    if T.shape != (4, 4):
        raise ValueError(f"tip_pose: expected one pose of shape (4, 4), got {T.shape}")
    n = chain.n
    d = finite_array("distances", distances)
    trailing_shape("distances", d, (chain.n_distances,))
    if np.any(d <= 0):
        raise ValueError("distances: expected every distance > 0")
    ref = finite_array("reference", reference)
    if ref.shape != (n + 1, 3):
        raise ValueError(f"reference: expected joint centres of shape ({n + 1}, 3), got {ref.shape}")
    lead = d.shape[:-1]
    L = chain.lengths
    a = T[:3, 2] / np.linalg.norm(T[:3, 2])
    J = np.full(lead + (n + 1, 3), np.nan)
    J[..., 0, :] = 0.0
    J[..., n, :] = T[:3, 3]
    J[..., n - 1, :] = T[:3, 3] - L[n - 1] * a                                # Eq. (4)
    br = np.zeros(lead + (n - 2,), bool)
    ok = np.ones(lead, bool)
    for k, i in enumerate(range(n - 2, 0, -1)):
        iv, io = distance_index(chain, i)
        r0 = L[0] if io is None else d[..., io]
        with np.errstate(invalid="ignore"):                # rows already infeasible carry NaN centres
            hit = sphere_intersection(np.zeros(3), r0, J[..., i + 1, :], L[i], J[..., i + 2, :], d[..., iv])  # Eq. 7-9
            good = hit.exists & ~hit.degenerate & ok
            dp = np.linalg.norm(hit.plus - ref[i], axis=-1)
            dm = np.linalg.norm(hit.minus - ref[i], axis=-1)
        plus = dp <= dm
        J[..., i, :] = np.where(good[..., None], hit.select(plus), np.nan)
        br[..., k] = plus & good
        ok = good
    J = np.where(ok[..., None, None], J, np.nan)
    return ContinuousSolution(J, br, ok)
