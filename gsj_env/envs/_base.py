"""What both environments share: where the worlds come from, the pybullet client, rendering, closing.

World sources (keyword arguments, at most one of ``world`` / ``suite``; otherwise ``family``):

* ``world``: a :class:`gsj_env.worlds.World`, or a path to a user .obj / .urdf (then ``target``, a 4x4
  tip pose, is required). ``target`` also replaces the target of a World.
* ``suite``: a suite name (gsj_env.worlds.suite / path_suite). Each reset picks a world uniformly with
  the env's ``np_random`` (``suite_order="random"``), or in order starting at 0 after every seeded reset
  (``"cycle"``); ``reset(options={"index": k})`` picks world k.
* ``family`` (default "train"): training worlds. The env keeps a pool of ``pool_size`` world indices
  drawn from its seed (split "train": never a held-out world); each reset picks one with ``np_random``;
  worlds are built the first time they are picked and kept in the env's pybullet client; every
  ``refresh_every`` episodes a new pool is drawn (endless variety; pybullet is reset when too many
  worlds are loaded, since it frees collision shapes only on resetSimulation).
* ``arms`` (training families only): a distribution of arms (``"mixed"``, a dict of ranges or a
  :class:`gsj_env.arms.ArmSampler`). Every new pool also draws a new arm from the pool's generator; the
  pool's worlds are built around witnesses of that arm and the env's Sim is rebuilt for it (its capsules
  are the arm's), so ``env.unwrapped.chain`` changes at such resets. Only for a layout whose size does not
  depend on n (TunnelReach's observation version 2).

Randomness comes only from ``np_random`` (seeded by ``reset(seed=...)``) and explicit world seeds:
``reset(seed=s)`` gives the same episode.
"""

from __future__ import annotations

import math
import os

import numpy as np
import gymnasium as gym

from gsj_core import Chain

from .. import worlds as W
from ..arms import arm_sampler
from ..observation import OBS_VERSION
from ..problem import ChainConstants, Problem
from ..sim import Check, Sim

__all__ = ["TunnelEnvBase"]

#: the env's default query margin: the reward needs clearances up to its clearance_ref (0.05) only, and
#: the query cost grows with the margin (gsj_env.sim)
ENV_MARGIN = 0.05


def parse_action(action, size: int) -> tuple:
    """The ``size`` components of ``action`` as Python floats, or why it is invalid.

    A float32/float64 ndarray of the right shape takes a fast path; ``tolist()`` gives the same floats
    as ``float(np.float64(x))``.

    Parameters
    ----------
    action : array_like
        What the agent passed to ``step``.
    size : int
        The action's expected length.

    Returns
    -------
    tuple
        ``(values, None)`` (a list of float) for a finite numeric action of shape ``(size,)``, else
        ``(None, reason)`` (not numeric / wrong shape / NaN or inf).
    """
    if type(action) is np.ndarray and action.shape == (size,) and action.dtype.char in "fd":
        values = action.tolist()
    else:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            return None, f"not numeric ({type(action).__name__})"
        if a.shape != (size,):
            return None, f"expected shape ({size},), got {a.shape}"
        values = a.tolist()
    for v in values:
        if not math.isfinite(v):
            return None, "NaN or inf"
    return values, None


def clip_action(values) -> tuple:
    """``values`` clipped to [-1, 1]: the env reports clipping in ``info``, it never clips silently.

    Parameters
    ----------
    values : list of float

    Returns
    -------
    tuple
        (the clipped list, whether anything was clipped, the largest excess over 1 (0.0 if none)).
    """
    excess = max(abs(v) for v in values) - 1.0
    if excess > 0.0:
        return [-1.0 if v < -1.0 else (1.0 if v > 1.0 else v) for v in values], True, excess
    return values, False, 0.0


def reward_weights(defaults: dict, reward: dict | None, positive: tuple = ()) -> dict:
    """``defaults`` updated by the user's ``reward`` dict (the ``reward=`` kwarg of both envs).

    Parameters
    ----------
    defaults : dict of str to float
        The env's default weights (their keys are the only terms allowed).
    reward : dict of str to float or None
        The user's weights; unknown terms and non-finite values raise ValueError.
    positive : tuple of str
        Terms that must be > 0 (reference scales).

    Returns
    -------
    dict of str to float
    """
    weights = dict(defaults)
    if reward is not None:
        if not isinstance(reward, dict):
            raise ValueError(f"reward: expected a dict of weights, got {type(reward).__name__}")
        for k, v in reward.items():
            if k not in defaults:
                raise ValueError(f"reward: unknown term {k!r} (expected some of {sorted(defaults)})")
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"reward[{k!r}]: expected a finite number, got {v!r}")
        weights.update(reward)
    for k in positive:
        if weights[k] <= 0:
            raise ValueError(f"reward[{k!r}]: expected > 0")
    return weights


class TunnelEnvBase(gym.Env):
    """Base of TunnelReach / TunnelPath (not registered): the worlds (module doc), one Sim, rendering.

    The env composes a :class:`gsj_env.problem.Problem` per world (sharing the env's
    :class:`gsj_env.sim.Sim`) and never calls pybullet itself.

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        Default: the world's chain, else ``Chain.paper()``.
    world : gsj_env.worlds.World or str or os.PathLike, optional
        One fixed world, or a user .obj / .urdf file (then ``target`` is required).
    target : array_like, optional
        (4, 4) tip pose replacing the world's.
    suite : str, optional
        A suite name (gsj_env.worlds.SUITES, or PATH_SUITES for the path env).
    family : str
        The training family when neither ``world`` nor ``suite`` is given (gsj_env.worlds.FAMILIES).
    render_mode : {None, "rgb_array", "human"}
    margin : float
        The clearance query margin (default ENV_MARGIN).
    pool_size, refresh_every : int
        The training pool: worlds per pool, episodes before a new pool is drawn.
    suite_order : {"random", "cycle"}
    render_size : tuple of int
        (width, height) of ``render()`` in pixels, each in [16, 4096].
    arms : str or dict or gsj_env.arms.ArmSampler, optional
        A distribution of arms for the training family (module doc); None: the one ``chain``.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}
    _path_worlds = False
    #: the observation layout's version (gsj_env.observation; TunnelReach sets its own per instance)
    obs_version = OBS_VERSION

    def __init__(self, chain: Chain | None = None, world=None, target=None, suite: str | None = None,
                 family: str = "train", render_mode: str | None = None, margin: float = ENV_MARGIN,
                 pool_size: int = 16, refresh_every: int = 4000, suite_order: str = "random",
                 render_size: tuple = (480, 360), arms=None):
        super().__init__()
        self.sim = None              # close() after a failed __init__
        if chain is None:
            chain = world.chain if isinstance(world, W.World) and world.chain is not None else Chain.paper()
        if not isinstance(chain, Chain):
            raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if world is not None and suite is not None:
            raise ValueError("world, suite: give at most one of them")
        for name, v in (("pool_size", pool_size), ("refresh_every", refresh_every)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {v!r}")
        if suite_order not in ("random", "cycle"):
            raise ValueError(f"suite_order: expected 'random' or 'cycle', got {suite_order!r}")
        if (not isinstance(render_size, (tuple, list)) or len(render_size) != 2
                or not all(isinstance(x, (int, np.integer)) and 16 <= x <= 4096 for x in render_size)):
            raise ValueError(f"render_size: expected (width, height) integers in [16, 4096], got {render_size!r}")
        self.arms = None
        if arms is not None:
            if world is not None or suite is not None:
                raise ValueError("arms: only with a training family (not with world or suite)")
            if self._path_worlds:
                raise ValueError("arms: TunnelPath's action size depends on n; only TunnelReach takes arms")
            self.arms = arm_sampler(arms)
        self.chain = chain
        self.consts = ChainConstants.shared(chain)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.pool_size = int(pool_size)
        self.refresh_every = int(refresh_every)
        self.suite_order = suite_order
        self._fixed = None
        self._suite = None
        self.family = None
        if world is not None:
            if isinstance(world, W.World):
                self._fixed = world if target is None else world.with_target(target)
            elif isinstance(world, (str, os.PathLike)):
                if target is None:
                    raise ValueError("target: a 4x4 tip pose is required with a world file")
                self._fixed = W.load_world(world, target, chain)
            else:
                raise ValueError(f"world: expected a gsj_env World or a path to a .obj/.urdf file, got "
                                 f"{type(world).__name__}")
            if self._path_worlds and self._fixed.path is None:
                raise ValueError(f"world: {self._fixed.name!r} has no path of targets (TunnelPath needs one: "
                                 "a world of gsj_env.worlds.path_suite)")
        elif suite is not None:
            self._suite = (W.path_suite if self._path_worlds else W.suite)(suite, chain)
        else:
            if target is not None:
                raise ValueError("target: only with a world (a World or a world file)")
            if family not in W.FAMILIES:
                raise ValueError(f"family: expected one of {sorted(W.FAMILIES)}, got {family!r}")
            self.family = family
        self.margin = margin
        self.sim = Sim(chain, margin, gui=render_mode == "human", visual=render_mode is not None)
        self._problems = {}          # key -> Problem (sharing self.sim)
        self._max_loaded = 2 * self.pool_size + 8 if self._suite is None else max(len(self._suite), 1) + 8
        self._pool = None
        self._pool_rng = None
        self._episodes = 0
        self._cycle = 0
        self.problem = None
        if self._fixed is not None:
            self.problem = self._problem_for(("fixed",), lambda: self._fixed)

    # ------------------------------------------------------------------ worlds
    def _problem_for(self, key, make):
        prob = self._problems.get(key)
        if prob is None:
            if self.sim.n_loaded >= self._max_loaded:
                self.sim.clear()
                self._problems = {}
            world = make()
            prob = Problem(world, self.chain, sim=self.sim, constants=self.consts)
            self._problems[key] = prob
        return prob

    def _start_episode(self, seed, options):
        """The start of both envs' ``reset``: gymnasium's (seeds ``np_random``), then this episode's
        Problem (:meth:`_choose`), kept as ``problem`` and returned."""
        super().reset(seed=seed)
        self.problem = self._choose(seed, options)
        return self.problem

    def _choose(self, seed, options):
        """The Problem of this episode (see the module doc)."""
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options: expected a dict or None, got {type(options).__name__}")
        index = None if options is None else options.get("index")
        if self._fixed is not None:
            return self._problems[("fixed",)]
        if self._suite is not None:
            n = len(self._suite)
            if index is not None:
                if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < n:
                    raise ValueError(f"options['index']: expected an integer in [0, {n - 1}], got {index!r}")
                k = int(index)
            elif self.suite_order == "cycle":
                if seed is not None:
                    self._cycle = 0
                k = self._cycle % n
                self._cycle += 1
            else:
                k = int(self.np_random.integers(n))
            return self._problem_for(("suite", k), lambda: self._suite[k])
        # training family
        if seed is not None or self._pool is None:
            base = int(self.np_random.integers(2 ** 62))
            self._pool_rng = np.random.default_rng(base)
            self._pool = None
            self._episodes = 0
        if self._pool is None or self._episodes >= self.refresh_every:
            if self.arms is not None:
                self._use_chain(self.arms.sample(self._pool_rng))
            self._pool = [int(i) for i in self._pool_rng.integers(0, W.TRAIN_INDEX_RANGE, self.pool_size)]
            self._episodes = 0
        if index is not None:
            if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
                raise ValueError(f"options['index']: expected an integer >= 0 (a training world index), got {index!r}")
            idx = int(index)
        else:
            idx = self._pool[int(self.np_random.integers(self.pool_size))]
        self._episodes += 1
        split = "path-train" if self._path_worlds else "train"
        fam = self.family
        chain = self.chain
        return self._problem_for(("family", fam, idx), lambda: W.generate(fam, idx, split, chain))

    def _use_chain(self, chain: Chain) -> None:
        """Switch the env to another arm (``arms``): its constants, a new Sim (the old one closed, its
        worlds forgotten), then :meth:`_chain_changed` for the subclass's own per-arm state."""
        self.chain = chain
        self.consts = ChainConstants.shared(chain)
        old = self.sim
        old.close()                  # first: pybullet allows one GUI client per process
        self.sim = Sim(chain, self.margin, gui=old.gui, visual=old.visual)
        self._problems = {}
        self.problem = None
        self._chain_changed()

    def _chain_changed(self) -> None:
        """Hook: the subclass rebuilds what depends on the arm (called by :meth:`_use_chain`)."""

    # ------------------------------------------------------------------ public helpers
    def check(self, joints) -> Check:
        """Per-link clearance of a configuration in the current episode's world (n queries).

        Parameters
        ----------
        joints : array_like
            (n+1, 3) joint centres, every row finite.

        Returns
        -------
        gsj_env.sim.Check
        """
        if self.problem is None:
            raise RuntimeError("check: no world yet, call reset() first")
        return self.problem.check(joints)

    @property
    def world(self) -> W.World | None:
        """The current episode's world (None before the first reset)."""
        return None if self.problem is None else self.problem.world

    # ------------------------------------------------------------------ rendering
    def _render_joints(self):
        raise NotImplementedError

    def render(self) -> np.ndarray | None:
        """The current state: an (height, width, 3) uint8 image for "rgb_array", None for "human" (the
        pybullet GUI shows it) or without a render_mode (with a warning)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode (use render_mode='rgb_array' or 'human')")
            return None
        if self.problem is None:
            raise RuntimeError("render: call reset() first")
        if self.sim.closed:
            raise RuntimeError("render: the environment is closed")
        self.sim.activate(self.problem.slot)
        self.sim.pose_arm(self._render_joints(), self.problem.target[:3, 3])
        if self.render_mode == "human":
            return None
        cam = self.problem.world.camera or {}
        eye = np.asarray(cam.get("eye", (0.0, -8.0, 3.0)), float)
        look = np.asarray(cam.get("look_at", (0.0, 0.0, 2.5)), float)
        up = np.asarray(cam.get("up", (0.0, 0.0, 1.0)), float)
        w, h = self.render_size
        return self.sim.camera_image(eye, look, up, w, h)

    def close(self) -> None:
        """Disconnect the env's pybullet client (safe twice)."""
        if self.sim is not None:
            self.sim.close()
        self._problems = {}
        super().close()
