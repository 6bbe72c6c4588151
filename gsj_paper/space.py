"""Eq. (12)-(16), the link/boundary test of Section 3.4, in a cylindrical narrow space.

:class:`Cylinder` is the space; :func:`point_clearance` the signed Eq. (12) distance of points to its
boundary; :func:`axis_clearance` Eq. (12)-(13) on a link, exactly; :func:`axis_clearance_sampled` Eq. (15)
as printed (sampled u); :func:`link_axis_clearances` every link of configurations. A link is collision-free
when its clearance exceeds k delta (Eq. 16 prints k = 2; k = 1 is the envelope test).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gsj_core import paper as paper_case

from .common import PAPER_STEP, positive

__all__ = ["Cylinder", "point_clearance", "axis_clearance", "axis_clearance_sampled", "link_axis_clearances"]


@dataclass(frozen=True)
class Cylinder:
    """A closed cylinder, the narrow space of Section 4.1; its boundary (Eq. 12) is the lateral surface
    and the two caps.

    Attributes
    ----------
    start, end : (3,) float arrays
        The ends of the axis (finite, distinct).
    radius : float
        The radius (> 0).
    """

    start: np.ndarray
    end: np.ndarray
    radius: float

    def __post_init__(self):
        start = np.asarray(self.start, float)
        end = np.asarray(self.end, float)
        if start.shape != (3,) or end.shape != (3,) or not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
            raise ValueError("Cylinder: expected finite 3-vectors for start and end")
        if np.linalg.norm(end - start) <= 0:
            raise ValueError("Cylinder: start and end must differ")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "radius", positive("Cylinder.radius", self.radius))

    @classmethod
    def from_dict(cls, d: dict) -> "Cylinder":
        """The cylinder of a dict.

        Parameters
        ----------
        d : dict
            ``{'start', 'end', 'radius'}`` (the form of ``gsj_core.paper.narrow_space()``).

        Returns
        -------
        Cylinder
        """
        return cls(d["start"], d["end"], d["radius"])

    @classmethod
    def paper(cls) -> "Cylinder":
        """The Section 4.1 narrow space as placed by ``gsj_core.paper.narrow_space``.

        Returns
        -------
        Cylinder
            Radius ``gsj_core.paper.RADIUS``, axis from 0.5 below O_0 to 0.5 beyond p_5.
        """
        return cls.from_dict(paper_case.narrow_space())

    @property
    def length(self) -> float:
        """float : the length of the axis."""
        return float(np.linalg.norm(self.end - self.start))

    @property
    def axis(self) -> np.ndarray:
        """(3,) float array : the unit direction from ``start`` to ``end``."""
        return (self.end - self.start) / self.length

    def as_dict(self) -> dict:
        """The cylinder as JSON-ready data.

        Returns
        -------
        dict
            ``{'start': list, 'end': list, 'radius': float}``.
        """
        return {"start": self.start.tolist(), "end": self.end.tolist(), "radius": self.radius}


def point_clearance(space: Cylinder, points) -> np.ndarray:
    """Eq. (12), signed: the distance from each point to the boundary of ``space``, positive inside.

    For a point inside, the nearest boundary point is on the lateral surface (distance R - rho, rho the
    distance from the axis) or on a cap (distance along the axis), so this is Eq. (12)'s
    ``min_v |A - C_v|``. Eq. (12) as printed is unsigned and cannot tell a point outside from one inside;
    here outside is negative.

    Parameters
    ----------
    space : Cylinder
        The narrow space.
    points : (..., 3) array_like
        The points.

    Returns
    -------
    (...) float array
        ``min(R - rho, t, L - t)``, t the position along the axis, L its length.
    """
    p = np.asarray(points, float)
    (sx, sy, sz), (ux, uy, uz) = space.start, space.axis
    px, py, pz = p[..., 0] - sx, p[..., 1] - sy, p[..., 2] - sz
    t = px * ux + py * uy + pz * uz
    rx, ry, rz = px - t * ux, py - t * uy, pz - t * uz
    rho = np.sqrt(rx * rx + ry * ry + rz * rz)
    return np.minimum(space.radius - rho, np.minimum(t, space.length - t))


def axis_clearance(space: Cylinder, p0, p1) -> np.ndarray:
    """Eq. (12)-(13) exactly: the minimum over u in [0, 1] of the clearance of A(u) = p0 + u (p1 - p0).

    The clearance min(R - rho, t, L - t) is concave along a segment (rho is convex, t linear), so its
    minimum over the link is at an end: the minimum of the two end clearances. Eq. (15)'s sampling
    of u therefore returns the same value (:func:`axis_clearance_sampled`).

    Parameters
    ----------
    space : Cylinder
        The narrow space.
    p0, p1 : (..., 3) array_like
        The ends of the link axes.

    Returns
    -------
    (...) float array
        d_min of each link (negative when a part of it is outside).
    """
    return np.minimum(point_clearance(space, p0), point_clearance(space, p1))


def axis_clearance_sampled(space: Cylinder, p0, p1, du: float = PAPER_STEP) -> np.ndarray:
    """Eq. (15) as printed: u = k du, k = 0..N_u, the minimum clearance over those points of each link.

    Parameters
    ----------
    space : Cylinder
        The narrow space.
    p0, p1 : (..., 3) array_like
        The ends of the link axes.
    du : float, optional
        The sampling step of u (> 0; default the paper's 0.001).

    Returns
    -------
    (...) float array
        The sampled d_min of each link.
    """
    du = positive("du", du)
    u = np.linspace(0.0, 1.0, int(round(1.0 / du)) + 1)
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    pts = p0[..., None, :] + u[:, None] * (p1 - p0)[..., None, :]
    return point_clearance(space, pts).min(axis=-1)


def link_axis_clearances(space: Cylinder, joints) -> np.ndarray:
    """The clearance (Eq. 13) of every link of configurations: link i runs from O_{i-1} to O_i.

    Parameters
    ----------
    space : Cylinder
        The narrow space.
    joints : (..., n+1, 3) array_like
        Joint centres O_0 .. O_n.

    Returns
    -------
    (..., n) float array
        d_min of links 1 .. n; NaN where the joints are NaN.
    """
    j = np.asarray(joints, float)
    return axis_clearance(space, j[..., :-1, :], j[..., 1:, :])
