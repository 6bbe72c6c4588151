"""One (world, chain, target): the non-Gym API that the planners and the environments share.

A configuration is built from the tip inwards, one section at a time (i = n-2 .. 1): placing section i
fixes the joint centre O_i (Eq. 7-9) and with it link i+1 (O_i - O_{i+1}); section 1 also fixes link 1.
Link n is fixed by the target (Eq. 4). See gsj_env.geometry for the action mapping and docs/env.md for
the whole API.

Joint arrays ``J`` are (n+1, 3) float arrays, rows O_0..O_n in the base frame, NaN where not placed yet.
"""

from __future__ import annotations

import math

import numpy as np

from gsj_core import Chain, arm_label, solve
from gsj_core.kernels import chain_params

from . import geometry as geo
from .chainconsts import ChainConstants, chain_key
from .geometry_batch import place_batch, place_distances_batch
from .records import APPROACH_TOL, LIMIT_TOL, POSITION_TOL, Evaluation, Placement, Placements, Tip
from .sim import COLLISION_TOL, DEFAULT_MARGIN, Check, Sim
from .worlds.world import World

__all__ = ["Problem", "ChainConstants", "chain_key", "Tip", "Placement", "Placements", "Evaluation", "POSITION_TOL",
           "APPROACH_TOL", "LIMIT_TOL"]


def _rows(J, n):
    arr = np.asarray(J, dtype=float)
    if arr.shape != (n + 1, 3):
        raise ValueError(f"J: expected joint centres of shape ({n + 1}, 3), got {arr.shape}")
    return arr


class Problem:
    """One world, one chain, one target.

    Parameters
    ----------
    world : gsj_env.worlds.World
        The walls (loaded into the Sim) and, unless ``target`` is given, the target.
    chain : gsj_core.Chain, optional
        Default: the arm the world is for (``world.chain``; ``constants.chain`` when ``constants`` is
        given). A World without a chain (built by hand) is for the paper's arm, ``Chain.paper()``. A chain
        different from ``world.chain`` (:meth:`gsj_core.Chain.same_as`) is refused, and so is one whose n
        does not match the world's witness.
    margin : float, optional
        The clearance query margin (default gsj_env.sim.DEFAULT_MARGIN).
    sim : gsj_env.sim.Sim, optional
        Share a pybullet client (the world is loaded into it; built for this arm, else ValueError); by
        default the Problem owns one.
    constants : ChainConstants, optional
        Precomputed per-chain numbers; default :meth:`ChainConstants.shared` (computed once per process
        for equal chains).
    target : array_like, optional
        (4, 4) replaces the world's target.
    gui, visual : bool
        For a Problem that owns its Sim: pybullet's GUI, visual shapes (gsj_env.sim.Sim).

    Attributes
    ----------
    tip : Tip
        The current target as the hot path reads it (:meth:`set_target`, :meth:`use_tip`).
    target : numpy.ndarray
        (4, 4) the current target (``tip.pose``).
    slot : int
        The world's slot in ``sim``.
    query_count, ray_count : int
        Capsule clearance queries and rays made through this Problem (:meth:`reset_counts`).
    """

    def __init__(self, world: World, chain: Chain | None = None, margin: float | None = None,
                 sim: Sim | None = None, constants: ChainConstants | None = None, target=None, gui: bool = False,
                 visual: bool = False):
        if chain is None:
            chain = constants.chain if constants is not None else world.arm
        if not isinstance(chain, Chain):
            raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
        if world.chain is not None and not chain.same_as(world.chain):
            raise ValueError(f"chain: the world {world.name!r} is for another arm ({arm_label(world.chain)}), "
                             f"got {arm_label(chain)}; pass no chain to solve for the world's own arm")
        if world.witness is not None and np.shape(world.witness) != (chain.n + 1, 3):
            raise ValueError(f"chain: the world {world.name!r} was built for n = {np.shape(world.witness)[0] - 1}, "
                             f"not n = {chain.n}")
        self.world = world
        self.chain = chain
        if constants is not None and chain_key(constants.chain) != chain_key(chain):
            raise ValueError("constants: computed for another chain")
        self.consts = constants if constants is not None else ChainConstants.shared(chain)
        self.n = chain.n
        self.sections = self.consts.sections
        self._own_sim = sim is None
        if sim is None:
            sim = Sim(chain, DEFAULT_MARGIN if margin is None else margin, gui=gui, visual=visual)
        elif margin is not None and abs(margin - sim.margin) > 0:
            raise ValueError(f"margin: a shared Sim has margin {sim.margin}, got {margin}")
        elif not sim.chain.same_as(chain):
            raise ValueError(f"sim: a shared Sim holds the capsules of another arm ({arm_label(sim.chain)}), "
                             f"not of {arm_label(chain)}")
        self.sim = sim
        self.margin = sim.margin
        try:
            self.slot = sim.load(world)
        except Exception:
            if self._own_sim:
                sim.close()
            raise
        self.query_count = 0
        self.ray_count = 0
        self._obs_spec = None
        self.tip: Tip
        self.target: np.ndarray
        self.set_target(world.target if target is None else target)

    # ------------------------------------------------------------------ target
    def set_target(self, target) -> None:
        """Change the target; the walls stay.

        Parameters
        ----------
        target : array_like
            (4, 4) homogeneous tip pose (base frame).
        """
        self.use_tip(self.tip_for(target))

    def tip_for(self, target) -> Tip:
        """The target in the form the hot path reads (:class:`Tip`), without making it current.

        Parameters
        ----------
        target : array_like
            (4, 4) homogeneous tip pose; ValueError unless it is a rigid transform
            (gsj_env.worlds.validate_pose).

        Returns
        -------
        Tip
            With an empty ``memo``; pass it to :meth:`use_tip` (e.g. once per waypoint of a path).
        """
        from .worlds.user import validate_pose
        t = validate_pose("target", target)
        ln = self.consts.lengths[self.n - 1]
        pn = (float(t[0, 3]), float(t[1, 3]), float(t[2, 3]))
        an = (float(t[0, 2]), float(t[1, 2]), float(t[2, 2]))
        nn = (float(t[0, 0]), float(t[1, 0]), float(t[2, 0]))
        pn1 = (pn[0] - ln * an[0], pn[1] - ln * an[1], pn[2] - ln * an[2])
        return Tip(t, pn, an, nn, pn1, {})

    def use_tip(self, tip: Tip) -> None:
        """Make ``tip`` (a :meth:`tip_for` result of this Problem) the current target; its memo (the tip
        clearance) is kept, so switching between the waypoints of a path queries link n once each.

        Parameters
        ----------
        tip : Tip
        """
        if type(tip) is not Tip:
            raise ValueError(f"tip: expected a gsj_env.problem.Tip (Problem.tip_for), got {type(tip).__name__}")
        self.tip = tip
        self.target = tip.pose

    def reset_target_cache(self) -> None:
        """Forget what was computed for the current target (``tip.memo``): the next ``tip_clearance``
        queries link n again, counted."""
        self.tip.memo.clear()

    @property
    def tip_clearance(self) -> float:
        """Clearance of link n, fixed by the target (computed once per target; counted once)."""
        memo = self.tip.memo
        c = memo.get("tip_clearance")
        if c is None:
            c = memo["tip_clearance"] = self.segment_clearance(self.tip.o_n1, self.tip.p_n, self.n)
        return c

    # ------------------------------------------------------------------ close
    def close(self) -> None:
        """Close the Sim if this Problem owns it (safe twice)."""
        if self._own_sim and self.sim is not None:
            self.sim.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ joints
    def start(self) -> np.ndarray:
        """The joints known before any placement.

        Returns
        -------
        numpy.ndarray
            (n+1, 3) with O_0 = 0, O_{n-1} = p_n - l_n a_n (Eq. 4), O_n = p_n; other rows NaN.
        """
        J = np.full((self.n + 1, 3), np.nan)
        J[0] = 0.0
        J[self.n - 1] = self.tip.o_n1
        J[self.n] = self.tip.p_n
        return J

    def with_joint(self, J, section: int, joint) -> np.ndarray:
        """A copy of J with row ``section`` set to ``joint``.

        Parameters
        ----------
        J : array_like
            (n+1, 3) joint rows.
        section : int
            1..n-2.
        joint : array_like
            (3,) O_section.

        Returns
        -------
        numpy.ndarray
            (n+1, 3).
        """
        self._check_section(section)
        out = np.array(J, dtype=float, copy=True)
        out[section] = np.asarray(joint, float)
        return out

    def new_links(self, section: int) -> tuple:
        """Links (1..n) whose both ends are known once ``section`` is placed.

        Parameters
        ----------
        section : int
            1..n-2.

        Returns
        -------
        tuple of int
            (section+1,), and (2, 1) for section 1.
        """
        self._check_section(section)
        return (2, 1) if section == 1 else (section + 1,)

    def _check_section(self, section):
        if isinstance(section, bool) or not isinstance(section, (int, np.integer)) or not 1 <= section <= self.n - 2:
            raise ValueError(f"section: expected an integer in [1, {self.n - 2}], got {section!r}")

    def _p12(self, section, J):
        arr = _rows(J, self.n)
        p1, p2 = arr[section + 1].tolist(), arr[section + 2].tolist()
        if not all(map(math.isfinite, p1 + p2)):
            raise ValueError(f"J: section {section} needs O_{section + 1} and O_{section + 2} placed (finite rows)")
        return tuple(p1), tuple(p2)

    # ------------------------------------------------------------------ placing
    def interval(self, section: int, J) -> geo.Interval:
        """The admissible bend interval of ``section`` given the joints placed so far (Eq. 7-11).

        Parameters
        ----------
        section : int
            1..n-2.
        J : array_like
            (n+1, 3) with O_{section+1}, O_{section+2} placed.

        Returns
        -------
        gsj_env.geometry.Interval
            ``.ok`` False: a dead end; ``.theta_lo/.theta_hi`` (rad), ``.lv_lo/.lv_hi``.
        """
        self._check_section(section)
        p1, p2 = self._p12(section, J)
        return self.consts.interval(section, p1, p2)

    @staticmethod
    def _action(action):
        try:
            a = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"action: expected 3 numbers (l_v, l_O, branch) in [-1, 1], got {action!r}") from None
        if a.shape != (3,):
            raise ValueError(f"action: expected 3 numbers (l_v, l_O, branch) in [-1, 1], got shape {a.shape}")
        a0, a1, a2 = a.tolist()
        if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)):
            raise ValueError("action: expected finite numbers, found NaN or inf")
        clipped = abs(a0) > 1.0 or abs(a1) > 1.0 or abs(a2) > 1.0
        return min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0), clipped

    def _make(self, section, iv, res, clipped):
        joint, theta, phi, branch = res
        x, y, z = joint
        p2 = self._p2_of(iv)
        lv = math.sqrt((x - p2[0]) ** 2 + (y - p2[1]) ** 2 + (z - p2[2]) ** 2)
        lO = math.sqrt(x * x + y * y + z * z)
        return Placement(section, True, np.array(joint), lv, lO, branch, theta, True, clipped)

    @staticmethod
    def _p2_of(iv):
        (e1x, e1y, e1z) = iv.frame[0]
        p1 = iv.p1
        return (p1[0] - iv.l2 * e1x, p1[1] - iv.l2 * e1y, p1[2] - iv.l2 * e1z)

    def place(self, section: int, J, action) -> Placement:
        """Map an action to O_section (gsj_env.geometry.place).

        Parameters
        ----------
        section : int
            1..n-2.
        J : array_like
            (n+1, 3) with O_{section+1}, O_{section+2} placed.
        action : array_like
            (3,) in [-1, 1]: a[0] the bend (l_v), a[1] the circle angle (l_O), a[2] >= 0 branch True.
            Components outside [-1, 1] are clipped (``clipped`` True); NaN or a wrong shape raise
            ValueError.

        Returns
        -------
        Placement
        """
        a0, a1, a2, clipped = self._action(action)
        iv = self.interval(section, J)
        if not iv.ok:
            return Placement(section, False, np.full(3, np.nan), math.nan, math.nan, a2 >= 0, math.nan, False,
                             clipped, iv.reason)
        return self._make(section, iv, geo.place(iv, a0, a1, a2), clipped)

    def action_for(self, section: int, J, joint):
        """The action that ``place`` maps to ``joint`` (the inverse mapping).

        Parameters
        ----------
        section : int
            1..n-2.
        J : array_like
            (n+1, 3) with O_{section+1}, O_{section+2} placed.
        joint : array_like
            (3,) a candidate O_section. E.g. the witness's actions: ``action_for(i, W, W[i])`` with
            W = world.witness.

        Returns
        -------
        action : numpy.ndarray
            (3,).
        admissible : bool
            Whether ``joint`` lies inside the admissible intervals.
        """
        iv = self.interval(section, J)
        q = np.asarray(joint, float)
        if q.shape != (3,) or not np.all(np.isfinite(q)):
            raise ValueError(f"joint: expected a finite point of shape (3,), got {q.shape}")
        a, ok = geo.action_of(iv, tuple(float(x) for x in q))
        return np.array(a), bool(ok)

    def place_many(self, section: int, J, actions) -> Placements:
        """:meth:`place` for K candidate actions from the same joints (one interval computation).

        Parameters
        ----------
        section : int
            1..n-2.
        J : array_like
            (n+1, 3) with O_{section+1}, O_{section+2} placed.
        actions : array_like
            (K, 3), finite (clipped to [-1, 1] and reported as :meth:`place` does).

        Returns
        -------
        Placements
        """
        try:
            acts = np.asarray(actions, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("actions: expected an array of shape (K, 3)") from None
        if acts.ndim != 2 or acts.shape[1] != 3:
            raise ValueError(f"actions: expected shape (K, 3), got {acts.shape}")
        if not np.all(np.isfinite(acts)):
            raise ValueError("actions: expected finite numbers, found NaN or inf")
        clipped = np.any(np.abs(acts) > 1.0, axis=1)
        acts = np.clip(acts, -1.0, 1.0)
        iv = self.interval(section, J)
        K = len(acts)
        if not iv.ok:
            nan = np.full(K, np.nan)
            return Placements(section, np.zeros(K, bool), np.full((K, 3), np.nan), nan, nan.copy(),
                              acts[:, 2] >= 0, nan.copy(), np.zeros(K, bool), clipped)
        joints, th, br, lv, lO = place_batch(iv, acts, p2=self._p2_of(iv))
        return Placements(section, np.ones(K, bool), joints, lv, lO, br, th, np.ones(K, bool), clipped)

    def place_distances(self, section: int, J, l_v, l_O, branch):
        """O_section from explicit distances (the paper's Eq. 7-9).

        Parameters
        ----------
        section : int
            1..n-2.
        J : array_like
            (n+1, 3) with O_{section+1}, O_{section+2} placed.
        l_v, l_O : float or array_like
            l_{v,section+1} and l_{O,section}, scalars or (K,) (broadcast together); l_O is ignored for
            section 1, where l_O,1 = l_1.
        branch : bool or array_like
            The root of Eq. 9 (booleans or 0/1).

        Returns
        -------
        Placement or Placements
            A Placement for scalars, Placements for arrays. ``ok`` is False where the spheres miss;
            ``admissible`` says whether the point also lies inside the admissible intervals (bend cone,
            Eq. 11 l_O bounds).
        """
        batched = np.ndim(l_v) > 0 or np.ndim(l_O) > 0 or np.ndim(branch) > 0
        try:
            lv = np.atleast_1d(np.asarray(l_v, float))
            lo = np.atleast_1d(np.asarray(l_O, float))
        except (TypeError, ValueError):
            raise ValueError("l_v, l_O: expected numbers or 1-D arrays of distances") from None
        br = np.atleast_1d(np.asarray(branch))
        try:
            lv, lo, br = np.broadcast_arrays(lv, lo, br)
        except ValueError:
            raise ValueError(f"l_v, l_O, branch: shapes {np.shape(l_v)}, {np.shape(l_O)}, {np.shape(branch)} "
                             "do not broadcast") from None
        if lv.ndim != 1:
            raise ValueError("l_v, l_O, branch: expected scalars or 1-D arrays")
        if not (np.all(np.isfinite(lv)) and (section == 1 or np.all(np.isfinite(lo)))):
            raise ValueError("l_v, l_O: expected finite distances")
        if br.dtype != bool:
            if br.dtype.kind not in "iuf" or not np.all((br == 0) | (br == 1)):
                raise ValueError("branch: expected booleans (or 0/1)")
            br = br.astype(bool)
        iv = self.interval(section, J)
        c = self.consts
        K = len(lv)
        target_l = np.full(K, float(c.lengths[0])) if section == 1 else lo
        ok, joints, th = place_distances_batch(iv, lv, target_l, br)
        adm = ok & bool(iv.ok)
        if iv.ok:
            with np.errstate(invalid="ignore"):                # NaN bends where the spheres miss
                adm &= (th >= iv.theta_lo - 1e-9) & (th <= iv.theta_hi + 1e-9)
        if section > 1:
            adm &= (target_l >= c.lO_min[section] - 1e-9) & (target_l <= c.lO_max[section] + 1e-9)
        lO_out = np.where(ok, np.linalg.norm(joints, axis=1), np.nan)
        pl = Placements(section, ok, joints, np.where(ok, lv, np.nan), lO_out, br.copy(), th, adm,
                        np.zeros(K, bool))
        return pl if batched else pl[0]

    # ------------------------------------------------------------------ clearance
    def segment_clearance(self, a, b, link: int) -> float:
        """Clearance of link ``link`` placed from ``a`` to ``b``, counted in ``query_count``: the hot path
        of the environments and planners (no validation).

        Parameters
        ----------
        a, b : sequence of float
            3-sequences of Python floats, O_{link-1} and O_link (base frame).
        link : int
            1..n: selects the capsule of length l_link (the points are not checked to be l_link apart).

        Returns
        -------
        float
            gsj_env.sim.Sim.segment_clearance (capped at the margin; <= COLLISION_TOL collides).
        """
        self.sim.activate(self.slot)
        self.query_count += 1
        return self.sim.segment_clearance(a, b, self.consts.lengths[link - 1])

    def link_clearance(self, a, b) -> float:
        """Clearance (float) of the link capsule around the segment a -> b, two (3,) finite points (its
        length |b - a|; one query, counted; validated)."""
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        if a.shape != (3,) or b.shape != (3,) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise ValueError("a, b: expected two finite points of shape (3,)")
        self.sim.activate(self.slot)
        self.query_count += 1
        return self.sim.segment_clearance(a.tolist(), b.tolist())

    def _segments(self, A, B):
        A = np.asarray(A, float)
        B = np.asarray(B, float)
        if A.ndim != 2 or A.shape[1] != 3 or A.shape != B.shape:
            raise ValueError(f"A, B: expected two arrays of shape (K, 3), got {A.shape} and {B.shape}")
        if not (np.isfinite(A).all() and np.isfinite(B).all()):
            raise ValueError("A, B: expected finite points")
        self.sim.activate(self.slot)
        self.query_count += len(A)
        return A, B

    def links_clearance(self, A, B, bound: float | None = None) -> np.ndarray:
        """Clearance of K segments A[k] -> B[k] (K queries, counted).

        Parameters
        ----------
        A, B : array_like
            (K, 3) finite points each.
        bound : float, optional
            > COLLISION_TOL: clearances above it reported as it (cheaper; Sim.segment_clearance).

        Returns
        -------
        numpy.ndarray
            (K,).
        """
        if bound is not None and not (isinstance(bound, (int, float)) and COLLISION_TOL < bound):
            raise ValueError(f"bound: expected a number above COLLISION_TOL ({COLLISION_TOL}), got {bound!r}")
        A, B = self._segments(A, B)
        return self.sim.segments_clearance(A, B, bound)

    def links_collide(self, A, B) -> np.ndarray:
        """(K,) bool: ``links_clearance(A, B) <= COLLISION_TOL``, cheaper (gsj_env.sim.Sim.segment_collides;
        K queries, counted; A, B as :meth:`links_clearance`)."""
        A, B = self._segments(A, B)
        return self.sim.segments_collide(A, B)

    def check(self, J) -> Check:
        """Per-link clearance of a complete configuration (n queries, counted).

        Parameters
        ----------
        J : array_like
            (n+1, 3) joint centres, every row finite.

        Returns
        -------
        gsj_env.sim.Check
        """
        arr = _rows(J, self.n)
        self.sim.activate(self.slot)
        self.query_count += self.n
        return self.sim.check(arr)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, J) -> Evaluation:
        """Angles (Eq. 17-19, 6), joint box, roll, target, and pybullet clearance of every link of a
        complete configuration (n queries).

        Parameters
        ----------
        J : array_like
            (n+1, 3); ValueError unless every row is placed, O_0 = 0 and consecutive centres are the
            chain's link lengths apart (1e-6 relative).

        Returns
        -------
        Evaluation
        """
        arr = _rows(J, self.n)
        if not np.all(np.isfinite(arr)):
            raise ValueError("J: expected a complete configuration (every joint placed), found NaN rows")
        scale = max(1.0, self.consts.reach)
        if np.abs(arr[0]).max() > 1e-6 * scale:
            raise ValueError("J: expected O_0 (row 0) at the base origin")
        seg = np.linalg.norm(np.diff(arr, axis=0), axis=1)
        if np.abs(seg - self.chain.lengths).max() > 1e-6 * scale:
            raise ValueError("J: consecutive joint centres must be the chain's link lengths apart")
        chk = self.check(arr)
        return self.evaluate_rows(arr.tolist(), chk.clearance)

    def evaluate_rows(self, rows, clearance) -> Evaluation:
        """The verdict of :meth:`evaluate` on a complete configuration whose link clearances are already
        measured: no query (the environments' last step; unvalidated).

        Parameters
        ----------
        rows : sequence of sequence of float
            n+1 joint centres O_0..O_n as (x, y, z) Python floats, every row placed.
        clearance : sequence of float or numpy.ndarray
            (n,) the clearance of every link (as measured by :meth:`segment_clearance`).

        Returns
        -------
        Evaluation
        """
        c = self.consts
        n = self.n
        beta, gamma, r, p = geo.angles_of_rows(chain_params(self.chain), rows)       # Eq. 17-19, 6 (compiled)
        excess = 0.0
        for k in range(n):
            excess = max(excess, beta[k] - c.beta_hi[k], c.beta_lo[k] - beta[k], gamma[k] - c.gamma_hi[k],
                         c.gamma_lo[k] - gamma[k])
        within = excess <= LIMIT_TOL
        tip = self.tip
        pn, an, nt = tip.p_n, tip.a_n, tip.n_n
        pos_err = math.sqrt((p[0] - pn[0]) ** 2 + (p[1] - pn[1]) ** 2 + (p[2] - pn[2]) ** 2)
        ar = (r[0][2], r[1][2], r[2][2])
        app_err = math.sqrt((ar[0] - an[0]) ** 2 + (ar[1] - an[1]) ** 2 + (ar[2] - an[2]) ** 2)
        nr = (r[0][0], r[1][0], r[2][0])
        cx, cy, cz = nr[1] * nt[2] - nr[2] * nt[1], nr[2] * nt[0] - nr[0] * nt[2], nr[0] * nt[1] - nr[1] * nt[0]
        roll = math.atan2(cx * an[0] + cy * an[1] + cz * an[2], nr[0] * nt[0] + nr[1] * nt[1] + nr[2] * nt[2])
        dist, br = _distances(rows, n)
        # the minimum in Python floats (numpy's min of n values costs ~2 us; the same value: NaN if any)
        cl_list = clearance.tolist() if isinstance(clearance, np.ndarray) else [float(x) for x in clearance]
        mc = math.nan if any(x != x for x in cl_list) else min(cl_list)
        cl = np.array(cl_list)
        free = mc > COLLISION_TOL
        met = pos_err <= POSITION_TOL * max(1.0, c.reach) and app_err <= APPROACH_TOL
        return Evaluation(met and free and within, True, met, free, within, np.array(beta),
                          np.array(gamma), np.array(dist), np.array(br), np.array(rows), cl, mc, roll, pos_err,
                          app_err, max(0.0, excess))

    def evaluate_distances(self, distances, branches) -> Evaluation:
        """gsj_core.solve for this target, then the checks of :meth:`evaluate`.

        Parameters
        ----------
        distances : array_like
            (2n-5,) the paper's distances (Eq. 10 order).
        branches : array_like
            (n-2,) bool, the branch of every section (Eq. 9).

        Returns
        -------
        Evaluation
            ``complete`` False (every other field NaN / False) for distances whose spheres miss.
        """
        sol = solve(self.chain, self.target, distances, branches)
        if np.ndim(sol.feasible) != 0:
            raise ValueError("distances, branches: expected one configuration (shapes (2n-5,), (n-2,))")
        if not bool(sol.feasible):
            n = self.n
            nan = np.full(n, np.nan)
            return Evaluation(False, False, False, False, False, nan, nan.copy(), np.asarray(distances, float),
                              np.asarray(branches, bool), np.full((n + 1, 3), np.nan), nan.copy(), math.nan,
                              math.nan, math.nan, math.nan, math.nan)
        return self.evaluate(sol.joints)

    # ------------------------------------------------------------------ sensing
    def observe(self, section: int, J, spec=None) -> np.ndarray:
        """The TunnelReach observation of a state: exactly what gsj/TunnelReach-v0 returns there
        (gsj_env.observation, version OBS_VERSION). It casts rays (counted in ``ray_count``) but makes no
        collision query.

        Parameters
        ----------
        section : int
            The section about to be placed, 1..n-2.
        J : array_like
            (n+1, 3) the joints placed so far (NaN rows elsewhere).
        spec : gsj_env.observation.ReachObservation or gsj_env.observation.ArmObservation, optional
            The layout (default: this chain's in the default layout OBS_VERSION, built once).

        Returns
        -------
        numpy.ndarray
            float32.
        """
        self._check_section(section)
        if spec is None:
            spec = self._obs_spec
            if spec is None:
                from .observation import OBS_VERSION, layout
                spec = self._obs_spec = layout(OBS_VERSION, self.consts)
        return spec.build(self, section, _rows(J, self.n).tolist())

    def rays(self, origins, ends) -> list:
        """Hit fractions of rays origin -> end in this Problem's world (gsj_env.sim.Sim.rays), counted
        in ``ray_count``.

        Parameters
        ----------
        origins, ends : sequence of sequence of float
            Equally many 3-sequences (base frame).

        Returns
        -------
        list of float
        """
        self.sim.activate(self.slot)
        self.ray_count += len(origins)
        return self.sim.rays(origins, ends)

    def reset_counts(self) -> None:
        """Set ``query_count`` and ``ray_count`` to 0."""
        self.query_count = 0
        self.ray_count = 0


def _distances(rows, n):
    """distances (paper order) and branches of complete joint rows (floats)."""
    dist, br = [], []
    for i in range(n - 2, 0, -1):
        l_v, l_O, branch = geo.section_distances(rows[i], rows[i + 1], rows[i + 2])
        dist.append(l_v)
        if i > 1:
            dist.append(l_O)
        br.append(branch)
    return dist, br
