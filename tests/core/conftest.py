"""Independent reference computations for the gsj_core tests (written without gsj_core's kernels).

The helpers are plain functions; the tests get them through the session-scoped fixtures at the end
(``forward_reference``; ``roundtrip_tol`` is in tests/conftest.py, for every test directory), since conftest
modules are not importable under ``--import-mode=importlib``.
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


@pytest.fixture(scope="session")
def forward_reference():
    """Eq. (1) and (3) by plain 4x4 products (:func:`forward_reference_impl`)."""
    return forward_reference_impl
