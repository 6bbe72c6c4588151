"""Independent reference computations for the gsj_core tests (written without gsj_core's kernels).

The helpers are plain functions; the tests get them through the session-scoped fixtures at the end
(``forward_reference``, ``roundtrip_tol``), since conftest modules are not importable under
``--import-mode=importlib``.
"""

import numpy as np
import pytest


def ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def homogeneous(rot, trans=(0.0, 0.0, 0.0)):
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = trans
    return out


def forward_reference_impl(lengths, twists, beta, gamma):
    """Eq. (1) and (3) by plain 4x4 products of basic transforms, one configuration."""
    frames = [np.eye(4)]
    for l, a, b, g in zip(lengths, twists, beta, gamma):
        A = homogeneous(ry(b)) @ homogeneous(rx(g)) @ homogeneous(rz(a)) @ homogeneous(np.eye(3), (0, 0, l))
        frames.append(frames[-1] @ A)
    return np.array(frames)


def conditioning(joints):
    """min over sections of z*j/s^2: z = distance of O_i from the plane (O_0, O_{i+1}, O_{i+2}), j = distance
    of O_{i+2} from the line O_0-O_{i+1}, s the scale. Round-trip errors grow like eps / conditioning."""
    n = joints.shape[-2] - 1
    cond = np.inf
    for i in range(n - 2, 0, -1):
        u1, u2 = joints[i + 1], joints[i + 2]
        cr = np.cross(u1, u2)
        area = np.linalg.norm(cr)
        if area == 0:
            return 0.0
        z = abs(joints[i] @ cr) / area
        j = area / np.linalg.norm(u1)
        s2 = max(u1 @ u1, u2 @ u2)
        cond = min(cond, z * j / s2)
    return cond


def roundtrip_tol_impl(joints, base=1e-9, worst=1e-4):
    """Tolerance of a round trip: `base` for well-conditioned configurations, growing like eps/conditioning
    near the tangent/collinear cases, and at most `worst` (exactly tangent sections chained one after the
    other: errors grow like the square root of rounding there, MATH.md)."""
    cond = conditioning(joints)
    return min(base + 1e3 * np.finfo(float).eps / max(cond, 1e-300), worst)


@pytest.fixture(scope="session")
def forward_reference():
    """Eq. (1) and (3) by plain 4x4 products (:func:`forward_reference_impl`)."""
    return forward_reference_impl


@pytest.fixture(scope="session")
def roundtrip_tol():
    """The conditioning-aware round-trip tolerance (:func:`roundtrip_tol_impl`)."""
    return roundtrip_tol_impl
