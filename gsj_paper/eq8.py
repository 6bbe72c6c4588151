"""Eq. (8)-(9) as printed, checked: the denominator D of Eq. (8)/(10), the paper's "+"/"-" label of
each joint, the printed formula's error, and where D changes sign along a followed path.

D_i = p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x} = -(O_{i+1} x O_{i+2})_z is zero whenever O_0, O_{i+1},
O_{i+2} lie in one vertical plane, whatever the links do; there Eq. (8) is undefined and the paper's
label of a configuration swaps (MATH.md).
"""

from __future__ import annotations

import numpy as np

from gsj_core import Chain, solve, sphere_intersection_paper

from .common import branch_combinations, branch_name

__all__ = ["eq8_denominator", "paper_labels", "paper_formula_error", "denominator_crossings"]


def eq8_denominator(joints, relative: bool = True) -> np.ndarray:
    """D_i = p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x} of Eq. (8)-(10) per section.

    Parameters
    ----------
    joints : (..., n+1, 3) array_like
        Joint centres O_0 .. O_n.
    relative : bool, optional
        Divide D_i by |p_{i+1}| |p_{i+2}|.

    Returns
    -------
    (..., n-2) float array
        D_i, sections i = n-2 .. 1.
    """
    j = np.asarray(joints, float)
    n = j.shape[-2] - 1
    out = []
    for i in range(n - 2, 0, -1):
        p1, p2 = j[..., i + 1, :], j[..., i + 2, :]
        d = p2[..., 0] * p1[..., 1] - p2[..., 1] * p1[..., 0]
        if relative:
            d = d / (np.linalg.norm(p1, axis=-1) * np.linalg.norm(p2, axis=-1))
        out.append(d)
    return np.stack(out, axis=-1)


def paper_labels(joints) -> np.ndarray:
    """The sign of Eq. (9) that gives each O_i: True for "+", p_z = (-b + sqrt(Delta)) / 2a, the root
    with the larger z (a > 0).

    The mirror root is O_i reflected through the plane (O_0, O_{i+1}, O_{i+2}) with normal
    m = O_{i+1} x O_{i+2}, so "+" is (O_i . m) m_z >= 0: the paper's label is gsj_core's branch
    (O_i . m >= 0) flipped where m_z = -D_i < 0, i.e. it swaps wherever the denominator of Eq. (8)
    changes sign.

    Parameters
    ----------
    joints : (..., n+1, 3) array_like
        Joint centres O_0 .. O_n.

    Returns
    -------
    (..., n-2) bool array
        The paper's label, sections i = n-2 .. 1.
    """
    j = np.asarray(joints, float)
    n = j.shape[-2] - 1
    out = []
    for i in range(n - 2, 0, -1):
        m = np.cross(j[..., i + 1, :], j[..., i + 2, :])
        side = np.sum(j[..., i, :] * m, axis=-1)
        out.append(side * m[..., 2] >= 0)
    return np.stack(out, axis=-1)


def paper_formula_error(chain: Chain, joints) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (8)-(9) as printed (``gsj_core.sphere_intersection_paper``) against the joints it should give.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    joints : (..., n+1, 3) array_like
        Joint centres O_0 .. O_n of solved configurations.

    Returns
    -------
    error : (..., n-2) float array
        Per section i = n-2 .. 1, the distance from O_i to the nearer of the paper's two roots (NaN
        where the formula is undefined, D = 0).
    defined : (..., n-2) bool array
        The printed formula is defined.
    """
    j = np.asarray(joints, float)
    n = chain.n
    err, defined = [], []
    for i in range(n - 2, 0, -1):
        p_i, p1, p2 = j[..., i, :], j[..., i + 1, :], j[..., i + 2, :]
        lv = np.linalg.norm(p2 - p_i, axis=-1)
        lo = np.linalg.norm(p_i, axis=-1)
        plus, minus, exists, dfn = sphere_intersection_paper(p1, chain.lengths[i], p2, lv, lo)
        e = np.minimum(np.linalg.norm(plus - p_i, axis=-1), np.linalg.norm(minus - p_i, axis=-1))
        err.append(np.where(dfn, e, np.nan))
        defined.append(dfn)
    return np.stack(err, axis=-1), np.stack(defined, axis=-1)


def _path_target(tip: np.ndarray, axis: int | None, s: float) -> np.ndarray:
    """The target at parameter s of a straight path along ``axis`` or (axis None) of the circle."""
    t = tip.copy()
    if axis is None:
        r = np.hypot(tip[0, 3], tip[1, 3])
        th = np.arctan2(tip[1, 3], tip[0, 3]) + np.radians(s)
        t[0, 3], t[1, 3] = r * np.cos(th), r * np.sin(th)
    else:
        t[axis, 3] += s
    return t


def _crossing(chain, tip, axis, distances, bits, c, a, b, da, sg, nm):
    """One sign change of D (section column c) between path parameters a and b, refined by bisection, and
    Eq. (8)-(9) as printed evaluated there."""
    for _ in range(60):                                      # bisection on the path parameter
        mid = 0.5 * (a + b)
        sm = solve(chain, _path_target(tip, axis, mid), distances, bits)
        dm = eq8_denominator(sm.joints[None])[0, c]
        if not np.isfinite(dm):
            break
        if np.sign(dm) == np.sign(da):
            a, da = mid, dm
        else:
            b = mid
    sm = solve(chain, _path_target(tip, axis, 0.5 * (a + b)), distances, bits)
    jm = sm.joints
    err, dfn = paper_formula_error(chain, jm[None])
    i = chain.n - 2 - c
    u1 = jm[i + 1] - jm[i]
    u2 = jm[i + 2] - jm[i + 1]
    bend = np.degrees(np.arccos(np.clip(u1 @ u2 / (np.linalg.norm(u1) * np.linalg.norm(u2)), -1, 1)))
    return {"direction": sg, "start": nm, "section": i, "s": float(0.5 * (a + b)),
            "relative_D": float(eq8_denominator(jm[None])[0, c]),
            "paper_formula_defined": bool(dfn[0, c]),
            "paper_formula_error": None if not dfn[0, c] else float(err[0, c]),
            "bend_deg": float(bend), "within_limits": bool(sm.within_limits)}


def denominator_crossings(chain: Chain, path, tip_pose, axis: int | None) -> list[dict]:
    """Where the Eq. (8) denominator of a followed configuration changes sign while it is inside the joint
    box; each crossing refined by bisection of the path parameter, then Eq. (8)-(9) as printed
    evaluated there.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm.
    path : gsj_paper.paths.PathResult
        A followed path (its legs and distances).
    tip_pose : (4, 4) array_like
        The start pose of the path.
    axis : int or None
        0, 1, 2 for the straight paths along x, y, z; None for the circle.

    Returns
    -------
    list of dict
        Per crossing: direction, start, section, s, relative_D, paper_formula_defined,
        paper_formula_error (None where undefined), bend_deg (between links i+1 and i+2), within_limits.
    """
    tip = np.asarray(tip_pose, float)
    br = branch_combinations(chain)
    names = [branch_name(b) for b in br]
    out = []
    for sg, legs in path.legs.items():
        for nm, leg in legs.items():
            if len(leg.s) < 2:
                continue
            d = eq8_denominator(leg.joints)
            for c in range(d.shape[-1]):
                flips = np.flatnonzero((np.sign(d[1:, c]) * np.sign(d[:-1, c]) < 0)
                                       & leg.ok_limits[1:] & leg.ok_limits[:-1])
                for f in flips:
                    k = names.index(leg.names[f + 1])
                    out.append(_crossing(chain, tip, axis, path.distances, br[k], c, leg.s[f], leg.s[f + 1],
                                         d[f, c], sg, nm))
    return out
