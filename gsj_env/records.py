"""The records Problem returns and reads: :class:`Tip` (the target as the hot path reads it),
:class:`Placement` / :class:`Placements` (placed joints) and :class:`Evaluation` (the verdict on a
complete configuration), with the tolerances of that verdict."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = ["Tip", "Placement", "Placements", "Evaluation", "POSITION_TOL", "APPROACH_TOL", "LIMIT_TOL"]

#: target met: position error <= POSITION_TOL * max(1, reach), approach error <= APPROACH_TOL
POSITION_TOL = 1e-6
APPROACH_TOL = 1e-6
#: joint-box tolerance (rad) of within_limits (as gsj_core.Chain.within_limits)
LIMIT_TOL = 1e-9


class Tip(NamedTuple):
    """The target as the hot path reads it: ``Problem.tip``, made by :meth:`Problem.tip_for`.

    A NamedTuple (field access as fast as a tuple's) of Python floats, so that environments and planners
    read the target without numpy. Only ``memo`` is mutable.

    Attributes
    ----------
    pose : numpy.ndarray
        (4, 4) the validated target (base frame).
    p_n : tuple of float
        The tip position O_n (the pose's translation).
    a_n : tuple of float
        The approach vector (the pose's z axis).
    n_n : tuple of float
        The normal vector (the pose's x axis; fixes the roll, which the closed form does not control).
    o_n1 : tuple of float
        O_{n-1} = p_n - l_n a_n (Eq. 4): link n is fixed by the target.
    memo : dict
        Values computed once per target: ``"tip_clearance"`` (:attr:`Problem.tip_clearance`) and what an
        environment caches there (its own keys); emptied by :meth:`Problem.reset_target_cache`.
    """

    pose: np.ndarray
    p_n: tuple
    a_n: tuple
    n_n: tuple
    o_n1: tuple
    memo: dict


@dataclass(frozen=True)
class Placement:
    """One placed joint (``Problem.place``).

    ok : False only for a dead end (no admissible placement; then joint is NaN) or, for
        ``place_distances``, distances whose spheres miss.
    joint : (3,) O_section. l_v, l_O : the distances it realises (l_O = l_1 for section 1).
    branch : gsj_core's branch label. bend : bend angle at O_{section+1} (rad).
    admissible : inside the admissible intervals (always True for ``place``).
    clipped : the action had components outside [-1, 1] (they were clipped).
    reason : why not ok ('' otherwise).
    """

    section: int
    ok: bool
    joint: np.ndarray
    l_v: float
    l_O: float
    branch: bool
    bend: float
    admissible: bool = True
    clipped: bool = False
    reason: str = ""


@dataclass(frozen=True)
class Placements:
    """K placements of one section (``place_many`` / batched ``place_distances``): the fields of
    :class:`Placement` as arrays of length K (joints (K, 3))."""

    section: int
    ok: np.ndarray
    joints: np.ndarray
    l_v: np.ndarray
    l_O: np.ndarray
    branch: np.ndarray
    bend: np.ndarray
    admissible: np.ndarray
    clipped: np.ndarray

    def __len__(self):
        return len(self.ok)

    def __getitem__(self, k) -> Placement:
        return Placement(self.section, bool(self.ok[k]), self.joints[k], float(self.l_v[k]), float(self.l_O[k]),
                         bool(self.branch[k]), float(self.bend[k]), bool(self.admissible[k]), bool(self.clipped[k]))


@dataclass(frozen=True)
class Evaluation:
    """Verdict on a complete configuration (``Problem.evaluate`` / ``evaluate_rows`` /
    ``evaluate_distances``).

    Attributes
    ----------
    success : bool
        target_met and collision_free and within_limits (the roll is not required: the closed form does
        not control it; see roll_error).
    complete : bool
        A configuration exists (False: ``evaluate_distances`` with distances whose spheres miss; every
        other field is then NaN / False).
    target_met : bool
        position_error <= POSITION_TOL max(1, reach) and approach_error <= APPROACH_TOL.
    collision_free : bool
        Every link clearance > COLLISION_TOL (gsj_env.sim).
    within_limits : bool
        Every beta, gamma inside the joint box (up to LIMIT_TOL).
    beta, gamma : numpy.ndarray
        (n,) rad (Eq. 17-19, 6).
    distances : numpy.ndarray
        (2n-5,) the paper's order.
    branches : numpy.ndarray
        (n-2,) bool.
    joints : numpy.ndarray
        (n+1, 3).
    clearance : numpy.ndarray
        (n,) per link (capped at the margin).
    min_clearance : float
        Min of ``clearance``.
    roll_error : float
        Signed angle about the tool axis from the reached n_n to the target's (rad).
    position_error, approach_error : float
        Of the forward kinematics of the angles.
    limit_excess : float
        Largest excess over the box (rad), 0 when within.
    """

    success: bool
    complete: bool
    target_met: bool
    collision_free: bool
    within_limits: bool
    beta: np.ndarray
    gamma: np.ndarray
    distances: np.ndarray
    branches: np.ndarray
    joints: np.ndarray
    clearance: np.ndarray
    min_clearance: float
    roll_error: float
    position_error: float
    approach_error: float
    limit_excess: float
