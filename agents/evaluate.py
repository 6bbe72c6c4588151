"""Evaluation of planners on suites of worlds (the library behind ``gsj evaluate`` and ``gsj solve``);
the records, tables and JSON of an evaluation are in :mod:`agents.report`.

    from agents.evaluate import load_suite, run_suite
    from agents.report import summarize
    suite = load_suite("heldout")                       # or "heldout-hard", "paper", a .json suite, a world file
    runs = run_suite(suite.worlds, [make_planner("greedy")], seed=0)
    records = summarize(runs, suite=suite.name, seed=0)  # one dict per method (the JSON records)

Seeds: target t of a suite is solved by every method with the seed ``target_seed(seed, t)`` (a
SeedSequence of (seed, t)), so a target's answer does not depend on ``--limit``, on the order of the
methods or on the other targets, and ``gsj solve --seed`` can reproduce it.

A suite file (JSON) is a small list of worlds, for one arm:

    {"name": "my-suite",
     "arm": "snake8.json",                                                          # optional: an arm file
     "worlds": [
       {"world": "pipe.obj", "target": [x, y, z, ax, ay, az], "name": "pipe"},   # a mesh/URDF and a target
       {"world": "bay.urdf", "pose": [[...], [...], [...], [0, 0, 0, 1]]},           # ... or a full 4x4 pose
       {"family": "train", "seed": 7},                                              # a procedural tunnel
       {"suite": "heldout", "limit": 5},                                            # (part of) a built-in suite
       {"paper": true}                                                              # Section 4.1's world
     ]}

Relative world and arm paths are relative to the suite file. Every world of the suite is built or
loaded for the suite's arm: the file's ``"arm"``, else ``load_suite``'s ``chain`` (``gsj evaluate --arm``;
both given: they must be the same arm), else the paper's 5-joint arm. Targets are tip position and approach vector in
the base frame; see :func:`target_pose` for the roll.
"""

from __future__ import annotations

import json
import math
import os
import threading
from dataclasses import dataclass, field

import numpy as np

from gsj_core import Chain, arm_label
from gsj_env import Problem
from gsj_env import worlds as gsj_worlds
from gsj_env.chainconsts import chain_key
from gsj_env.sim import DEFAULT_MARGIN, Sim

from .errors import ModelMismatch, UserError

__all__ = ["BUILTIN_SUITES", "WORLD_SUFFIXES", "Suite", "Run", "target_pose", "parse_target", "load_suite",
           "load_user_world", "target_seed", "target_sim", "one_blas_thread", "solve_target", "progress_postfix",
           "run_suite", "difficulty_of", "thread_sims", "use_sims"]

#: the suite names gsj_env defines (``gsj_env.worlds.SUITES``)
BUILTIN_SUITES = tuple(gsj_worlds.SUITES)
WORLD_SUFFIXES = tuple(gsj_worlds.MESH_FORMATS) + (".urdf",)

# ------------------------------------------------------------------------------------------ targets
def target_pose(position, approach) -> np.ndarray:
    """A 4x4 tip pose from the tip position p and the approach vector a (base frame).

    The closed form meets p and a only; the roll about a is not controlled (MATH.md), but a pose needs
    n and s. ``gsj_env.worlds.pose_from_approach`` builds it: n is the base x axis made orthogonal to a
    (Gram-Schmidt), or the base y axis when |a_x| >= 0.9 (a within ~25 deg of x); s = a x n. The
    reported ``roll_error`` is measured against this n, so it tells how far the reached roll is from
    that convention, nothing more.

    Parameters
    ----------
    position : array_like
        (3,) tip position p.
    approach : array_like
        (3,) approach vector a (any length > 0; normalised).

    Returns
    -------
    numpy.ndarray
        (4, 4) pose [n s a p].

    Raises
    ------
    ValueError
        For non-finite numbers or a zero approach vector.
    """
    p = np.asarray(position, dtype=float).reshape(3)
    a = np.asarray(approach, dtype=float).reshape(3)
    if not np.all(np.isfinite(p)) or not np.all(np.isfinite(a)):
        raise ValueError("target: expected finite numbers")
    scale = float(np.abs(a).max())
    if scale == 0.0 or scale * float(np.linalg.norm(a / scale)) < 1e-9:
        raise ValueError("target: the approach vector AX AY AZ must not be zero")
    return gsj_worlds.pose_from_approach(p, a / scale)    # scaled first: no overflow for huge components


def parse_target(values, name: str = "--target") -> np.ndarray:
    """Six command-line numbers X Y Z AX AY AZ as a pose (:func:`target_pose`).

    Parameters
    ----------
    values : sequence of str or float
        The six numbers.
    name : str, default "--target"
        The flag, for the error.

    Returns
    -------
    numpy.ndarray
        (4, 4) pose.

    Raises
    ------
    UserError
        Naming ``name``, for a wrong count, non-numbers, NaN/inf or a zero approach vector.
    """
    vals = [v.strip() if isinstance(v, str) else v for v in values] if values is not None else []
    if len(vals) != 6:
        raise UserError(f"{name}: expected 6 numbers X Y Z AX AY AZ (tip position and approach vector), "
                        f"got {len(vals)}")
    nums = []
    for v in vals:
        try:
            nums.append(float(v))
        except (TypeError, ValueError):
            raise UserError(f"{name}: {v!r} is not a number") from None
    if not all(math.isfinite(x) for x in nums):
        raise UserError(f"{name}: expected finite numbers, got {' '.join(map(str, vals))}")
    try:
        return target_pose(nums[:3], nums[3:])
    except ValueError as exc:
        raise UserError(f"{name}: {str(exc).split(': ', 1)[-1]}") from None


# ------------------------------------------------------------------------------------------ suites
@dataclass
class Suite:
    """A named list of worlds, all for one arm.

    ``source`` is how :func:`load_suite` was called (``spec``, ``target``, ``limit``, ``chain``,
    ``arm_file``; file paths made absolute), so that another process can rebuild the same worlds
    (:mod:`agents.parallel`); None for a suite built by hand.

    Attributes
    ----------
    name : str
    worlds : sequence of gsj_env.worlds.World
    chain : gsj_core.Chain or None
        The arm every world is for; None: the paper's arm.
    arm_file : str or None
        The arm file it came from (``--arm`` or the suite file's ``"arm"``).
    """

    name: str
    worlds: list
    chain: Chain | None = None
    arm_file: str | None = None
    source: dict | None = None


def load_user_world(path: str, pose: np.ndarray, name: str = "--world", chain: Chain | None = None):
    """A user's world file (a mesh of gsj_env.worlds.MESH_FORMATS or a .urdf) with a target pose.

    Parameters
    ----------
    path : str
        The world file.
    pose : numpy.ndarray
        (4, 4) target pose.
    name : str, default "--world"
        The flag, for the error.
    chain : gsj_core.Chain, optional
        The arm (``--arm``); None: the paper's arm.

    Returns
    -------
    gsj_env.worlds.World
        Whose ``chain`` is the arm.

    Raises
    ------
    UserError
        One line naming ``name``: a missing, unreadable or malformed file, or a target gsj_env rejects.
    """
    if not isinstance(path, str) or not path:
        raise UserError(f"{name}: expected a path to a mesh ({', '.join(gsj_worlds.MESH_FORMATS)}) or .urdf file")
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in WORLD_SUFFIXES:
        raise UserError(f"{name}: {path!r} is not a world file (a mesh: {', '.join(gsj_worlds.MESH_FORMATS)}; "
                        "or a .urdf)")
    if not os.path.exists(path):
        raise UserError(f"{name}: file not found: {path}")
    if not os.path.isfile(path):
        raise UserError(f"{name}: not a file: {path}")
    try:
        return gsj_worlds.load_world(path, target=pose, chain=chain)
    except FileNotFoundError as exc:
        raise UserError(f"{name}: file not found: {exc.filename or path}") from None
    except (ValueError, OSError, UnicodeDecodeError) as exc:
        msg = _one_line(exc)
        msg = msg[len("world: "):] if msg.startswith("world: ") else msg
        raise UserError(f"{name}: {path}: {msg}") from None
    except Exception as exc:          # pybullet raises bare errors for files it cannot parse
        if type(exc).__module__ == "pybullet" or "pybullet" in type(exc).__name__.lower() or \
                type(exc).__name__ == "error":
            raise UserError(f"{name}: {path}: pybullet could not load it ({_one_line(exc)})") from None
        raise


def _one_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _builtin(name: str, limit=None, chain=None) -> list:
    """A built-in suite (gsj_env builds its worlds lazily: only the first ``limit`` are built here; without a
    limit the lazy sequence itself is returned and worlds are built as the evaluation reaches them)."""
    worlds = gsj_worlds
    if name not in BUILTIN_SUITES:
        raise UserError(f"--suite: unknown suite {name!r}; choose from {', '.join(BUILTIN_SUITES)} "
                        f"or a .json suite / a mesh / a .urdf file")
    try:
        ws = worlds.suite(name, chain)
    except (KeyError, ValueError) as exc:
        raise UserError(f"--suite: unknown suite {name!r} ({_one_line(exc)})") from None
    try:
        ws[0]                                     # built now: a suite not defined for this arm says so here
    except ValueError as exc:
        raise UserError(f"--suite {name}: not available for this arm ({_one_line(exc)})") from None
    return [ws[i] for i in range(min(limit, len(ws)))] if limit is not None else ws


def _suite_arm(data: dict, path: str, chain, arm_file):
    """The arm of a suite file: its ``"arm"`` (relative to the file), checked against ``chain``."""
    if "arm" not in data:
        return chain, arm_file
    spec = data["arm"]
    if not isinstance(spec, str) or not spec:
        raise UserError(f"--suite: {path}: \"arm\": expected the path of an arm file (docs/arms.md)")
    apath = spec if os.path.isabs(spec) else os.path.join(os.path.dirname(os.path.abspath(path)), spec)
    try:
        own = Chain.from_file(apath)
    except ValueError as exc:
        raise UserError(f"--suite: {path}: \"arm\": {_one_line(exc)}") from None
    if chain is not None and not chain.same_as(own):
        raise UserError(f"--suite: {path} is for the arm {spec} ({arm_label(own)}), but --arm gives another "
                        f"({arm_label(chain)})")
    return own, (arm_file if chain is not None else os.path.normpath(os.path.join(os.path.dirname(path), spec)))


def _suite_file(path: str, chain=None, arm_file=None) -> Suite:
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except FileNotFoundError:
        raise UserError(f"--suite: file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"--suite: cannot read {path}: {_one_line(exc)}") from None
    except json.JSONDecodeError as exc:
        raise UserError(f"--suite: {path} is not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if isinstance(data, list):
        data = {"worlds": data}
    if not isinstance(data, dict) or not isinstance(data.get("worlds"), list) or not data["worlds"]:
        raise UserError(f"--suite: {path}: expected an object with a non-empty list \"worlds\" (docs/planners.md)")
    base = os.path.dirname(os.path.abspath(path))
    chain, arm_file = _suite_arm(data, path, chain, arm_file)
    out = []
    for k, entry in enumerate(data["worlds"]):
        where = f"--suite: {path}: worlds[{k}]"
        if not isinstance(entry, dict):
            raise UserError(f"{where}: expected an object, got {type(entry).__name__}")
        if "world" in entry:
            wpath = entry["world"]
            if not isinstance(wpath, str):
                raise UserError(f"{where}.world: expected a path string")
            wpath = wpath if os.path.isabs(wpath) else os.path.join(base, wpath)
            if "pose" in entry:
                try:
                    pose = np.asarray(entry["pose"], dtype=float)
                except (TypeError, ValueError):
                    raise UserError(f"{where}.pose: expected a 4x4 list of numbers") from None
                if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
                    raise UserError(f"{where}.pose: expected a 4x4 list of finite numbers")
            elif "target" in entry:
                t = entry["target"]
                pose = parse_target(t if isinstance(t, list) else [t], name=f"{where}.target")
            else:
                raise UserError(f"{where}: a world file needs \"target\" [x, y, z, ax, ay, az] or \"pose\" (4x4)")
            w = load_user_world(wpath, pose, name=f"{where}.world", chain=chain)
            if entry.get("name"):
                w = _rename(w, str(entry["name"]))
            out.append(w)
        elif "family" in entry:
            seed = entry.get("seed", 0)
            if isinstance(seed, bool) or not isinstance(seed, int):
                raise UserError(f"{where}.seed: expected an integer")
            worlds = gsj_worlds
            try:
                out.append(worlds.generate(str(entry["family"]), seed, chain=chain))
            except (KeyError, ValueError) as exc:
                raise UserError(f"{where}.family: {_one_line(exc)}") from None
        elif "suite" in entry:
            limit = entry.get("limit")
            if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
                raise UserError(f"{where}.limit: expected a positive integer")
            out.extend(_builtin(str(entry["suite"]), limit, chain))
        elif entry.get("paper"):
            try:
                out.append(gsj_worlds.paper_world(chain))
            except ValueError as exc:
                raise UserError(f"{where}.paper: {_one_line(exc)}") from None
        else:
            raise UserError(f"{where}: expected one of the keys \"world\", \"family\", \"suite\", \"paper\"")
    name = data.get("name") or os.path.splitext(os.path.basename(path))[0]
    return Suite(str(name), out, chain, arm_file)


def _rename(world, name: str):
    """``world`` with another name (World is a frozen dataclass)."""
    import dataclasses

    if dataclasses.is_dataclass(world):
        return dataclasses.replace(world, name=name)
    return world


def load_suite(spec: str, target=None, limit: int | None = None, chain: Chain | None = None,
               arm_file: str | None = None) -> Suite:
    """The worlds of a ``--suite``.

    Parameters
    ----------
    spec : str
        A name of :data:`BUILTIN_SUITES`, a .json suite file (module doc) or a world file (a mesh of gsj_env.worlds.MESH_FORMATS or a .urdf).
    target : numpy.ndarray, optional
        (4, 4) pose; required with a world file.
    limit : int, optional
        Keep the first ``limit`` worlds.
    chain : gsj_core.Chain, optional
        The arm (``--arm``): the built-in suites are built around its witnesses, user worlds loaded for
        it. None: the paper's arm, or the suite file's ``"arm"``.
    arm_file : str, optional
        Where ``chain`` came from (kept in :attr:`Suite.arm_file` for the reports).

    Returns
    -------
    Suite

    Raises
    ------
    UserError
        For an unknown suite, a bad file, a world file without ``target``, a bad ``limit``.
    """
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise UserError(f"--limit: expected a positive integer, got {limit!r}")
    if not isinstance(spec, str) or not spec:
        raise UserError("--suite: expected a suite name or a file")
    if chain is not None and not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if spec in BUILTIN_SUITES:
        suite = Suite(spec, _builtin(spec, limit, chain), chain, arm_file)
    else:
        suffix = os.path.splitext(spec)[1].lower()
        if suffix == ".json":
            suite = _suite_file(spec, chain, arm_file)
        elif suffix in WORLD_SUFFIXES:
            if target is None:
                raise UserError(f"--suite {spec}: a world file needs --target X Y Z AX AY AZ")
            suite = Suite(os.path.splitext(os.path.basename(spec))[0],
                          [load_user_world(spec, target, "--suite", chain)], chain, arm_file)
        else:
            raise UserError(f"--suite: unknown suite {spec!r}; choose from {', '.join(BUILTIN_SUITES)} "
                            f"or a .json suite file / .obj / .urdf world")
    if not len(suite.worlds):
        raise UserError(f"--suite {spec}: holds no worlds")
    if limit is not None and len(suite.worlds) > limit:
        suite.worlds = [suite.worlds[i] for i in range(limit)]
    suite.source = {"spec": spec if spec in BUILTIN_SUITES else os.path.abspath(spec),
                    "target": None if target is None else np.asarray(target, dtype=float).tolist(), "limit": limit,
                    "chain": chain, "arm_file": None if arm_file is None else os.path.abspath(arm_file)}
    return suite


# ------------------------------------------------------------------------------------------ runs
def target_seed(seed: int, index: int) -> int:
    """The seed of target ``index`` of a suite evaluated with ``seed`` (the same for every method).

    Parameters
    ----------
    seed : int
        The evaluation's seed.
    index : int
        The target's index in the suite.

    Returns
    -------
    int
        The first word of ``SeedSequence([seed, index])``.
    """
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


def difficulty_of(world) -> float:
    """One number per world for "success against difficulty".

    Parameters
    ----------
    world : gsj_env.worlds.World

    Returns
    -------
    float
        The smallest clearance of the witness (smaller = tighter = harder) from ``world.difficulty``;
        NaN when the world has none (user worlds).
    """
    d = world.difficulty
    for key in ("witness_clearance", "min_clearance", "design_clearance"):
        if key in d and d[key] is not None:
            try:
                return float(d[key])
            except (TypeError, ValueError):
                pass
    return float("nan")


@dataclass
class Run:
    """One target of a suite: its world, index, seed, the arm it was solved for, and the result of each
    method (name -> PlanResult).

    ``world_name`` and ``world_difficulty`` hold the world's name and :func:`difficulty_of` so that a run
    whose world was not kept (``world`` None, e.g. one solved in another process) still reports them.
    """

    index: int
    world: object
    seed: int
    results: dict = field(default_factory=dict)
    chain: Chain | None = None
    world_name: str | None = None
    world_difficulty: float | None = None

    def __post_init__(self):
        if self.world is not None:
            if self.world_name is None:
                self.world_name = self.world.name
            if self.world_difficulty is None:
                self.world_difficulty = difficulty_of(self.world)

    @property
    def name(self) -> str:
        """The world's name (``world-<index>`` when it is not known)."""
        return self.world_name if self.world_name is not None else f"world-{self.index}"

    @property
    def difficulty(self) -> float:
        """The world's :func:`difficulty_of` (NaN when it is not known)."""
        return float("nan") if self.world_difficulty is None else float(self.world_difficulty)


def one_blas_thread():
    """Limit the BLAS libraries loaded in this process (numpy's OpenBLAS) to one thread, from now on or,
    used as a context manager, until its end (threadpoolctl).

    An evaluation solves on one core per process: the planners' matrix products are a policy's
    layers on one observation, too small for a pool of threads, whose spinning cost a one-process
    ``gsj evaluate`` ~3 CPU s of the second core for nothing, and with ``--workers 2`` made the
    processes fight over the cores (benchmarks/README.md). :func:`run_suite`
    and agents.parallel's evaluations run under it; forked processes inherit the limit.

    Returns
    -------
    threadpoolctl.threadpool_limits
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


class _ThreadSims(threading.local):
    """Each thread's Sims, one per arm (:func:`target_sim`)."""

    def __init__(self):
        self.by_arm = {}


_SIMS = _ThreadSims()


def thread_sims() -> dict:
    """This thread's Sims (:func:`target_sim`), one per arm, to hand to a thread that solves in its place
    (:func:`use_sims`).

    Returns
    -------
    dict
    """
    return _SIMS.by_arm


def use_sims(sims: dict) -> None:
    """Solve this thread's targets in another thread's Sims (its :func:`thread_sims`; that thread must not
    solve meanwhile): the thread that solves beside parallel workers, while the one that started it only
    hands out targets, uses its Sims instead of opening a pybullet client of its own.

    Parameters
    ----------
    sims : dict
        From :func:`thread_sims`.
    """
    _SIMS.by_arm = sims


def target_sim(chain: Chain) -> Sim:
    """The Sim the targets of this thread are solved in, for ``chain``: built once, emptied for every
    target (``Sim.clear``: resetSimulation, the capsules rebuilt), since a pybullet client of its own per
    target cost 2-13 ms to connect and disconnect (benchmarks/bench_boxes.py), as much as a target takes
    to solve.

    Parameters
    ----------
    chain : gsj_core.Chain

    Returns
    -------
    gsj_env.sim.Sim
        With no world loaded (the last target's world stays loaded, and its memory held, until the
        thread's next target or its end).
    """
    key = chain_key(chain)
    sim = _SIMS.by_arm.get(key)
    if sim is None or sim.closed:
        sim = _SIMS.by_arm[key] = Sim(chain, DEFAULT_MARGIN)
    else:
        sim.clear()
    return sim


def solve_target(worlds, index: int, planners, seed: int = 0, chain=None, keep_world: bool = True) -> Run:
    """Solve target ``index`` of ``worlds`` with every planner (one Problem shared by them, in this thread's
    Sim for the arm: :func:`target_sim`).

    Parameters
    ----------
    worlds : sequence of gsj_env.worlds.World
    index : int
    planners : list of agents.planners.Planner
    seed : int, default 0
        The evaluation's seed; the target is solved with :func:`target_seed` (seed, index).
    chain : gsj_core.Chain, optional
        Default the world's (or the paper's) arm.
    keep_world : bool, default True
        Keep the world in the :class:`Run` (its name and difficulty are kept either way).

    Returns
    -------
    Run

    Raises
    ------
    UserError
        When a learned planner's model does not match the environment.
    """
    world = worlds[index]                     # built-in suites build their worlds on demand
    run = Run(index, world, target_seed(seed, index))
    arm = chain if chain is not None else world.arm
    with Problem(world, arm, sim=target_sim(arm)) as problem:
        run.chain = problem.chain
        for planner in planners:
            try:
                run.results[planner.name] = planner.plan(problem, seed=run.seed)
            except ModelMismatch as exc:
                raise UserError(f"method {planner.name!r}: the model does not match the environment: {exc}") \
                    from None
    if not keep_world:
        run.world = None
    return run


def progress_postfix(runs, names) -> str:
    """The progress bar's text: each method's success rate so far (``greedy 40% oracle 90%``).

    Parameters
    ----------
    runs : list of Run
    names : list of str
        The methods' labels.

    Returns
    -------
    str
    """
    done = {k: sum(r.results[k].success for r in runs) for k in names}
    return " ".join(f"{k} {100 * v / max(len(runs), 1):.0f}%" for k, v in done.items())


def run_suite(worlds, planners, seed: int = 0, chain=None, progress: bool = True, desc: str = "targets",
             keep_worlds: bool = True) -> list:
    """Solve every world with every planner, in this process (:mod:`agents.parallel` for more).

    One pybullet Problem per world, shared by the methods (their counters read per method):
    :func:`solve_target` per world.

    Parameters
    ----------
    worlds : sequence of gsj_env.worlds.World
        Indexed lazily (built-in suites build their worlds on demand).
    planners : list of agents.planners.Planner
    seed : int, default 0
        Target t is solved with :func:`target_seed` (seed, t).
    chain : gsj_core.Chain, optional
        Default the world's (or the paper's) arm.
    progress : bool, default True
        A tqdm bar over the targets (stderr).
    desc : str, default "targets"
        The bar's label.
    keep_worlds : bool, default True
        Keep each world in its :class:`Run` (pictures need them).

    Returns
    -------
    list of Run

    Raises
    ------
    UserError
        When a learned planner's model does not match the environment.
    """
    from .console import progress_bar

    runs = []
    bar = progress_bar(total=len(worlds), desc=desc, unit="target", disable=not progress, leave=False, dynamic_ncols=True)
    with one_blas_thread():
        for index in range(len(worlds)):
            runs.append(solve_target(worlds, index, planners, seed, chain, keep_worlds))
            bar.update(1)
            if progress:
                bar.set_postfix_str(progress_postfix(runs, [p.name for p in planners]), refresh=False)
    bar.close()
    return runs
