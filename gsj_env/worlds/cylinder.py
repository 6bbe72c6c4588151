"""The paper's Section 4.1 case as a world: its pose in the narrow space of radius 0.55.

The paper only says "a cylindrical surface with a radius of 0.55". The project placed it
(gsj_core.paper.narrow_space): the axis runs from the base O_0 through the target point p_5, extended
0.5 beyond both ends, and both ends are closed. Here the cylinder is a 24-sided prism *inscribed* in it
(its edges on the circle), so the walls are never farther than the true cylinder: the clearances are
conservative by at most 0.55 (1 - cos 7.5 deg) = 0.0047.

The witness: the paper's distances (1.9573, 2.9249, 1.9706, 1.9730, 1.9690) with the branch combination
(of the 6 within the joint box) that has the largest clearance.

Paths (Section 4.2-4.3): the tip moves from the 4.1 pose along -x, +y and -z (the directions in which the
paper's constant distances stay within the limits, MATH.md; -z with l_v4 = 1.9633 as in Figure 12), and
along the circle of Section 4.3 (centred on the base z axis in the xy projection, through p_5, at constant
z and orientation). Each path goes as far as the constant-distance solution stays within the limits and
collision-free (at most 0.3 for the lines, 0.3 rad of arc for the circle), from the within-limits branch
combination that goes furthest, branches tracked by continuity, in ``PATH_POINTS`` waypoints.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from gsj_core import Chain, solve
from gsj_core import paper as gp

from .boxgeom import capsule_clearance
from .tunnel import _cap, _regroup, tube_boxes
from .world import World

__all__ = ["paper_world", "paper_path_worlds", "PATH_POINTS", "SIDES"]

#: sides of the inscribed prism
SIDES = 24
#: waypoints per path
PATH_POINTS = 16
_THICK = 0.08


def _cylinder(chain: Chain):
    ns = gp.narrow_space()
    start, end, r_true = np.asarray(ns["start"], float), np.asarray(ns["end"], float), float(ns["radius"])
    r = r_true * math.cos(math.pi / SIDES)           # apothem of the inscribed prism
    axis = end - start
    length = float(np.linalg.norm(axis))
    t = axis / length
    a = np.array([1.0, 0.0, 0.0]) if abs(t[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(t, a)
    u /= np.linalg.norm(u)
    v = np.cross(t, u)
    centre = 0.5 * (start + end)
    boxes, groups, normals = tube_boxes(centre[None], t[None], u[None], v[None], np.array([r]),
                                        np.array([0.5 * length]), SIDES, _THICK)
    caps = np.array([_cap(start, t, u, v, r, SIDES, _THICK, -1.0), _cap(end, t, u, v, r, SIDES, _THICK, 1.0)])
    boxes = np.concatenate([boxes, caps])
    groups = _regroup(np.concatenate([groups, [0, 0]]))
    normals = np.concatenate([normals, np.zeros((2, 3))])
    kind = np.r_[np.zeros(len(normals) - 2), 1, 1]
    return boxes, groups, normals, kind, (start, end, t, u, v, r, r_true)


def _camera_for(start, end, t):
    mid = 0.5 * (start + end)
    side = np.cross(t, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 1e-6:
        side = np.array([0.0, -1.0, 0.0])
    side /= np.linalg.norm(side)
    if side[1] > 0:
        side = -side
    extent = float(np.linalg.norm(end - start))
    up = np.cross(side, t)
    return {"eye": mid + side * (0.85 * extent + 0.8), "look_at": mid, "up": up / np.linalg.norm(up)}, side


def _colours(normals, kind, view):
    col = np.tile([0.62, 0.68, 0.74, 1.0], (len(normals), 1))
    col[kind == 1] = [0.5, 0.55, 0.6, 1.0]
    col[(kind == 0) & (normals @ view > 0.25), 3] = 0.0
    return col


def _best_branches(chain, pose, distances, boxes):
    best = None
    for br in itertools.product([True, False], repeat=chain.n_sections):
        sol = solve(chain, pose, distances, np.array(br))
        if not sol.within_limits:
            continue
        cl = capsule_clearance(sol.joints, boxes, chain.link_radius)
        if best is None or cl.min() > best[0]:
            best = (float(cl.min()), np.array(br), sol)
    return best


def paper_world(chain: Chain | None = None) -> World:
    """The Section 4.1 pose in its 0.55 cylinder, with the paper's distances as the witness.

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        The paper's arm (default); another chain must have n = 5.

    Returns
    -------
    World
    """
    chain = chain if chain is not None else Chain.paper()
    if chain.n != 5:
        raise ValueError(f"chain: the paper's case is for n = 5, got n = {chain.n}")
    boxes, groups, normals, kind, (start, end, t, u, v, r, r_true) = _cylinder(chain)
    pose = gp.tip_pose()
    best = _best_branches(chain, pose, gp.DISTANCES, boxes)
    if best is None:
        raise RuntimeError("the paper's distances give no within-limits branch for this chain")
    wc, br, sol = best
    camera, view = _camera_for(start, end, t)
    difficulty = {"witness_clearance": wc, "design_clearance": r_true - chain.link_radius,
                  "max_angle_deg": float(np.degrees(np.max(np.abs(np.r_[sol.beta, sol.gamma])))),
                  "n_obstacles": 0, "length": float(np.linalg.norm(end - start)), "min_radius": r,
                  "n_boxes": int(len(boxes))}
    return World(name="paper", target=pose, boxes=boxes, groups=groups, box_colours=_colours(normals, kind, view),
                 box_kinds=kind.astype(np.int8),
                 chain=chain, witness=sol.joints, witness_distances=np.asarray(gp.DISTANCES, float),
                 witness_branches=br, centreline=np.stack([start, end]), radius=np.array([r, r]),
                 family="", split="paper", index=0, difficulty=difficulty, camera=camera)


def _follow(chain, poses, distances, branches0, boxes):
    """Constant distances along poses, branches tracked by continuity (nearest joints to the previous
    waypoint); returns the joints of the longest valid prefix."""
    combos = [np.array(b) for b in itertools.product([True, False], repeat=chain.n_sections)]
    out = []
    prev = None
    for k, pose in enumerate(poses):
        sols = [solve(chain, pose, distances, b) for b in combos]
        if prev is None:
            cands = [s for s, b in zip(sols, combos) if np.array_equal(b, branches0)]
        else:
            cands = sorted((s for s in sols if s.feasible), key=lambda s: float(np.abs(s.joints - prev).max()))[:1]
        if not cands or not cands[0].within_limits:
            break
        j = cands[0].joints
        if prev is not None and np.abs(j - prev).max() > 0.2:
            break
        if capsule_clearance(j, boxes, chain.link_radius).min() <= 0.005:
            break
        out.append(j)
        prev = j
    return out


def paper_path_worlds(chain: Chain | None = None) -> list:
    """The paper's paths (lines along -x, +y, -z and the Section 4.3 circle) in the 0.55 cylinder.

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        The paper's arm (default).

    Returns
    -------
    list of World
        One world per path (``world.path``, ``world.witness_path``).
    """
    chain = chain if chain is not None else Chain.paper()
    base = paper_world(chain)
    pose0 = np.asarray(base.target, float)
    out = []
    specs = [("paper-x", np.array([-1.0, 0.0, 0.0]), gp.DISTANCES),
             ("paper-y", np.array([0.0, 1.0, 0.0]), gp.DISTANCES),
             ("paper-z", np.array([0.0, 0.0, -1.0]), np.r_[gp.Z_PATH_LV4, gp.DISTANCES[1:]])]
    fine = 61
    for name, d, dist in specs:
        steps = np.linspace(0.0, 0.3, fine)
        poses = np.repeat(pose0[None], fine, axis=0)
        poses[:, :3, 3] = pose0[:3, 3] + steps[:, None] * d
        out.append((name, poses, dist, None))
    # circle through p5 around the z axis (xy projection), constant z and orientation
    p5 = pose0[:3, 3]
    rho, phi0 = math.hypot(p5[0], p5[1]), math.atan2(p5[1], p5[0])
    for sign in (1.0, -1.0):
        ang = phi0 + sign * np.linspace(0.0, 0.3, fine)
        poses = np.repeat(pose0[None], fine, axis=0)
        poses[:, 0, 3] = rho * np.cos(ang)
        poses[:, 1, 3] = rho * np.sin(ang)
        out.append(("paper-circle", poses, gp.DISTANCES, None))
    worlds, seen = [], set()
    for name, poses, dist, br0 in out:
        if name in seen:
            continue
        joints = []
        for br0 in itertools.product([True, False], repeat=chain.n_sections):   # the start that goes furthest
            js = _follow(chain, poses, dist, np.array(br0), base.boxes)
            if len(js) > len(joints):
                joints = js
        if len(joints) < 6:
            continue
        m = len(joints)
        idx = np.unique(np.round(np.linspace(0, m - 1, PATH_POINTS)).astype(int))
        seen.add(name)
        wp = [np.asarray(joints[i]) for i in idx]
        worlds.append(World(name=name, target=poses[idx[0]], boxes=base.boxes, groups=base.groups,
                            box_colours=base.box_colours, box_kinds=base.box_kinds, chain=chain, witness=wp[0],
                            witness_distances=np.asarray(dist, float), witness_branches=None,
                            centreline=base.centreline, radius=base.radius, path=poses[idx],
                            witness_path=np.stack(wp), split="paper", index=len(worlds),
                            difficulty=dict(base.difficulty, witness_clearance=float(min(
                                capsule_clearance(j, base.boxes, chain.link_radius).min() for j in wp)),
                                path_length=float(
                                np.linalg.norm(poses[idx[-1], :3, 3] - poses[idx[0], :3, 3]))),
                            camera=base.camera))
    return worlds
