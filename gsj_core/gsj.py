"""Inverse of a single GSJ section (Section 3.2, Eq. 5-6)."""

from __future__ import annotations

import numpy as np

from ._validate import finite_array, trailing_shape

__all__ = ["approach_angles", "gsj_angles"]


def approach_angles(a) -> tuple[np.ndarray, np.ndarray]:
    """beta, gamma from the approach vector ^{i-1}a_i of frame i in frame i-1, Eq. (6).

    beta = atan2(a_x, a_z), gamma = atan2(-a_y, sqrt(a_x^2 + a_z^2)); uses cos(gamma) > 0.

    Parameters
    ----------
    a : array_like
        (..., 3) approach vectors, not necessarily of unit length.

    Returns
    -------
    beta, gamma : numpy.ndarray
        (...) radians.
    """
    a = np.asarray(a, dtype=float)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    return np.arctan2(ax, az), np.arctan2(-ay, np.hypot(ax, az))


def gsj_angles(rotation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """alpha, beta, gamma of one GSJ from ^{i-1}R_i, Eq. (5)-(6).

    alpha = atan2(n_y, s_y) (Eq. 5, with sgn(n_y) pi/2 where s_y = 0, which atan2 gives), and beta,
    gamma from the approach column (Eq. 6).

    Parameters
    ----------
    rotation : array_like
        (..., 3, 3) rotation matrices.

    Returns
    -------
    alpha, beta, gamma : numpy.ndarray
        (...) radians.
    """
    rot = finite_array("rotation", rotation)
    trailing_shape("rotation", rot, (3, 3), "rotation matrices")
    alpha = np.arctan2(rot[..., 1, 0], rot[..., 1, 1])
    beta, gamma = approach_angles(rot[..., :, 2])
    return alpha, beta, gamma
