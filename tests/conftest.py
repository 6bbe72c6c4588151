"""Shared test set-up: a headless matplotlib, under CI derandomized hypothesis (same examples every run), and
the conditioning-aware round-trip tolerance of the closed form (fixture ``roundtrip_tol``, for every test
directory: written without gsj_core, as the references of tests/core/conftest.py)."""

import os

import numpy as np
import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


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
def roundtrip_tol():
    """The conditioning-aware round-trip tolerance (:func:`roundtrip_tol_impl`)."""
    return roundtrip_tol_impl


@pytest.fixture
def ctrl_c():
    """SIGINT raises KeyboardInterrupt in this test (Python's own handler), whatever this process started
    with: a runner that starts the suite as a background job of a shell script hands it SIGINT ignored."""
    import signal

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)
