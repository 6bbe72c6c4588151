"""The thinnest cylinder around configurations, to judge Eq. (16) independently of where the Section 4.1
cylinder is placed: :func:`enclosing_cylinder` over :func:`smallest_enclosing_circle` (exact, batched)."""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["circumcircles", "smallest_enclosing_circle", "enclosing_cylinder"]


def circumcircles(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The circle through three points of the plane, per row.

    Parameters
    ----------
    a, b, c : (D, 2) float arrays
        The points.

    Returns
    -------
    centre : (D, 2) float array
        Its centre (inf/NaN for collinear points).
    radius : (D,) float array
        Its radius.
    """
    den = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    sa, sb, sc = (a * a).sum(-1), (b * b).sum(-1), (c * c).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (sa * (b[:, 1] - c[:, 1]) + sb * (c[:, 1] - a[:, 1]) + sc * (a[:, 1] - b[:, 1])) / den
        uy = (sa * (c[:, 0] - b[:, 0]) + sb * (a[:, 0] - c[:, 0]) + sc * (b[:, 0] - a[:, 0])) / den
    cen = np.stack([ux, uy], -1)
    return cen, np.linalg.norm(a - cen, axis=-1)


def _support4(q):
    """Smallest enclosing circle of 4 points per row, q (D, 4, 2), by trying the 6 pairs and 4 triples:
    (radius, centre, the 3 support indices (a pair repeats one))."""
    d_ = q.shape[0]
    best = np.full(d_, np.inf)
    cen_best = np.zeros((d_, 2))
    sup = np.zeros((d_, 3), dtype=int)
    cands = [((i, j, j), 0.5 * (q[:, i] + q[:, j]), 0.5 * np.linalg.norm(q[:, i] - q[:, j], axis=-1))
             for i, j in itertools.combinations(range(4), 2)]
    cands += [((i, j, k),) + circumcircles(q[:, i], q[:, j], q[:, k])
              for i, j, k in itertools.combinations(range(4), 3)]
    for idx, cen, r in cands:
        with np.errstate(invalid="ignore"):
            inside = np.all(np.linalg.norm(q - cen[:, None], axis=-1) <= r[:, None] * (1 + 1e-12) + 1e-12, axis=-1)
            better = inside & np.isfinite(r) & (r < best)
        best = np.where(better, r, best)
        cen_best = np.where(better[:, None], cen, cen_best)
        sup = np.where(better[:, None], np.array(idx), sup)
    return best, cen_best, sup


def smallest_enclosing_circle(q, max_iter: int = 200) -> np.ndarray:
    """The radius of the smallest circle containing each row of points, exact.

    The iterative support-set method: keep the <= 3 points that define the current circle, add the
    point farthest outside it, solve those 4 exactly; the radius grows every step and the loop ends when
    no point is outside. All rows at once.

    Parameters
    ----------
    q : (D, m, 2) array_like
        D sets of m points of the plane.
    max_iter : int, optional
        Iterations before a RuntimeError.

    Returns
    -------
    (D,) float array
        The radii.
    """
    q = np.asarray(q, float)
    d_, m = q.shape[:2]
    rows = np.arange(d_)
    i0 = np.argmax(np.linalg.norm(q - q.mean(axis=1, keepdims=True), axis=-1), axis=1)
    i1 = np.argmax(np.linalg.norm(q - q[rows, i0][:, None], axis=-1), axis=1)
    support = np.stack([i0, i1, i1], axis=1)
    far = i1.copy()
    radius = np.zeros(d_)
    active = np.ones(d_, bool)
    for _ in range(max_iter):
        cand = np.concatenate([support, far[:, None]], axis=1)
        pts = np.take_along_axis(q, cand[..., None], axis=1)
        r, cen, sup = _support4(pts)
        dist = np.linalg.norm(q - cen[:, None], axis=-1) - r[:, None]
        far_new = np.argmax(dist, axis=1)
        done = dist[rows, far_new] <= 1e-12 * (1 + r)
        support = np.where(active[:, None], np.take_along_axis(cand, sup, axis=1), support)
        radius = np.where(active, r, radius)
        far = np.where(active, far_new, far)
        active &= ~done
        if not active.any():
            return radius
    raise RuntimeError("enclosing circle: no convergence")


def enclosing_cylinder(points, guess=None, span: float = 0.5, grid: int = 41,
                       rounds: int = 7) -> tuple[float, np.ndarray]:
    """The thinnest infinite cylinder containing ``points``: min over axis directions of the smallest
    enclosing circle of the points projected on the plane normal to the direction.

    A link axis is a segment and the distance to a line is convex along it, so a cylinder contains the
    link axes iff it contains the joint centres. Directions are searched on a grid of tilts up to
    ``span`` rad around ``guess``, zoomed ``rounds`` times.

    Parameters
    ----------
    points : (m, 3) array_like
        The points (m >= 2), e.g. joint centres.
    guess : (3,) array_like, optional
        The direction searched around (default: from the first to the last point).
    span : float, optional
        The largest tilt of the first round, rad.
    grid : int, optional
        Tilts per direction and round (grid x grid directions).
    rounds : int, optional
        Zoom rounds.

    Returns
    -------
    radius : float
        The radius of the thinnest cylinder found.
    direction : (3,) float array
        Its unit axis direction.
    """
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) < 2:
        raise ValueError("points: expected at least two points")
    u = np.asarray(guess, float) if guess is not None else p[-1] - p[0]
    u = u / np.linalg.norm(u)
    best_r = np.inf
    g = np.linspace(-1.0, 1.0, grid)
    for _ in range(rounds):
        helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = np.cross(u, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        a, b = np.meshgrid(g * span, g * span, indexing="ij")
        dirs = u + a.reshape(-1, 1) * e1 + b.reshape(-1, 1) * e2
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        h = np.where(np.abs(dirs[:, :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
        f1 = np.cross(dirs, h)
        f1 /= np.linalg.norm(f1, axis=-1, keepdims=True)
        f2 = np.cross(dirs, f1)
        q = np.stack([p @ f1.T, p @ f2.T], axis=-1).transpose(1, 0, 2)      # (D, m, 2)
        r = smallest_enclosing_circle(q)
        k = int(np.argmin(r))
        if r[k] < best_r:
            best_r, u = float(r[k]), dirs[k]
        span *= 3.0 / (grid - 1)
    return best_r, u
