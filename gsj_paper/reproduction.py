"""Everything of Section 4 at once, JSON-ready: :func:`reproduce` runs Section 4.1, Figures 8-13, the
Eq. (8) checks and the thinnest cylinders for the paper's arm, pose and distances, and returns a
:class:`Reproduction` (the summary dict and the results behind the pictures)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from gsj_core import Chain, lO_interval
from gsj_core import paper as paper_case

from .common import DEFAULT_STEP, positive
from .enclosing import enclosing_cylinder
from .eq8 import denominator_crossings, eq8_denominator, paper_formula_error
from .eq11 import eq11_check
from .fig08 import Fig8Result, figure8
from .fig09 import FIG9_LAST, Fig9Result, figure9
from .fig10_13 import circle_path, straight_path
from .section41 import Section41Result, section41_check
from .space import Cylinder

__all__ = ["Reproduction", "reproduce"]


@dataclass
class Reproduction:
    """All of Section 4: the JSON summary and the results behind the pictures.

    Attributes
    ----------
    summary : dict
        Every measured number (the body of ``summary.json``; the claims are read from it).
    fig8 : Fig8Result
        Figure 8 with the envelope test d_min > delta.
    fig8_printed : Fig8Result
        Figure 8 with Eq. (16) as printed, d_min > 2 delta.
    section41 : Section41Result
        Section 4.1 for the pose projected onto SO(3), errors against the printed pose.
    fig9 : Fig9Result
        The l_v4 sweep.
    paths : dict
        'x', 'y', 'z', 'circle' -> PathResult.
    """

    summary: dict
    fig8: Fig8Result
    fig8_printed: Fig8Result
    section41: Section41Result
    fig9: Fig9Result
    paths: dict = field(default_factory=dict)


def _tilt_deg(u: np.ndarray, space: Cylinder) -> float:
    return float(np.degrees(np.arccos(np.clip(abs(u @ space.axis), -1, 1))))


def _paths(ch, pose, dist, space, path_step, max_travel, circle_step_deg, prefer):
    """Figures 10-13 and the Eq. (8) denominator crossings along each."""
    paths, crossings = {}, {}
    for axis, nm in enumerate("xyz"):
        d = dist.copy()
        if nm == "z":
            d[0] = paper_case.Z_PATH_LV4
        paths[nm] = straight_path(ch, pose, d, space, axis, path_step, max_travel, prefer=prefer)
        crossings[nm] = denominator_crossings(ch, paths[nm], pose, axis)
    paths["circle"] = circle_path(ch, pose, dist, space, circle_step_deg, 180.0, prefer=prefer)
    crossings["circle"] = denominator_crossings(ch, paths["circle"], pose, None)
    return paths, crossings


def _cylinders(pc: Section41Result, fig9: Fig9Result, pose, space) -> dict:
    """The thinnest cylinders around each Section 4.1 configuration, around all within-limit ones, and
    around the Figure 9 sweep of each branch shown."""
    per_branch = {}
    for k, nm in enumerate(pc.names):
        r, u = enclosing_cylinder(pc.solution.joints[k], guess=pose[:3, 3])
        per_branch[nm] = {"radius": r, "tilt_from_space_axis_deg": _tilt_deg(u, space)}
    pts = pc.solution.joints[pc.solution.within_limits].reshape(-1, 3)
    common_r, common_u = enclosing_cylinder(pts, guess=pose[:3, 3])
    fig9_cyl = {nm: enclosing_cylinder(fig9.joints[fig9.solvable, fig9.names.index(nm)].reshape(-1, 3),
                                       guess=pose[:3, 3])[0] for nm in fig9.whole_sweep}
    return {"per_branch": per_branch, "all_within": {"radius": common_r, "tilt_from_space_axis_deg":
                                                     _tilt_deg(common_u, space)}, "figure9": fig9_cyl}


def _eq8_on_paths(ch: Chain, paths: dict) -> dict:
    """Eq. (8)-(9) as printed at every sample of every followed path."""
    err = []
    for p in paths.values():
        for legs in p.legs.values():
            for leg in legs.values():
                e, dfn = paper_formula_error(ch, leg.joints)
                err.append((np.nanmax(e) if np.isfinite(e).any() else np.nan, int((~dfn).sum()), e.size,
                            leg.solve_error))
    return {"paper_formula_max_error": float(np.nanmax([p[0] for p in err])),
            "undefined_samples": int(sum(p[1] for p in err)), "samples": int(sum(p[2] for p in err)),
            "solve_max_error": float(max(p[3] for p in err))}


def _section41_summary(ch, pc, pc_raw, pose, dist) -> dict:
    within = pc.solution.within_limits
    d8 = eq8_denominator(pc.solution.joints)
    err8, def8 = paper_formula_error(ch, pc.solution.joints)
    lO_lo, lO_hi, _ = lO_interval(ch, ch.n - 2, pose[:3, 3] - pose[:3, 2], pose[:3, 3], dist[0])
    return {
        "projected_pose": pc.rows(ch.link_radius), "printed_pose": pc_raw.rows(ch.link_radius),
        "within_limits": int(within.sum()), "branches": len(pc.names),
        "roll_error_deg_within": [float(np.degrees(abs(v))) for v in pc.solution.roll_error[within]],
        "lO3_interval_at_lv4": [float(lO_lo), float(lO_hi)],
        "eq8_relative_denominator": d8.tolist(), "eq8_paper_formula_error": err8.tolist(),
        "eq8_paper_formula_defined": def8.tolist(),
        "pass_all_tests": int((within & (pc.min_clearance > ch.link_radius)).sum()),
    }


def _eq16_summary(ch, pc, fig8, cyl, space) -> dict:
    within = pc.solution.within_limits
    return {"delta": ch.link_radius, "printed_threshold": 2 * ch.link_radius,
            "min_clearance_within": float(pc.min_clearance[within].min()),
            "max_clearance_within": float(pc.min_clearance[within].max()),
            "last_link_clearance": fig8.last_link_clearance,
            "thinnest_cylinder_per_branch": cyl["per_branch"],
            "thinnest_cylinder_all_within": cyl["all_within"],
            "thinnest_cylinder_figure9": cyl["figure9"],
            "radius": space.radius}


def _figure9_summary(fig9: Fig9Result, pc: Section41Result) -> dict:
    names = fig9.names
    deg = np.degrees
    return {"values": [float(fig9.values[0]), float(fig9.values[-1]), len(fig9.values)],
            "shown": fig9.whole_sweep,
            "paper_sign_choices": {nm: {"within_limits": v["within_limits"], "jumps": v["jumps"],
                                        "picks": sorted({names[i] for i in v["index"] if i >= 0})}
                                   for nm, v in fig9.paper_choice.items()},
            "solvable_values": int(fig9.solvable.sum()),
            "unsolvable_values": [float(v) for v in fig9.values[~fig9.solvable]], "solvability_edges": fig9.edges,
            "paper_signs_at_start": {nm: pc.paper_names[k] for k, nm in enumerate(pc.names)},
            "whole_sweep_within_limits": fig9.whole_sweep,
            "within_limits_count": {nm: int(fig9.within_limits[:, k].sum()) for k, nm in enumerate(names)},
            "collision_free_range": fig9.collision_free_range,
            "min_clearance": {nm: float(np.nanmin(fig9.min_clearance[:, k])) for k, nm in enumerate(names)},
            "max_angle_deg": {nm: float(deg(np.nanmax(np.maximum(np.abs(fig9.beta[:, k]), np.abs(fig9.gamma[:, k])))))
                              for k, nm in enumerate(names)},
            "roll_deg_range": {nm: [float(deg(np.nanmin(fig9.roll_error[:, k]))),
                                    float(deg(np.nanmax(fig9.roll_error[:, k])))] for k, nm in enumerate(names)},
            "tip_error": float(np.nanmax(fig9.pose_error)),
            "last_link_motion": fig9.last_link_motion}


def _arm_and_pose(ch: Chain, raw: np.ndarray, pose: np.ndarray) -> dict:
    return {"arm": {"n": ch.n, "lengths": ch.lengths.tolist(), "twist_deg": np.degrees(ch.twists).tolist(),
                    "limit_deg": float(np.degrees(ch.beta_hi.max())), "delta": ch.link_radius},
            "pose": {"printed": raw.tolist(), "projected": pose.tolist(),
                     "printed_rotation_error": float(np.abs(raw[:3, :3].T @ raw[:3, :3] - np.eye(3)).max()),
                     "printed_a5_norm": float(np.linalg.norm(raw[:3, 2]))}}


def reproduce(step: float = DEFAULT_STEP, path_step: float = 0.001, max_travel: float = 1.0,
              circle_step_deg: float = 0.1, progress: bool = False) -> Reproduction:
    """Recompute Section 4 for the paper's arm, pose, distances and (our placement of) narrow space.

    Section 4.1 in every branch combination, Figure 8 at ``step`` (with d_min > delta and, for
    comparison, d_min > 2 delta as Eq. 16 prints it), Figure 9, the x/y/z paths and the circle
    (Figures 10-13), the thinnest cylinders (Eq. 16), the Eq. (8) checks.

    Parameters
    ----------
    step : float, optional
        The Figure 8 grid step (> 0).
    path_step : float, optional
        The spacing of the straight-line paths (> 0).
    max_travel : float, optional
        How far each straight path is followed each way (> 0).
    circle_step_deg : float, optional
        The spacing of the circle path, deg (> 0).
    progress : bool, optional
        Show Figure 8's progress bar.

    Returns
    -------
    Reproduction
        ``summary['timings_s']`` holds the wall times of the parts (s).
    """
    step = positive("step", step)
    path_step = positive("path_step", path_step)
    max_travel = positive("max_travel", max_travel)
    circle_step_deg = positive("circle_step_deg", circle_step_deg)
    ch = Chain.paper()
    pose, raw = paper_case.tip_pose(), paper_case.tip_pose(raw=True)
    space = Cylinder.paper()
    dist = paper_case.DISTANCES
    timings = {}
    t = time.perf_counter()
    pc = section41_check(ch, pose, dist, space, reference=raw)
    pc_raw = section41_check(ch, raw, dist, space, reference=raw)
    timings["pose"] = time.perf_counter() - t
    fig8 = figure8(ch, pose, space, step, 1.0, progress=progress)
    fig8_printed = figure8(ch, pose, space, step, 2.0, progress=progress)
    timings["figure8"] = fig8.seconds
    timings["figure8_printed_eq16"] = fig8_printed.seconds
    t = time.perf_counter()
    fig9 = figure9(ch, pose, space, np.unique(np.round(np.r_[paper_case.FIG9_LV4, FIG9_LAST], 10)), dist[1:])
    timings["figure9"] = time.perf_counter() - t
    t = time.perf_counter()
    prefer = fig9.whole_sweep[0] if fig9.whole_sweep else None
    paths, crossings = _paths(ch, pose, dist, space, path_step, max_travel, circle_step_deg, prefer)
    timings["paths"] = time.perf_counter() - t
    eq8_paths = _eq8_on_paths(ch, paths)
    t = time.perf_counter()
    cyl = _cylinders(pc, fig9, pose, space)
    timings["cylinders"] = time.perf_counter() - t
    summary = {
        **_arm_and_pose(ch, raw, pose),
        "space": space.as_dict(),
        "distances": dist.tolist(),
        "eq11": eq11_check(ch),
        "section_4_1": _section41_summary(ch, pc, pc_raw, pose, dist),
        "eq8_paths": eq8_paths,
        "eq16": _eq16_summary(ch, pc, fig8, cyl, space),
        "figure8": fig8.summary(),
        "figure8_printed_eq16": fig8_printed.summary(),
        "figure9": _figure9_summary(fig9, pc),
        "paths": {nm: p.summary() for nm, p in paths.items()},
        "eq8_crossings": crossings,
        "timings_s": timings,
    }
    return Reproduction(summary, fig8, fig8_printed, pc, fig9, paths)
