"""A walk over the sections in one compiled call per section, where the world's walls are boxes only.

A learned policy's arm is placed section by section (i = n-2 .. 1): the observation before section i, the
action the policy chooses, the joint O_i the action places (``Problem.place``: Eq. 7-9 in the placement
frame of gsj_env.geometry), optionally the joint box of the complete arm (Eq. 17-19, at section 1) and the
clearance of the link(s) O_i fixes (Eq. 12-16), then the next observation. Outside the network everything
is numba: :meth:`BoxWalk.step` is one compiled call (placement, checks, the next section's interval, its
observation and rays), where the Python calls it replaces (``ChainConstants.intervals_many``,
``Observation.build_many``, ``Problem.rays``, ``geometry_batch.place_rows``, ``Problem.links_collide``,
the joint box of ``gsj_core.angles_from_joints``) cost a few microseconds each in their own arguments'
handling. The numbers are theirs to the bit (the same compiled functions, in the same order:
``tests/env/test_box_walk.py``), the queries and rays counted in the Problem and its Sim alike.

Worlds with meshes or a URDF (``Sim.box_walls`` is None) have no compiled walk: the callers
(``agents.planners.rollout``) take the Python calls there, with the same answers.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gsj_core.kernels import angles_batch, chain_params

from .boxes import boxes_rays, segments_clearance
from .geometry_batch import intervals_kernel, place_rows_kernel
from .observation import hits_into, observe_packed
from .sim import COLLIDES_MARGIN, COLLISION_TOL

__all__ = ["BoxWalk", "PLACED", "OUTSIDE_BOX", "COLLIDES"]

#: :meth:`BoxWalk.step`'s outcomes: the joint placed (and, when asked, inside the box and collision-free);
#: the complete arm outside the joint box (section 1, no query made); a link it fixes collides
PLACED, OUTSIDE_BOX, COLLIDES = 0, 1, 2

#: the slack of ``Chain.within_limits`` (radians)
_BOX_TOL = 1e-9

_JIT = dict(cache=True, nogil=True, error_model="numpy")


class BoxWalk:
    """One Problem's compiled walk for one observation layout (module doc); :meth:`of` builds it.

    Parameters
    ----------
    problem : gsj_env.Problem
    spec : gsj_env.observation.ReachObservation or gsj_env.observation.ArmObservation
        The layout the policy reads (``Observer.spec``).
    walls : gsj_env.boxes.BoxWalls
        ``problem.sim.box_walls(problem.slot)``.
    """

    def __init__(self, problem, spec, walls):
        self.problem = problem
        self.pk = spec.packed()
        self.walls = walls
        c = problem.consts
        chain = problem.chain
        n = chain.n
        self.n = n
        #: per section i (row i): l_{i+1}, l_{i+2}, the bend cone of UJ i+2, the Eq. 11 bounds, l_1
        self._iv = np.zeros((n - 1, 6))
        for i in range(1, n - 1):
            self._iv[i] = (c.lengths[i], c.lengths[i + 1], c.max_bend[i + 1], c.lO_min.get(i, 0.0),
                           c.lO_max.get(i, 0.0), c.lengths[0])
        self._params = chain_params(chain)
        self._box = np.stack([chain.beta_lo, chain.beta_hi, chain.gamma_lo, chain.gamma_hi]).astype(np.float64)
        self._cap = min(COLLIDES_MARGIN, walls.margin)
        self._tip_of = None                     # the Problem's Tip the target numbers below are of
        self._tip = np.zeros(6)
        self._rays = self.pk.dirs_a.shape[0] + self.pk.dirs_b.shape[0]

    def _target(self) -> np.ndarray:
        """p_n and a_n of the Problem's current target (re-read when its Tip changed)."""
        tip = self.problem.tip
        if tip is not self._tip_of:
            self._tip = np.array([*tip.p_n, *tip.a_n], dtype=np.float64)
            self._tip_of = tip
        return self._tip

    @classmethod
    def of(cls, problem, spec) -> "BoxWalk | None":
        """The compiled walk of ``problem`` for layout ``spec``, or None where its walls are not boxes only.

        Parameters
        ----------
        problem : gsj_env.Problem
        spec : gsj_env.observation.ReachObservation or gsj_env.observation.ArmObservation

        Returns
        -------
        BoxWalk or None
        """
        walls = problem.sim.box_walls(problem.slot)
        return None if walls is None else cls(problem, spec, walls)

    def _count(self, queries: int, rays: int) -> None:
        p = self.problem
        p.query_count += queries
        p.ray_count += rays
        p.sim.query_count += queries
        p.sim.ray_count += rays

    def observe(self, section: int, J: np.ndarray) -> tuple:
        """The observation before placing ``section`` (``Problem.observe``'s numbers; its rays counted).

        Parameters
        ----------
        section : int
            n-2 .. 1 (not validated).
        J : numpy.ndarray
            (n+1, 3) float64, O_{section+1} and O_{section+2} placed.

        Returns
        -------
        obs : numpy.ndarray
            (size,) float32.
        ok : bool
            Whether the section has an admissible placement (``Interval.ok``).
        row : numpy.ndarray
            (19,) the section's interval (``gsj_env.geometry_batch.BATCH_COLUMNS``).
        """
        pk, w = self.pk, self.walls
        obs, ok, row = _observe(np.ascontiguousarray(J, dtype=np.float64), section, self.n, self._iv, self._target(),
                                pk.kind, pk.inv_r, pk.P, pk.dirs_a, pk.dirs_b, pk.low, pk.high, pk.rays, w.ray_boxes)
        self._count(0, self._rays)
        return obs, bool(ok), row

    def step(self, section: int, J: np.ndarray, row: np.ndarray, action: np.ndarray, collide: bool = False,
             box: bool = False) -> tuple:
        """Place ``section`` by ``action`` in its interval ``row``, check what is asked, observe the next section.

        Parameters
        ----------
        section : int
            n-2 .. 1, with an admissible interval (``ok`` of the last observation).
        J : numpy.ndarray
            (n+1, 3) float64, the joints placed so far.
        row : numpy.ndarray
            (19,) the section's interval, from :meth:`observe` or the last step.
        action : numpy.ndarray
            (3,) the policy's action (clipped to [-1, 1] as ``Problem.place`` clips it).
        collide : bool, default False
            Check the link(s) the joint fixes (``Problem.links_collide``: 1 query, 2 at section 1).
        box : bool, default False
            At section 1, check the complete arm against the joint box first (no query; a failure skips
            ``collide``).

        Returns
        -------
        status : int
            :data:`PLACED`, :data:`OUTSIDE_BOX` or :data:`COLLIDES`.
        J : numpy.ndarray
            (n+1, 3) a new array with O_section placed.
        obs, ok, row
            As :meth:`observe` for section - 1 when ``status`` is PLACED and section > 1, else None, False,
            None.
        """
        pk, w = self.pk, self.walls
        status, J2, obs, ok, row2, queries = _step(
            np.ascontiguousarray(J, dtype=np.float64), section, row, np.asarray(action, dtype=np.float64), collide,
            box, self.n, self._iv, self._params, self._box, w.boxes, w.windows, w.lengths, w.radius, self._cap,
            self._target(), pk.kind, pk.inv_r, pk.P, pk.dirs_a, pk.dirs_b, pk.low, pk.high, pk.rays, w.ray_boxes)
        more = status == PLACED and section > 1
        self._count(int(queries), self._rays if more else 0)
        return (int(status), J2, obs, bool(ok), row2) if more else (int(status), J2, None, False, None)


@njit(**_JIT)
def _observe(J, sec, n, iv, tip, kind, inv_r, P, dirs_a, dirs_b, low, high, rays_k, ray_boxes):
    """The interval of section ``sec`` (``ChainConstants.intervals_many``'s numbers) and the observation
    before it, its rays cast against the boxes."""
    v = iv[sec]
    ok, table = intervals_kernel(sec, J[sec + 1:sec + 2], J[sec + 2:sec + 3], v[0], v[2], v[3], v[4], v[5])
    row = table[0]
    obs, origins, ends = observe_packed(kind, J, sec, n, ok[0], row, tip[:3], tip[3:], inv_r, P, dirs_a, dirs_b,
                                        low, high)
    hits_into(obs.reshape((1, obs.shape[0])), rays_k, boxes_rays(ray_boxes, origins, ends), low, high)
    return obs, ok[0], row


@njit(**_JIT)
def _step(J, section, row, action, collide, box, n, iv, params, limits, boxes, windows, lengths, radius, cap, tip,
          kind, inv_r, P, dirs_a, dirs_b, low, high, rays_k, ray_boxes):
    """:meth:`BoxWalk.step`: (status, J, obs, ok, row, queries)."""
    a = np.empty((1, 1, 3))
    for j in range(3):                           # np.clip(action, -1, 1): np.minimum(np.maximum(x, -1), 1)
        x = action[j]
        x = x if x >= -1.0 else -1.0
        a[0, 0, j] = x if x <= 1.0 else 1.0
    v = iv[section]
    joint = place_rows_kernel(section == 1, row.reshape(1, 19), a, v[0], v[1])[0, 0]
    J2 = J.copy()
    J2[section] = joint
    queries = 0
    empty_obs = np.zeros(0, np.float32)
    if section == 1 and box:
        beta = np.empty((1, n))
        gamma = np.empty((1, n))
        angles_batch(params, J2.reshape(1, n + 1, 3), beta, gamma)
        for k in range(n):
            b, g = beta[0, k], gamma[0, k]
            if not (b >= limits[0, k] - _BOX_TOL and b <= limits[1, k] + _BOX_TOL
                    and g >= limits[2, k] - _BOX_TOL and g <= limits[3, k] + _BOX_TOL):
                return OUTSIDE_BOX, J2, empty_obs, False, row, queries
    if collide:
        A = J2[section:section + 1]
        c = segments_clearance(boxes, A, J2[section + 1:section + 2], windows, lengths, radius, cap)[0]
        hit = c <= COLLISION_TOL
        queries += 1
        if section == 1:
            c1 = segments_clearance(boxes, np.zeros((1, 3)), A, windows, lengths, radius, cap)[0]
            hit2 = c1 <= COLLISION_TOL
            queries += 1
            hit = hit or hit2
        if hit:
            return COLLIDES, J2, empty_obs, False, row, queries
    if section == 1:
        return PLACED, J2, empty_obs, False, row, queries
    obs, ok, row2 = _observe(J2, section - 1, n, iv, tip, kind, inv_r, P, dirs_a, dirs_b, low, high, rays_k, ray_boxes)
    return PLACED, J2, obs, ok, row2, queries
