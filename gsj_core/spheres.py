"""Where three spheres meet: the location of one joint centre O_i (Eq. 7-9).

O_i lies at distance r0 = l_{O,i} from c0 = O_0, r1 = l_{i+1} from c1 = O_{i+1} and r2 = l_{v,i+1} from
c2 = O_{i+2} (Eq. 7). Two mirror roots exist about the plane through the three centres.

Branch convention (used by :func:`gsj_core.solve` and :func:`gsj_core.distances_from_joints` alike):
``branch = True`` is the root on the positive side of that plane,
``(p - c0) . ((c1 - c0) x (c2 - c0)) >= 0``. It is intrinsic to the geometry, unlike the paper's
"+" of Eq. (9), which depends on the base frame (see :func:`sphere_intersection_paper`).

:func:`sphere_intersection` is the robust form: a local frame with x along c1 - c0 and y towards c2.
It fails only when the centres are collinear, where the distances fix a circle, not a point (MATH.md).
:func:`sphere_intersection_paper` is Eq. (8)-(9) as printed, kept to show both agree where it is defined;
it divides by ``p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x}``, zero for every planar bend through the base
axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._vec import any_perpendicular, cross, dot, norm

__all__ = [
    "SphereIntersection",
    "sphere_intersection",
    "sphere_intersection_paper",
    "SphereCircle",
    "sphere_circle",
    "circle_distance_range",
    "point_on_circle",
    "circle_angle",
]

#: relative tolerance on squared lengths for touching spheres (circle of radius 0): |r^2| <= TANGENT_TOL * scale^2
TANGENT_TOL = 1e-13
#: spheres that miss by less than this (relative, on z^2) are taken to touch
EXIST_TOL = 1e-9
#: relative tolerance on the distance of c2 from the line c0-c1 for "collinear centres"
COLLINEAR_TOL = 1e-9


@dataclass(frozen=True)
class SphereIntersection:
    """Both roots of a three-sphere intersection, batched.

    Attributes
    ----------
    plus, minus : numpy.ndarray
        (..., 3) the roots with branch True / False (NaN where they do not exist).
    exists : numpy.ndarray
        (...) bool: the three spheres have a common point.
    tangent : numpy.ndarray
        (...) bool: the two roots coincide (the spheres only touch).
    degenerate : numpy.ndarray
        (...) bool: the centres are collinear and the spheres meet in a whole circle: the point is not
        unique (``plus``/``minus`` are then two arbitrary opposite points of that circle).
    """

    plus: np.ndarray
    minus: np.ndarray
    exists: np.ndarray
    tangent: np.ndarray
    degenerate: np.ndarray

    def select(self, branch) -> np.ndarray:
        """The root named by ``branch``.

        Parameters
        ----------
        branch : array_like
            bool, broadcast against the batch.

        Returns
        -------
        numpy.ndarray
            (..., 3).
        """
        return np.where(np.asarray(branch, bool)[..., None], self.plus, self.minus)


#: "within rounding": |z^2| <= TANGENT_FACTOR * (estimated rounding error of z^2) is the tangent case
TANGENT_FACTOR = 64.0


def _intersect(u1x, u1y, u1z, u2x, u2y, u2z, r0, r1, r2):
    """Structure-of-arrays kernel of :func:`sphere_intersection` with c0 at the origin.

    Returns (base, ez, z, exists, tangent, degenerate) with base = x e_x + y e_y and the roots
    base +/- z e_z (components as tuples of arrays). Rounding: x, y and z^2 come from differences of
    squared lengths; E = eps (s^2 + 2|x| s^2/d + 2|y| (s^2 + |i| s)/j) estimates the rounding of z^2.
    z^2 <= TANGENT_FACTOR E is the tangent case (z = 0, one root); z^2 >= -max(TANGENT_FACTOR E,
    EXIST_TOL s^2) counts as meeting: a miss by less than that is rounding, for example inherited from
    earlier sections of a chain, or at the ends of the admissible intervals, which are tangent by
    construction. Near tangency the point moves like the square root of such errors (MATH.md).
    """
    eps = np.finfo(float).eps
    d2 = u1x * u1x + u1y * u1y + u1z * u1z
    q2 = u2x * u2x + u2y * u2y + u2z * u2z
    r02, r12, r22 = r0 * r0, r1 * r1, r2 * r2
    s2 = np.maximum(np.maximum(d2, q2), np.maximum(r02, np.maximum(r12, r22)))
    d = np.sqrt(d2)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_d = 1.0 / d
        exx, exy, exz = u1x * inv_d, u1y * inv_d, u1z * inv_d
        i = u2x * exx + u2y * exy + u2z * exz
        wx, wy, wz = u2x - i * exx, u2y - i * exy, u2z - i * exz
        j = np.sqrt(wx * wx + wy * wy + wz * wz)
        collinear = (j * j <= COLLINEAR_TOL ** 2 * s2) | (d2 <= COLLINEAR_TOL ** 2 * s2)
        any_collinear = bool(collinear.any())    # rare: the masked forms below run only then (speed)
        inv_j = 1.0 / (np.where(collinear, 1.0, j) if any_collinear else j)
        eyx, eyy, eyz = wx * inv_j, wy * inv_j, wz * inv_j
        if any_collinear:
            ex_safe = np.stack([np.where(d > 0, exx, 0.0), np.where(d > 0, exy, 0.0), np.where(d > 0, exz, 1.0)], -1)
            alt = any_perpendicular(ex_safe)
            eyx = np.where(collinear, alt[..., 0], eyx)
            eyy = np.where(collinear, alt[..., 1], eyy)
            eyz = np.where(collinear, alt[..., 2], eyz)
        ezx, ezy, ezz = exy * eyz - exz * eyy, exz * eyx - exx * eyz, exx * eyy - exy * eyx
        x = (r02 - r12 + d2) * (0.5 * inv_d)
        y = (r02 - r22 + q2 - 2 * i * x) * (0.5 * inv_j)
        if any_collinear:
            y = np.where(collinear, 0.0, y)
        z2 = r02 - x * x - y * y
        s1 = np.sqrt(s2)
        err = eps * (s2 + 2 * np.abs(x) * s2 * inv_d + 2 * np.abs(y) * (s2 + np.abs(i) * s1) * inv_j)
        tol = TANGENT_FACTOR * err
        miss_tol = np.maximum(tol, EXIST_TOL * s2)
        exists = z2 >= -miss_tol
        if any_collinear:
            # collinear: spheres about c0 and c1 meet in a circle of radius sqrt(z2) at x; the third sphere
            # must pass through that same circle: (x - i)^2 + z2 = r2^2.
            consistent = np.abs((x - i) ** 2 + z2 - r22) <= 1e-9 * s2
            exists = np.where(collinear, consistent & exists & (d2 > COLLINEAR_TOL ** 2 * s2), exists)
        tangent = exists & (z2 <= tol)
        degenerate = collinear & exists & ~tangent if any_collinear else collinear     # (all False)
        z = np.sqrt(np.maximum(z2, 0.0))
        if tangent.any():
            z = np.where(tangent, 0.0, z)
    if any_collinear and np.any(degenerate):      # put the two arbitrary roots at +/- the circle radius along e_y
        y = np.where(degenerate, z, y)
        ezx, ezy, ezz = (np.where(degenerate, e, f) for e, f in ((eyx, ezx), (eyy, ezy), (eyz, ezz)))
        eyx, eyy, eyz = (np.where(degenerate, 0.0, e) for e in (eyx, eyy, eyz))
    base = (x * exx + y * eyx, x * exy + y * eyy, x * exz + y * eyz)
    return base, (ezx, ezy, ezz), z, exists, tangent, degenerate


def sphere_intersection(c0, r0, c1, r1, c2, r2) -> SphereIntersection:
    """Robust three-sphere intersection (Eq. 7) in a local frame; batched over leading axes.

    Local frame at c0: e_x = (c1 - c0)/d, e_y the unit part of c2 - c0 orthogonal to e_x, e_z = e_x x e_y.
    With c2 - c0 = i e_x + j e_y:  x = (r0^2 - r1^2 + d^2) / 2d,
    y = (r0^2 - r2^2 + i^2 + j^2 - 2 i x) / 2j,  z = +/- sqrt(r0^2 - x^2 - y^2).
    |z^2| within its rounding error is the tangent case (one root); j ~ 0 is the collinear case.
    This numpy form is the reference of the compiled :func:`gsj_core.kernels.intersect`.

    Parameters
    ----------
    c0, c1, c2 : array_like
        (..., 3) the centres.
    r0, r1, r2 : array_like
        (...) the radii.

    Returns
    -------
    SphereIntersection
    """
    c0, c1, c2 = (np.asarray(c, float) for c in (c0, c1, c2))
    r0, r1, r2 = (np.asarray(r, float) for r in (r0, r1, r2))
    u1, u2 = c1 - c0, c2 - c0
    u1, u2, r0, r1, r2 = np.broadcast_arrays(u1, u2, r0[..., None], r1[..., None], r2[..., None])
    base, ez, z, exists, tangent, degenerate = _intersect(u1[..., 0], u1[..., 1], u1[..., 2], u2[..., 0],
                                                          u2[..., 1], u2[..., 2], r0[..., 0], r1[..., 0],
                                                          r2[..., 0])
    base = np.stack(base, -1)
    ez = np.stack(ez, -1)
    shift = z[..., None] * ez
    nan = np.full_like(base, np.nan)
    plus = np.where(exists[..., None], c0 + base + shift, nan)
    minus = np.where(exists[..., None], c0 + base - shift, nan)
    return SphereIntersection(plus, minus, exists, tangent, degenerate)


def sphere_intersection_paper(p1, r1, p2, r2, r0):
    """Eq. (8)-(9) as printed: O_0 at the origin, p1 = O_{i+1}, p2 = O_{i+2}; for comparison only.

    Solves p.p1 = k1, p.p2 = k2 (k = (r0^2 + |p|^2 - r^2)/2) for p_x = a1 - b1 p_z, p_y = a2 - b2 p_z by
    Cramer's rule with denominator D = p2x p1y - p2y p1x, then a p_z^2 + b p_z + c = 0 with
    a = 1 + b1^2 + b2^2, b = -2 a1 b1 - 2 a2 b2, c = a1^2 + a2^2 - r0^2 (Eq. 8), p_z = (-b +/- sqrt(Delta))/2a
    (Eq. 9).

    Parameters
    ----------
    p1 : array_like
        (..., 3) O_{i+1}.
    r1 : array_like
        (...) l_{i+1}.
    p2 : array_like
        (..., 3) O_{i+2}.
    r2 : array_like
        (...) l_{v,i+1}.
    r0 : array_like
        (...) l_{O,i}.

    Returns
    -------
    tuple
        (root_plus, root_minus, exists, defined): the paper's "+" and "-" roots, Delta >= 0, and D != 0
        (where D = 0 the paper's formula is undefined and the roots are NaN).
    """
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    r0, r1, r2 = (np.asarray(r, float) for r in (r0, r1, r2))
    k1 = 0.5 * (r0 * r0 + dot(p1, p1) - r1 * r1)
    k2 = 0.5 * (r0 * r0 + dot(p2, p2) - r2 * r2)
    det = p2[..., 0] * p1[..., 1] - p2[..., 1] * p1[..., 0]
    scale = np.maximum(norm(p1), norm(p2)) ** 2
    defined = np.abs(det) > 1e-12 * np.where(scale > 0, scale, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # p1x px + p1y py = k1 - p1z pz ; p2x px + p2y py = k2 - p2z pz ; det' = p1x p2y - p1y p2x = -det
        dd = -det
        a1 = (k1 * p2[..., 1] - k2 * p1[..., 1]) / dd
        b1 = (p1[..., 2] * p2[..., 1] - p2[..., 2] * p1[..., 1]) / dd
        a2 = (p1[..., 0] * k2 - p2[..., 0] * k1) / dd
        b2 = (p1[..., 0] * p2[..., 2] - p2[..., 0] * p1[..., 2]) / dd
        a = 1 + b1 * b1 + b2 * b2
        b = -2 * a1 * b1 - 2 * a2 * b2
        c = a1 * a1 + a2 * a2 - r0 * r0
        delta = b * b - 4 * a * c
        exists = defined & (delta >= 0)
        sq = np.sqrt(np.maximum(delta, 0.0))
        roots = []
        for sign in (1.0, -1.0):
            pz = (-b + sign * sq) / (2 * a)
            roots.append(np.stack([a1 - b1 * pz, a2 - b2 * pz, pz], axis=-1))
    nan = np.full_like(roots[0], np.nan)
    plus = np.where(exists[..., None], roots[0], nan)
    minus = np.where(exists[..., None], roots[1], nan)
    return plus, minus, exists, defined


@dataclass(frozen=True)
class SphereCircle:
    """The circle where the spheres (c1, r1) and (c2, r2) meet.

    Attributes
    ----------
    centre : numpy.ndarray
        (..., 3).
    radius : numpy.ndarray
        (...) (NaN where the circle does not exist).
    axis : numpy.ndarray
        (..., 3) unit, c1 -> c2.
    exists : numpy.ndarray
        (...) bool.
    """

    centre: np.ndarray
    radius: np.ndarray
    axis: np.ndarray
    exists: np.ndarray


def sphere_circle(c1, r1, c2, r2) -> SphereCircle:
    """Circle of two spheres: axis u = (c2 - c1)/D, centre c1 + h u with h = (r1^2 - r2^2 + D^2)/2D, radius
    sqrt(r1^2 - h^2); exists where |r1 - r2| <= D <= r1 + r2 (radius 0 where they touch).

    Parameters
    ----------
    c1, c2 : array_like
        (..., 3) the centres.
    r1, r2 : array_like
        (...) the radii.

    Returns
    -------
    SphereCircle
    """
    c1, c2 = np.asarray(c1, float), np.asarray(c2, float)
    r1, r2 = np.asarray(r1, float), np.asarray(r2, float)
    v = c2 - c1
    dist = norm(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = v / dist[..., None]
        h = (r1 * r1 - r2 * r2 + dist * dist) / (2 * dist)
        rad2 = r1 * r1 - h * h
    tol = TANGENT_TOL * np.maximum(np.maximum(r1, r2), dist) ** 2
    exists = (dist > 0) & (rad2 >= -tol)
    radius = np.sqrt(np.maximum(rad2, 0.0))
    centre = c1 + h[..., None] * u
    return SphereCircle(centre, np.where(exists, radius, np.nan), u, exists)


def _circle_frame(circle: SphereCircle, ref):
    """rho (distance of ref from the axis), w (unit, from the centre towards ref's side), v = u x w."""
    m = circle.centre - np.asarray(ref, float)
    perp = m - dot(m, circle.axis)[..., None] * circle.axis
    # projected twice: for ref near the axis, perp is a small difference of large terms whose rounding
    # leaves an axial part of relative size eps |m| / rho in w (p then leaves the spheres by r times that)
    perp = perp - dot(perp, circle.axis)[..., None] * circle.axis
    rho = norm(perp)
    small = rho <= COLLINEAR_TOL * np.maximum(norm(m), 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(small[..., None], any_perpendicular(circle.axis), -perp / rho[..., None])
    v = cross(circle.axis, w)
    return m, rho, w, v, small


def circle_distance_range(circle: SphereCircle, ref) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest distance from ``ref`` to the circle.

    |p - ref|^2 = |m|^2 + r^2 -/+ 2 r rho (MATH.md, "an equivalent view"), m = centre - ref, rho the
    distance of ref from the axis.

    Parameters
    ----------
    circle : SphereCircle
        The circle.
    ref : array_like
        (..., 3) the point.

    Returns
    -------
    dmin, dmax : numpy.ndarray
        (...).
    """
    m, rho, _, _, _ = _circle_frame(circle, ref)
    base = dot(m, m) + circle.radius ** 2
    two = 2 * circle.radius * rho
    return np.sqrt(np.maximum(base - two, 0.0)), np.sqrt(np.maximum(base + two, 0.0))


def point_on_circle(circle: SphereCircle, ref, phi) -> np.ndarray:
    """The point of the circle at signed angle ``phi`` from the point nearest ``ref``.

    p = centre + r (cos(phi) w + sin(phi) v), w towards ref, v = axis x w. For the joint-placing circle
    (spheres about c1 = O_{i+1}, c2 = O_{i+2}, ref = c0 = O_0), sin(phi) >= 0 is branch True of
    :func:`sphere_intersection` and |p - ref|^2 = |m|^2 + r^2 - 2 r rho cos(phi): phi is the paper's
    (l_O, branch) pair as one well-conditioned coordinate.

    Parameters
    ----------
    circle : SphereCircle
        The circle.
    ref : array_like
        (..., 3) the reference point.
    phi : array_like
        (...) radians.

    Returns
    -------
    numpy.ndarray
        (..., 3).
    """
    _, _, w, v, _ = _circle_frame(circle, ref)
    phi = np.asarray(phi, float)[..., None]
    return circle.centre + circle.radius[..., None] * (np.cos(phi) * w + np.sin(phi) * v)


def circle_angle(circle: SphereCircle, ref, point) -> np.ndarray:
    """Inverse of :func:`point_on_circle`: the signed angle phi of ``point`` on the circle.

    Parameters
    ----------
    circle : SphereCircle
        The circle.
    ref : array_like
        (..., 3) the reference point.
    point : array_like
        (..., 3) a point of the circle.

    Returns
    -------
    numpy.ndarray
        (...) radians.
    """
    _, _, w, v, _ = _circle_frame(circle, ref)
    q = np.asarray(point, float) - circle.centre
    return np.arctan2(dot(q, v), dot(q, w))
