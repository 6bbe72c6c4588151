"""Procedural tunnels, each built around a witness (so that every task is solvable).

Recipe (:func:`build_tunnel`):

1. **Witness.** Joint angles drawn inside the joint box (scaled by the family's ``angle_scale``, with
   magnitudes at least ``angle_min_frac`` of it), forward kinematics (Eq. 1-3): the joint centres and
   the target ^0T_n. The witness is within the limits by construction.
2. **Centreline.** The polyline (0.5 behind the base along -z) -> O_0 -> ... -> O_n -> (beyond the tip
   along a_n) smoothed by Chaikin corner cutting (a quadratic B-spline) and resampled every 2 cm.
3. **Radius.** For each centreline sample, the largest distance of the witness's link axes that map to
   it (nearest sample), spread over the link envelope, plus delta and the design clearance
   c(s) = c_min + spread * u(s) (u a smooth random profile in [0, 1]): the tunnel is swept around the
   arm's centreline with clearance c(s) beyond the link envelope (samples every 2 cm, padded by 1 cm).
4. **Walls.** Rings of ``sides`` boxes (a polygonal pipe whose inscribed circle has the radius) at
   stations chosen along the centreline: a new station every ``max_ds`` or every ``max_turn`` of
   tangent rotation (bends get more rings); rotation-minimising frames; tiles overlap at the joints of
   rings so that no gap opens on the outside of a bend. Both ends are capped.
5. **Obstacles.** Baffles (plates closing part of the cross-section from one side) and pillars (rods
   across the tunnel), in chambers widened by ``bump``, each pushed as far into the passage as the witness
   allows (bisection on exact point-box distances) keeping ``obstacle_clearance`` to the witness.
6. **Verification.** Exact capsule-box clearances of the witness (:mod:`gsj_env.worlds.witness_clearance`:
   compiled, with the golden-section search's values where they decide, so that the worlds are those
   the numpy search built); the tube must not come near itself. A failed attempt is redrawn from
   the next sub-seed, so a world is a deterministic function of (family, split, index, chain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gsj_core import Chain, distances_from_joints, forward

from .boxgeom import matrix_to_quat
from .witness_clearance import clearances_against
from .world import World

__all__ = ["Family", "FAMILIES", "build_tunnel", "tube_boxes", "world_seed"]


@dataclass(frozen=True)
class Family:
    """Parameters of a family of procedural tunnels (ranges are (lo, hi), drawn uniformly per world)."""

    name: str
    angle_scale: tuple = (0.4, 1.0)
    angle_min_frac: float = 0.0
    clearance: tuple = (0.05, 0.15)
    spread: tuple = (0.0, 0.08)
    bump: tuple = (0.0, 0.12)
    baffles: tuple = (0, 2)
    pillars: tuple = (0, 1)
    obstacle_clearance: tuple = (0.05, 0.15)
    sides: int = 10
    max_turn: float = 0.2
    max_ds: float = 0.8
    thickness: float = 0.08
    back: float = 0.5
    beyond: float = 0.35


#: the training family and the harder held-out family (docs/env.md)
FAMILIES = {
    "train": Family("train"),
    "hard": Family("hard", angle_scale=(0.85, 1.0), angle_min_frac=0.45, clearance=(0.02, 0.04),
                   spread=(0.0, 0.03), bump=(0.05, 0.15), baffles=(1, 3), pillars=(1, 2),
                   obstacle_clearance=(0.02, 0.035)),
}

_FAMILY_IDS = {"train": 11, "hard": 12}
_SPLIT_IDS = {"train": 0, "heldout": 1, "heldout-hard": 2, "path": 3, "path-heldout": 4, "path-heldout-hard": 5,
              "validation": 6, "path-validation": 7}


def world_seed(family: str, split: str, index: int, attempt: int = 0) -> np.random.SeedSequence:
    """The seed of a procedural world: distinct (family, split) pairs draw from disjoint seed streams,
    so a training world (split "train") can never coincide with a held-out one.

    Parameters
    ----------
    family : str
        "train" or "hard".
    split : str
        "train", "heldout", "heldout-hard", "validation" or a "path" split.
    index : int
        The world's index.
    attempt : int
        The build attempt (a rejected draw is redrawn with the next).

    Returns
    -------
    numpy.random.SeedSequence
    """
    if family not in _FAMILY_IDS:
        raise ValueError(f"family: expected one of {sorted(_FAMILY_IDS)}, got {family!r}")
    if split not in _SPLIT_IDS:
        raise ValueError(f"split: expected one of {sorted(_SPLIT_IDS)}, got {split!r}")
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
        raise ValueError(f"index: expected an integer >= 0, got {index!r}")
    return np.random.SeedSequence([0x6A5, _FAMILY_IDS[family], _SPLIT_IDS[split], int(index), int(attempt)])


# ------------------------------------------------------------------------------------ curves
def _chaikin(p: np.ndarray, iters: int = 4) -> np.ndarray:
    for _ in range(iters):
        a, b = p[:-1], p[1:]
        q = np.empty((2 * len(a), 3))
        q[0::2] = 0.75 * a + 0.25 * b
        q[1::2] = 0.25 * a + 0.75 * b
        p = np.concatenate([p[:1], q, p[-1:]])
    return p


def _resample(p: np.ndarray, h: float):
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, int(math.ceil(s[-1] / h)) + 1)
    t = np.linspace(0.0, s[-1], n)
    out = np.stack([np.interp(t, s, p[:, k]) for k in range(3)], axis=1)
    return out, t


def _tangents(c: np.ndarray) -> np.ndarray:
    t = np.gradient(c, axis=0)
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def _transport_frames(t: np.ndarray):
    """Rotation-minimising frames U, V along unit tangents t (M, 3): each frame is the previous one turned
    by the smallest rotation taking the previous tangent onto the next (parallel transport; exact for
    the discrete curve)."""
    m = len(t)
    u = np.empty((m, 3))
    a = np.array([1.0, 0.0, 0.0]) if abs(t[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u0 = np.cross(t[0], a)
    u[0] = u0 / np.linalg.norm(u0)
    for k in range(1, m):
        v = u[k - 1] - np.dot(u[k - 1], t[k]) * t[k]
        u[k] = v / np.linalg.norm(v)
    v = np.cross(t, u)
    return u, v


def _smooth_profile(rng, s: np.ndarray, terms: int = 4) -> np.ndarray:
    """A smooth random function of arc length with values in [0, 1]."""
    length = max(float(s[-1]), 1e-9)
    acc = np.zeros_like(s)
    for _ in range(terms):
        w = rng.uniform(0.5, 3.0) * 2 * math.pi / length
        acc += rng.uniform(0.3, 1.0) * np.sin(w * s + rng.uniform(0, 2 * math.pi))
    lo, hi = acc.min(), acc.max()
    return (acc - lo) / (hi - lo) if hi > lo else np.zeros_like(s)


# ------------------------------------------------------------------------------------ boxes
def _box_row(half, centre, axes) -> np.ndarray:
    """One box row: half extents along the columns of ``axes`` (3x3), centre, quaternion."""
    return np.concatenate([half, centre, matrix_to_quat(axes[None])[0]])


def tube_boxes(centres, tangents, u, v, radius, half_len, sides: int, thickness: float, phase: float = 0.0):
    """Rings of ``sides`` boxes around stations along a centre line.

    Parameters
    ----------
    centres, tangents, u, v : array_like
        (S, 3) the stations, their axis and two normals spanning the ring's plane.
    radius : array_like
        (S,) the inner faces' distance from the centre (the ring's inscribed circle).
    half_len : array_like
        (S,) each ring's axial half length.
    sides : int
        Boxes per ring.
    thickness : float
        The walls' thickness.
    phase : float
        Rotation of the ring about its axis (rad).

    Returns
    -------
    tuple of numpy.ndarray
        (boxes (K, 10), groups (K,) one per ring, normals (K, 3): the unit direction from the centre line
        to each box).
    """
    centres, tangents, u, v = (np.asarray(x, float) for x in (centres, tangents, u, v))
    radius = np.asarray(radius, float)
    half_len = np.asarray(half_len, float)
    M = len(centres)
    th = phase + 2 * math.pi * np.arange(sides) / sides
    n = np.cos(th)[None, :, None] * u[:, None, :] + np.sin(th)[None, :, None] * v[:, None, :]   # (M, S, 3)
    t = np.broadcast_to(tangents[:, None, :], n.shape)
    b = np.cross(n, t)
    axes = np.stack([b, n, t], axis=-1)                                                        # columns
    hw = (radius + thickness) * math.tan(math.pi / sides) + 0.002
    half = np.stack([np.broadcast_to(hw[:, None], (M, sides)), np.full((M, sides), thickness / 2),
                     np.broadcast_to(half_len[:, None], (M, sides))], axis=-1)
    centre = centres[:, None, :] + (radius + thickness / 2)[:, None, None] * n
    quat = matrix_to_quat(axes.reshape(-1, 3, 3))
    boxes = np.concatenate([half.reshape(-1, 3), centre.reshape(-1, 3), quat], axis=1)
    groups = np.repeat(np.arange(M), sides)
    return boxes, groups, n.reshape(-1, 3)


def _cap(centre, tangent, u, v, radius, sides, thickness, sign):
    rr = radius / math.cos(math.pi / sides) + thickness
    axes = np.column_stack([u, v, tangent])
    return _box_row([rr, rr, thickness / 2], centre + sign * (thickness / 2) * tangent, axes)


# ------------------------------------------------------------------------------------ witness
def _witness_angles(chain: Chain, fam: Family, rng):
    s = rng.uniform(*fam.angle_scale)
    out = []
    for lo, hi in ((chain.beta_lo, chain.beta_hi), (chain.gamma_lo, chain.gamma_hi)):
        mag = rng.uniform(fam.angle_min_frac, 1.0, size=chain.n)
        sign = rng.random(chain.n) < 0.5
        out.append(s * mag * np.where(sign, lo, hi))
    return out[0], out[1]


def _axis_samples(joints_list, h: float = 0.01):
    """Points every ~h along the link axes of each configuration in joints_list."""
    pts = []
    for joints in joints_list:
        for a, b in zip(joints[:-1], joints[1:]):
            m = max(2, int(math.ceil(np.linalg.norm(b - a) / h)) + 1)
            t = np.linspace(0.0, 1.0, m)[:, None]
            pts.append(a + t * (b - a))
    return np.concatenate(pts)


def _nearest(points, curve):
    """Index of and distance to the nearest curve sample for each point (squared distances by a matrix
    product)."""
    d2 = (points * points).sum(1)[:, None] + (curve * curve).sum(1)[None, :] - 2.0 * points @ curve.T
    idx = np.argmin(d2, axis=1)
    dist = np.sqrt(np.maximum(d2[np.arange(len(points)), idx], 0.0))
    return idx, dist


def _stations(t: np.ndarray, s: np.ndarray, max_ds: float, max_turn: float) -> np.ndarray:
    """Indices of the dense samples chosen as ring stations."""
    out = [0]
    for k in range(1, len(s)):
        last = out[-1]
        turn = math.acos(max(-1.0, min(1.0, float(np.dot(t[last], t[k])))))
        if s[k] - s[last] >= max_ds or turn >= max_turn:
            out.append(k)
    if out[-1] != len(s) - 1:
        if s[-1] - s[out[-1]] < 0.3 * max_ds and len(out) > 1:
            out[-1] = len(s) - 1
        else:
            out.append(len(s) - 1)
    return np.array(out)


# ------------------------------------------------------------------------------------ obstacles
def _plate(centre, tangent, n, h, outer, half_b, half_t):
    b = np.cross(n, tangent)
    depth = max(outer - h, 1e-3)
    return _box_row([half_b, depth / 2, half_t], centre + (h + depth / 2) * n, np.column_stack([b, n, tangent]))


def _rod(centre, tangent, bdir, h, half_len, half_w):
    n = np.cross(tangent, bdir)
    return _box_row([half_len, half_w, half_w], centre + h * n, np.column_stack([bdir, n, tangent]))


def _place_baffle(rng, X, need, c, t, u, v, r, fam, sides):
    """A plate across part of the section at station centre c: the half-space y >= h (y along a
    direction n of the section) within |z| <= half_t (z along t). Every witness axis point must keep
    ``need`` from it: with z' = max(|z| - half_t, 0) < need that is h >= y + sqrt(need^2 - z'^2), so the
    smallest admissible h is a maximum over the points (exact, no search). The direction n that lets the
    plate reach furthest into the passage is kept."""
    outer = r / math.cos(math.pi / sides) + fam.thickness
    half_t = rng.uniform(0.02, 0.04)
    rel = X - c
    z = rel @ t
    zp = np.maximum(np.abs(z) - half_t, 0.0)
    near = zp < need
    if not np.any(near):
        return None
    xu, xv = rel[near] @ u, rel[near] @ v
    lift = np.sqrt(need * need - zp[near] ** 2)
    angles = np.linspace(0, 2 * math.pi, 16, endpoint=False) + rng.uniform(0, 2 * math.pi / 16)
    y = np.cos(angles)[:, None] * xu + np.sin(angles)[:, None] * xv
    h = (y + lift).max(axis=1)
    k = int(np.argmin(h))
    if r - h[k] < 0.06:
        return None
    n = math.cos(angles[k]) * u + math.sin(angles[k]) * v
    return _plate(c, t, n, float(h[k]), outer, outer, half_t)


def _place_pillar(rng, X, need, c, t, u, v, r, fam, sides):
    """A square rod (half width w) across the section along b at offset h along n = t x b: each witness
    axis point must keep ``need`` from the rod's square section (a 2D distance); of the admissible
    (direction, offset) pairs on a grid, the one nearest the axis is kept."""
    outer = r / math.cos(math.pi / sides) + fam.thickness
    w = rng.uniform(0.025, 0.05)
    rel = X - c
    z = rel @ t
    near = np.abs(z) - w < need
    if not np.any(near):
        return None
    rel = rel[near]
    zq = np.maximum(np.abs(z[near]) - w, 0.0)
    angles = np.linspace(0, math.pi, 8, endpoint=False) + rng.uniform(0, math.pi / 8)
    hs = np.linspace(-(r - w - 0.05), r - w - 0.05, 25)
    best = None
    for a in angles:
        bdir = math.cos(a) * u + math.sin(a) * v
        n = np.cross(t, bdir)
        y = rel @ n
        yq = np.maximum(np.abs(y[None, :] - hs[:, None]) - w, 0.0)
        d = np.sqrt(yq ** 2 + zq[None, :] ** 2).min(axis=1)
        ok = np.flatnonzero(d >= need)
        if ok.size:
            j = ok[np.argmin(np.abs(hs[ok]))]
            if best is None or abs(hs[j]) < abs(best[0]):
                best = (float(hs[j]), bdir)
    if best is None:
        return None
    return _rod(c, t, best[1], best[0], outer, w)


# ------------------------------------------------------------------------------------ the world
def _camera(centres):
    mid = 0.5 * (centres.min(axis=0) + centres.max(axis=0))
    cov = np.cov((centres - centres.mean(axis=0)).T)
    w, vecs = np.linalg.eigh(cov)
    normal = vecs[:, 0]
    main = vecs[:, 2]
    if normal[1] > 0:          # look from -y by default (a stable choice)
        normal = -normal
    extent = float(np.linalg.norm(centres.max(axis=0) - centres.min(axis=0)))
    eye = mid + normal * (0.85 * extent + 0.8)
    up = np.cross(normal, main)
    up = up / np.linalg.norm(up)
    return {"eye": eye, "look_at": mid, "up": up}, normal


def build_tunnel(chain: Chain, family: str, split: str, index: int, max_attempts: int = 50,
                 extra_configs=None) -> World:
    """A procedural tunnel of ``family`` around a witness for ``chain`` (deterministic in its arguments).

    Parameters
    ----------
    chain : gsj_core.Chain
    family : str
        A key of FAMILIES.
    split : str
        The seed stream (:func:`world_seed`).
    index : int
    max_attempts : int
        Draws before giving up (RuntimeError).
    extra_configs : callable, optional
        For path worlds: rng, witness_angles -> (list of extra joint arrays that the tunnel must also
        contain, payload).

    Returns
    -------
    World
    """
    fam = FAMILIES.get(family)
    if fam is None:
        raise ValueError(f"family: expected one of {sorted(FAMILIES)}, got {family!r}")
    last = ""
    for attempt in range(max_attempts):
        rng = np.random.default_rng(world_seed(family, split, index, attempt))
        try:
            return _attempt(chain, fam, rng, split, index, extra_configs)
        except _Retry as exc:
            last = str(exc)
    raise RuntimeError(f"could not build a {family} tunnel for index {index} in {max_attempts} attempts ({last})")


class _Retry(Exception):
    pass


def _attempt(chain, fam, rng, split, index, extra_configs):
    delta = chain.link_radius
    beta, gamma = _witness_angles(chain, fam, rng)
    frames = forward(chain, beta, gamma)
    joints = frames[:, :3, 3].copy()
    joints[0] = 0.0
    target = frames[-1].copy()
    configs = [joints]
    payload = None
    if extra_configs is not None:
        extra, payload = extra_configs(rng, beta, gamma)
        configs = configs + list(extra)
    a_n = target[:3, 2]
    poly = np.concatenate([[[0.0, 0.0, -fam.back]], joints,
                           [joints[-1] + (delta + fam.beyond) * a_n]])
    dense, s = _resample(_chaikin(poly), 0.02)
    tang = _tangents(dense)
    X = _axis_samples(configs, 0.02)
    near, e = _nearest(X, dense)
    req = np.zeros(len(dense))
    np.maximum.at(req, near, e)
    c_min = rng.uniform(*fam.clearance)
    spread = rng.uniform(*fam.spread)
    clear = c_min + spread * _smooth_profile(rng, s)
    st = _stations(tang, s, fam.max_ds, fam.max_turn)
    # half spans and bend allowance per station
    mids = np.concatenate([[s[st[0]]], 0.5 * (s[st[1:]] + s[st[:-1]]), [s[st[-1]]]])
    half_span = np.maximum(s[st] - mids[:-1], mids[1:] - s[st])
    half_span = np.maximum(half_span, 0.02)
    turn = np.zeros(len(st))
    for k in range(len(st)):
        a = tang[st[max(k - 1, 0)]]
        b = tang[st[min(k + 1, len(st) - 1)]]
        turn[k] = math.acos(max(-1.0, min(1.0, float(np.dot(a, b)))))
    radius = np.empty(len(st))
    pad = delta + clear.max() + 0.02
    for k, i in enumerate(st):
        lo = np.searchsorted(s, s[i] - half_span[k] - pad)
        hi = np.searchsorted(s, s[i] + half_span[k] + pad, side="right")
        radius[k] = float(np.max(req[lo:hi] + delta + clear[lo:hi])) + 0.01
    centres = dense[st]
    ts = tang[st]
    U, V = _transport_frames(ts)
    # chambers for obstacles
    n_baffles = int(rng.integers(fam.baffles[0], fam.baffles[1] + 1))
    n_pillars = int(rng.integers(fam.pillars[0], fam.pillars[1] + 1))
    kinds = ["baffle"] * n_baffles + ["pillar"] * n_pillars
    rng.shuffle(kinds)
    s_tip = s[_nearest(joints[-1:], dense)[0][0]]
    s_base = s[_nearest(joints[:1], dense)[0][0]]
    ok_st = np.flatnonzero((s[st] > s_base + 0.6) & (s[st] < s_tip - 0.3))
    chosen = []
    if len(ok_st) and kinds:
        chosen = list(rng.choice(ok_st, size=min(len(kinds), len(ok_st)), replace=False))
    for k in chosen:
        bump = rng.uniform(*fam.bump)
        radius += bump * np.exp(-(((s[st] - s[st[k]]) / 0.35) ** 2))
    half_len = half_span + (radius + fam.thickness) * np.tan(0.5 * turn) + 0.005
    phase = rng.uniform(0, 2 * math.pi / fam.sides)
    boxes, groups, normals = tube_boxes(centres, ts, U, V, radius, half_len, fam.sides, fam.thickness, phase)
    kind_of = np.zeros(len(boxes), np.int64)          # 0 wall, 1 cap, 2 obstacle
    caps = [_cap(centres[0] - half_len[0] * ts[0], ts[0], U[0], V[0], radius[0], fam.sides, fam.thickness, -1.0),
            _cap(centres[-1] + half_len[-1] * ts[-1], ts[-1], U[-1], V[-1], radius[-1], fam.sides, fam.thickness,
                 1.0)]
    extra_rows, extra_groups, extra_kind, extra_normals = list(caps), [0, len(st) - 1], [1, 1], [ts[0] * 0, ts[0] * 0]
    n_obst = 0
    for kind, k in zip(kinds, chosen):
        need = delta + rng.uniform(*fam.obstacle_clearance) + 0.011     # + the 0.02 sampling of X
        place = _place_baffle if kind == "baffle" else _place_pillar
        row = place(rng, X, need, centres[k], ts[k], U[k], V[k], radius[k], fam, fam.sides)
        if row is None:
            continue
        extra_rows.append(row)
        extra_groups.append(k)
        extra_kind.append(2)
        extra_normals.append(ts[0] * 0)
        n_obst += 1
    boxes = np.concatenate([boxes, np.array(extra_rows)])
    groups = np.concatenate([groups, np.array(extra_groups)])
    kind_of = np.concatenate([kind_of, np.array(extra_kind)])
    normals = np.concatenate([normals, np.array(extra_normals)])
    # compound groups of <= 16: split rings that grew too big
    groups = _regroup(groups)
    # the tube must not come near itself
    sr = s[st]
    rr = radius / math.cos(math.pi / fam.sides) + fam.thickness
    dc = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    far = np.abs(sr[:, None] - sr[None]) > (rr[:, None] + rr[None]) * 1.5 + 0.3
    if np.any(far & (dc < rr[:, None] + rr[None] + 0.05)):
        raise _Retry("the tunnel comes near itself")
    floor = 0.5 * min(c_min, fam.obstacle_clearance[0])
    clearances = clearances_against(configs, boxes, delta, floor)     # the golden-section search's decision
    wc = float(min(cl.min() for cl in clearances))
    if not wc > floor:
        raise _Retry(f"witness clearance {wc:.4f} below the design")
    dist, br = distances_from_joints(chain, joints)
    camera, view_normal = _camera(centres)
    colours = np.tile([0.62, 0.68, 0.74, 1.0], (len(boxes), 1))
    colours[kind_of == 2] = [0.85, 0.25, 0.2, 1.0]
    colours[kind_of == 1] = [0.5, 0.55, 0.6, 1.0]
    hide = (kind_of == 0) & (normals @ view_normal > 0.25)
    colours[hide, 3] = 0.0
    ang = np.concatenate([np.abs(beta), np.abs(gamma)])
    bends = []
    for k in range(1, chain.n):
        u1 = (joints[k] - joints[k - 1]) / chain.lengths[k - 1]
        u2 = (joints[k + 1] - joints[k]) / chain.lengths[k]
        bends.append(math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(u1, u2)))))))
    difficulty = {"witness_clearance": wc, "design_clearance": float(c_min),
                  "max_angle_deg": float(np.degrees(ang.max())), "total_bend_deg": float(sum(bends)),
                  "n_obstacles": int(n_obst), "length": float(s[-1]),
                  "min_radius": float(radius.min()), "n_boxes": int(len(boxes))}
    world = World(name=f"{fam.name}/{split}/{index}", target=target, boxes=boxes, groups=groups,
                  box_colours=colours, box_kinds=kind_of.astype(np.int8), chain=chain, witness=joints, witness_distances=dist,
                  witness_branches=br, centreline=centres, radius=radius, family=fam.name, split=split,
                  index=int(index), difficulty=difficulty, camera=camera)
    if payload is not None:
        world = payload(world, clearances)
    return world


def _regroup(groups: np.ndarray) -> np.ndarray:
    """Renumber groups so that none holds more than 16 boxes (pybullet's compound limit)."""
    out = np.empty_like(groups)
    nxt = 0
    for g in np.unique(groups):
        idx = np.flatnonzero(groups == g)
        for s in range(0, len(idx), 16):
            out[idx[s:s + 16]] = nxt
            nxt += 1
    return out
