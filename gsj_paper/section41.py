"""Section 4.1: the paper's pose solved for its distances in every branch combination, with the joint box
and the link clearances (:func:`section41_check`, :class:`Section41Result`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gsj_core import Chain, Solution, forward, solve

from .common import branch_combinations, branch_name
from .eq8 import paper_labels
from .space import Cylinder, link_axis_clearances

__all__ = ["Section41Result", "section41_check"]


@dataclass(frozen=True)
class Section41Result:
    """One pose, one distance vector, every branch combination (K of them, gsj_core order).

    Attributes
    ----------
    branches : (K, n-2) bool array
        The combinations (:func:`gsj_paper.common.branch_combinations`).
    names : list of str
        Their names, e.g. ``'+-+'``.
    solution : gsj_core.Solution
        The solution (K,).
    paper_names : list of str
        The same combinations named by the sign of Eq. (9) as printed
        (:func:`gsj_paper.eq8.paper_labels`).
    max_angle : (K,) float array
        Largest |beta|, |gamma| (rad).
    clearance : (K, n) float array
        Clearance of each link (Eq. 13).
    min_clearance : (K,) float array
        The smallest of them.
    position_error, approach_error : (K,) float arrays
        Forward kinematics of the solved angles against the reference pose (NaN where infeasible).
    """

    branches: np.ndarray
    names: list
    solution: Solution
    paper_names: list
    max_angle: np.ndarray
    clearance: np.ndarray
    min_clearance: np.ndarray
    position_error: np.ndarray
    approach_error: np.ndarray

    def rows(self, min_clear: float) -> list[dict]:
        """One JSON-ready row per branch combination.

        Parameters
        ----------
        min_clear : float
            The clearance a configuration must exceed to count as collision-free.

        Returns
        -------
        list of dict
            branch, paper_signs, feasible, within_limits, max_angle_deg, roll_error_deg, min_clearance,
            collision_free, position_error, approach_error, beta_deg, gamma_deg.
        """
        s = self.solution
        out = []
        for k, name in enumerate(self.names):
            out.append({
                "branch": name, "paper_signs": self.paper_names[k], "feasible": bool(s.feasible[k]),
                "within_limits": bool(s.within_limits[k]),
                "max_angle_deg": float(np.degrees(self.max_angle[k])),
                "roll_error_deg": float(np.degrees(s.roll_error[k])),
                "min_clearance": float(self.min_clearance[k]),
                "collision_free": bool(self.min_clearance[k] > min_clear),
                "position_error": float(self.position_error[k]), "approach_error": float(self.approach_error[k]),
                "beta_deg": np.degrees(s.beta[k]).round(4).tolist(),
                "gamma_deg": np.degrees(s.gamma[k]).round(4).tolist(),
            })
        return out


def section41_check(chain: Chain, tip_pose, distances, space: Cylinder, reference=None) -> Section41Result:
    """The test of Section 4.1: solve ``tip_pose`` for ``distances`` in every branch combination (Eq. 4,
    7-9, 17-19, 6), with the joint box and the link clearances (Eq. 12-16).

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    tip_pose : (4, 4) array_like
        The target ^0T_n.
    distances : (2n-5,) array_like
        The distances, paper order.
    space : Cylinder
        The narrow space.
    reference : (4, 4) array_like, optional
        The pose the errors are measured against (default ``tip_pose``; e.g. the pose as printed, to
        4 decimals).

    Returns
    -------
    Section41Result
    """
    br = branch_combinations(chain)
    s = solve(chain, tip_pose, distances, br)
    max_angle = np.maximum(np.abs(s.beta), np.abs(s.gamma)).max(axis=-1)
    clear = link_axis_clearances(space, s.joints)
    ref = np.asarray(tip_pose if reference is None else reference, float)
    with np.errstate(invalid="ignore"):
        fk = forward(chain, np.nan_to_num(s.beta), np.nan_to_num(s.gamma))[:, -1]
    pos = np.where(s.feasible, np.linalg.norm(fk[:, :3, 3] - ref[:3, 3], axis=-1), np.nan)
    app = np.where(s.feasible, np.linalg.norm(fk[:, :3, 2] - ref[:3, 2], axis=-1), np.nan)
    labels = paper_labels(s.joints)
    return Section41Result(br, [branch_name(b) for b in br], s, [branch_name(b) for b in labels], max_angle,
                           clear, clear.min(axis=-1), pos, app)
