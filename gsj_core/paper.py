"""The paper's Section 4 test case, as data (Lou et al. 2021, Section 4.1), and the narrow space used for it.

The pose is printed to 4 decimals, so its rotation is orthonormal only to ~6e-5; :func:`tip_pose`
returns it with the rotation projected onto SO(3) (nearest rotation, by SVD) unless ``raw=True``.

The narrow space: "a cylindrical surface with a radius of 0.55" (Section 4.1). The paper does not say
where the cylinder is. Here its axis runs from the base origin O_0 through the target point p_5,
from 0.5 below the base to 0.5 beyond the target (:func:`narrow_space`). With the paper's distances every
within-limits branch keeps the link axes within 0.263 of that axis, so the links (envelope 0.2) clear the
wall by at least 0.087 (checked by ``tests/paper/test_paper_section41.py``; ``docs/paper.md`` discusses the placement and
the paper's Eq. (16), whose printed 2 delta no radius-0.55 cylinder can give these configurations).
"""

from __future__ import annotations

import numpy as np

from .chain import Chain

__all__ = ["N5", "S5", "A5", "P5", "DISTANCES", "FIG9_LV4", "Z_PATH_LV4", "RADIUS", "chain", "tip_pose",
           "narrow_space"]

N5 = np.array([0.7277, 0.6755, 0.1192])
S5 = np.array([-0.6328, 0.5940, 0.4967])
A5 = np.array([0.2647, -0.4369, 0.8597])
P5 = np.array([0.5476, -1.6509, 4.5615])
#: l_v4, l_O3, l_v3, l_O2, l_v2 chosen in Section 4.1 (and used for the x/y paths and the circle)
DISTANCES = np.array([1.9573, 2.9249, 1.9706, 1.9730, 1.9690])
#: Figure 9: l_v4 from 1.9573 to 1.9989 in steps of 0.001, the others held
FIG9_LV4 = np.round(np.arange(1.9573, 1.9989 + 1e-9, 0.001), 4)
#: the z path (Figure 12) uses l_v4 = 1.9633
Z_PATH_LV4 = 1.9633
#: radius of the narrow space of Section 4.1
RADIUS = 0.55


def chain() -> Chain:
    """The paper's arm (the same as ``Chain.paper()``).

    Returns
    -------
    Chain
    """
    return Chain.paper()


def tip_pose(raw: bool = False) -> np.ndarray:
    """The Section 4.1 target ^0T_5.

    Parameters
    ----------
    raw : bool, optional
        False (default): the rotation projected onto SO(3) (nearest rotation, by SVD); True: as printed
        (orthonormal only to ~6e-5).

    Returns
    -------
    numpy.ndarray
        (4, 4).
    """
    rot = np.column_stack([N5, S5, A5])
    if not raw:
        u, _, vt = np.linalg.svd(rot)
        rot = u @ vt
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = P5
    return out


def narrow_space() -> dict:
    """The cylinder of Section 4.1 as placed here (module doc): axis O_0 -> p_5, extended 0.5 at both ends.

    Returns
    -------
    dict
        ``{'start': (3,) array, 'end': (3,) array, 'radius': float}``.
    """
    u = P5 / np.linalg.norm(P5)
    return {"start": -0.5 * u, "end": P5 + 0.5 * u, "radius": RADIUS}
