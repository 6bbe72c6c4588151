"""Forward kinematics: link transforms (Eq. 1-2) and their product (Eq. 3), batched."""

from __future__ import annotations

import numpy as np

from ._validate import finite_array, trailing_shape
from .chain import Chain
from .rotations import gsj_rotation

__all__ = ["link_transform", "forward", "joint_centres", "check_angles"]


def check_angles(chain: Chain, beta, gamma) -> tuple[np.ndarray, np.ndarray]:
    """Validate joint-angle arrays and broadcast them together.

    Parameters
    ----------
    chain : Chain
        The arm.
    beta, gamma : array_like
        (..., n) joint angles, radians.

    Returns
    -------
    beta, gamma : numpy.ndarray
        The two arrays broadcast to one shape.

    Raises
    ------
    ValueError
        Non-numeric, NaN/inf, a last axis other than n, or leading shapes that do not broadcast.
    """
    beta = finite_array("beta", beta)
    gamma = finite_array("gamma", gamma)
    trailing_shape("beta", beta, (chain.n,), "one angle per joint")
    trailing_shape("gamma", gamma, (chain.n,), "one angle per joint")
    try:
        beta, gamma = np.broadcast_arrays(beta, gamma)
    except ValueError:
        raise ValueError(f"beta, gamma: leading shapes {beta.shape[:-1]} and {gamma.shape[:-1]} do not broadcast") from None
    return beta, gamma


def link_transform(beta, gamma, alpha, length) -> np.ndarray:
    """^{i-1}A_i = R_y(beta) R_x(gamma) R_z(alpha) T_z(l), Eq. (1)-(2).

    Parameters
    ----------
    beta, gamma, alpha : array_like
        Joint angles and twist, radians (broadcast together).
    length : array_like
        Link length (broadcast with the angles).

    Returns
    -------
    numpy.ndarray
        (..., 4, 4) homogeneous transforms.
    """
    rot = gsj_rotation(beta, gamma, alpha)
    out = np.zeros(rot.shape[:-2] + (4, 4))
    out[..., :3, :3] = rot
    out[..., :3, 3] = rot[..., :, 2] * np.asarray(length, float)[..., None]
    out[..., 3, 3] = 1.0
    return out


def forward(chain: Chain, beta, gamma) -> np.ndarray:
    """Frames ^0T_i for i = 0..n (Eq. 3, T_0^n = A_1 A_2 ... A_n), batched.

    Parameters
    ----------
    chain : Chain
        The arm.
    beta, gamma : array_like
        (..., n) joint angles in radians (broadcast together).

    Returns
    -------
    numpy.ndarray
        (..., n+1, 4, 4): frame 0 is the base (identity); the origin of frame i is the joint centre O_i
        (at UJ i+1), frame n is the tool.
    """
    beta, gamma = check_angles(chain, beta, gamma)
    local = gsj_rotation(beta, gamma, chain.twists)            # (..., n, 3, 3)
    lead = beta.shape[:-1]
    frames = np.zeros(lead + (chain.n + 1, 4, 4))
    frames[..., :, 3, 3] = 1.0
    rot = np.broadcast_to(np.eye(3), lead + (3, 3))
    pos = np.zeros(lead + (3,))
    frames[..., 0, :3, :3] = rot
    for i in range(chain.n):
        rot = rot @ local[..., i, :, :]
        pos = pos + chain.lengths[i] * rot[..., :, 2]
        frames[..., i + 1, :3, :3] = rot
        frames[..., i + 1, :3, 3] = pos
    return frames


def joint_centres(chain: Chain, beta, gamma) -> np.ndarray:
    """Joint centres O_0 .. O_n (O_n the tool point): the positions of :func:`forward`.

    Parameters
    ----------
    chain : Chain
        The arm.
    beta, gamma : array_like
        (..., n) joint angles in radians.

    Returns
    -------
    numpy.ndarray
        (..., n+1, 3).
    """
    return forward(chain, beta, gamma)[..., :3, 3]
