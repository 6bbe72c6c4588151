"""Small vector helpers over (..., 3) arrays (written out: faster than np.cross/einsum on many small rows)."""

from __future__ import annotations

import numpy as np


def dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def cross(a, b):
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def norm(a):
    return np.sqrt(dot(a, a))


def any_perpendicular(u):
    """A unit vector perpendicular to each (unit) row of u, chosen deterministically."""
    pick_x = np.abs(u[..., 0]) < 0.9
    helper = np.where(pick_x[..., None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    v = cross(u, helper)
    return v / norm(v)[..., None]
