"""Basic rotations and the rotation of one GSJ, batched over leading axes (Eq. 1-2)."""

from __future__ import annotations

import numpy as np

__all__ = ["rot_x", "rot_y", "rot_z", "gsj_rotation"]


def _stack(rows) -> np.ndarray:
    shape = np.broadcast_shapes(*(np.shape(v) for r in rows for v in r))
    out = np.empty(shape + (3, 3))
    for a, row in enumerate(rows):
        for b, v in enumerate(row):
            out[..., a, b] = v
    return out


def rot_x(angle) -> np.ndarray:
    """R_x(angle).

    Parameters
    ----------
    angle : array_like
        Radians, any shape.

    Returns
    -------
    numpy.ndarray
        (..., 3, 3).
    """
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(c), np.zeros_like(c)
    return _stack([(o, z, z), (z, c, -s), (z, s, c)])


def rot_y(angle) -> np.ndarray:
    """R_y(angle).

    Parameters
    ----------
    angle : array_like
        Radians, any shape.

    Returns
    -------
    numpy.ndarray
        (..., 3, 3).
    """
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(c), np.zeros_like(c)
    return _stack([(c, z, s), (z, o, z), (-s, z, c)])


def rot_z(angle) -> np.ndarray:
    """R_z(angle).

    Parameters
    ----------
    angle : array_like
        Radians, any shape.

    Returns
    -------
    numpy.ndarray
        (..., 3, 3).
    """
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(c), np.zeros_like(c)
    return _stack([(c, -s, z), (s, c, z), (z, z, o)])


def gsj_rotation(beta, gamma, alpha) -> np.ndarray:
    """^{i-1}R_i = R_y(beta) R_x(gamma) R_z(alpha), written out as in Eq. (2).

    Columns are n, s, a of frame i in frame i-1; a = (s_beta c_gamma, -s_gamma, c_beta c_gamma).

    Parameters
    ----------
    beta, gamma, alpha : array_like
        Radians (broadcast together).

    Returns
    -------
    numpy.ndarray
        (..., 3, 3).
    """
    beta, gamma, alpha = np.broadcast_arrays(np.asarray(beta, float), np.asarray(gamma, float),
                                             np.asarray(alpha, float))
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return _stack([
        (ca * cb + sa * sg * sb, -sa * cb + ca * sg * sb, cg * sb),
        (sa * cg, ca * cg, -sg),
        (-ca * sb + sa * sg * cb, sa * sb + ca * sg * cb, cg * cb),
    ])
