"""Input checks shared by the public functions: every message names the argument and what was expected."""

from __future__ import annotations

import numpy as np

#: tolerance of the orthonormality check of poses (poses printed to 4 decimals pass)
POSE_TOL = 1e-3


def finite_array(name: str, value, dtype=float) -> np.ndarray:
    """``value`` as an array of ``dtype``; ValueError if it is not numeric or holds NaN/inf."""
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a numeric array, got {type(value).__name__} ({exc})") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite values, found NaN or inf")
    return arr


def float_array(name: str, value) -> np.ndarray:
    """``value`` as a float array (no finiteness check); ValueError naming ``name`` if it is not numeric."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a numeric array, got {type(value).__name__} ({exc})") from None


def trailing_shape(name: str, arr: np.ndarray, shape: tuple, what: str = "") -> None:
    """ValueError unless ``arr.shape`` ends with ``shape``."""
    k = len(shape)
    if arr.ndim < k or tuple(arr.shape[arr.ndim - k:]) != tuple(shape):
        extra = f" ({what})" if what else ""
        raise ValueError(f"{name}: expected shape (..., {', '.join(map(str, shape))}){extra}, got {arr.shape}")


def pose_array(name: str, value, tol: float = POSE_TOL) -> np.ndarray:
    """A (..., 4, 4) homogeneous transform: finite, rotation orthonormal (to tol, so that poses printed to
    4 decimals pass) with det +1, last row 0 0 0 1."""
    arr = finite_array(name, value)
    trailing_shape(name, arr, (4, 4), "homogeneous 4x4 transforms")
    flat = arr.reshape(-1, 4, 4)
    for k in range(0, flat.shape[0], 8192):      # chunks keep the temporaries in cache
        err, det = rotation_error(flat[k:k + 8192])
        if np.any(err > tol):
            raise ValueError(f"{name}: expected an orthonormal rotation block (R^T R = I to {tol:g}), "
                             f"worst deviation {float(np.max(err)):.3g}")
        if np.any(det < 0):
            raise ValueError(f"{name}: expected a proper rotation (det +1), found a reflection")
    if np.any(np.abs(arr[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])) > tol):
        raise ValueError(f"{name}: expected the last row of each transform to be [0, 0, 0, 1]")
    return arr


def rotation_error(tf: np.ndarray):
    """Per transform of tf (B, 4, 4): max |R^T R - I| and det(R)."""
    return rotation_error_soa([[tf[:, a, b] for b in range(3)] for a in range(3)])


def rotation_error_soa(rot):
    """max |R^T R - I| and det(R) for a rotation given as rot[row][col] arrays."""
    c = [[rot[a][b] for a in range(3)] for b in range(3)]       # c[col][row]
    def dot(u, v):
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
    mx = np.maximum           # chained, not maximum.reduce over a list (that stacks a copy first)
    err = mx(mx(mx(np.abs(dot(c[0], c[0]) - 1), np.abs(dot(c[1], c[1]) - 1)), mx(np.abs(dot(c[2], c[2]) - 1),
                                                                                np.abs(dot(c[0], c[1])))),
             mx(np.abs(dot(c[0], c[2])), np.abs(dot(c[1], c[2]))))
    n, s, a = c
    det = (n[1] * s[2] - n[2] * s[1]) * a[0] + (n[2] * s[0] - n[0] * s[2]) * a[1] + (n[0] * s[1] - n[1] * s[0]) * a[2]
    return err, det


def bool_array(name: str, value) -> np.ndarray:
    """Booleans (or 0/1 numbers) as a bool array."""
    arr = np.asarray(value)
    if arr.dtype == bool:
        return arr
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected booleans, got dtype {arr.dtype}")
    if not np.all(np.isfinite(arr)) or not np.all((arr == 0) | (arr == 1)):
        raise ValueError(f"{name}: expected booleans (or 0/1), got other values")
    return arr.astype(bool)
