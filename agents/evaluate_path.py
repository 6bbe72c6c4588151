"""Path suites through path planners (the library behind ``gsj evaluate --env path``).

    from agents.evaluate_path import load_path_suite, run_path_suite
    from agents.paths import build_path_planners
    suite = load_path_suite("heldout")
    runs = run_path_suite(suite.worlds, build_path_planners("continuation,policy-search"), seed=0)

A path suite is a list of worlds each with a path of W target poses (``World.path``): the built-in
``gsj_env.worlds.PATH_SUITES`` (``heldout``, ``heldout-hard``, ``paper``, ``validation``,
``validation-hard``) or a JSON file (:data:`PATH_SUITE_FILE_DOC`). Every method follows every path in one
pybullet Problem per world (:meth:`agents.paths.base.PathPlanner.follow`, which verifies every waypoint);
path k is followed with the seed :func:`agents.evaluate.target_seed` (seed, k), whatever the process
(``workers``): the answers do not depend on how the paths are spread over processes.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import queue
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from gsj_core import Chain
from gsj_env import Problem
from gsj_env.worlds import PATH_SUITES, load_world, path_suite

from .errors import ModelMismatch, UserError
from .evaluate import difficulty_of, target_seed
from .pathfile import MIN_WAYPOINTS, check_waypoints, path_poses, read_path
from .runs import interrupt_as_event, worker_signals

__all__ = ["PathSuite", "PathRun", "load_path_suite", "follow_path", "run_path_suite", "run_path_suite_parallel",
           "DEFAULT_PATH_METHODS", "PATH_SUITE_FILE_DOC"]

#: the methods of ``gsj evaluate --env path`` when ``--methods`` is not given
DEFAULT_PATH_METHODS = "independent,continuation,policy,policy-search"

#: the format of a path-suite file (``--suite FILE.json`` with ``--env path``)
PATH_SUITE_FILE_DOC = """{"name": "my paths", "paths": [{"world": "pipe.obj", "path": "pipe_path.json"},
                               {"world": "pipe.obj", "waypoints": [[x, y, z, ax, ay, az], ...]}]}
(file names relative to the suite file; "path" a path file of gsj follow, agents.pathfile)"""


@dataclass
class PathSuite:
    """A named list of worlds with paths, all for one arm.

    Attributes
    ----------
    name : str
    worlds : sequence of gsj_env.worlds.World
        Each with ``path`` (W, 4, 4).
    chain : gsj_core.Chain or None
        The arm (None: the paper's).
    source : dict
        How :func:`load_path_suite` was called (``spec`` made absolute for a file, ``limit``, ``chain``):
        worker processes rebuild the suite from it.
    """

    name: str
    worlds: list
    chain: Chain | None = None
    source: dict = field(default_factory=dict)


class _Limited:
    """The first ``limit`` worlds of a lazily built suite."""

    def __init__(self, worlds, limit):
        self.worlds, self.n = worlds, min(len(worlds), limit)

    def __len__(self):
        return self.n

    def __getitem__(self, k):
        if not 0 <= k < self.n:
            raise IndexError(k)
        return self.worlds[k]


def load_path_suite(spec: str, limit: int | None = None, chain: Chain | None = None) -> PathSuite:
    """A built-in path suite by name, or a path-suite file.

    Parameters
    ----------
    spec : str
        A key of ``gsj_env.worlds.PATH_SUITES`` or a ``.json`` file (:data:`PATH_SUITE_FILE_DOC`).
    limit : int, optional
        The first ``limit`` paths only.
    chain : gsj_core.Chain, optional
        The arm (built-in suites are built around witnesses of it; default the paper's).

    Returns
    -------
    PathSuite

    Raises
    ------
    UserError
        ``--suite: ...`` for an unknown name, a missing or malformed file (naming the entry), a bad path
        file or world file.
    """
    if spec in PATH_SUITES:
        worlds = path_suite(spec, chain)
        source = {"spec": spec, "limit": limit, "chain": chain}
        name = spec
    elif isinstance(spec, str) and spec.lower().endswith(".json"):
        name, worlds = _suite_file(spec, chain)
        source = {"spec": os.path.abspath(spec), "limit": limit, "chain": chain}
    else:
        raise UserError(f"--suite: expected one of {', '.join(PATH_SUITES)} or a .json path-suite file "
                        f"(with --env path), got {spec!r}")
    if limit is not None:
        worlds = _Limited(worlds, int(limit))
    return PathSuite(name, worlds, chain, source)


def _suite_file(path: str, chain):
    if not os.path.isfile(path):
        raise UserError(f"--suite: no such file: {path}")
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"--suite {path}: not a JSON path-suite file ({exc})") from None
    entries = data.get("paths") if isinstance(data, dict) else None
    if not isinstance(entries, list) or not entries:
        raise UserError(f"--suite {path}: expected an object with a non-empty list \"paths\": {PATH_SUITE_FILE_DOC}")
    base = os.path.dirname(os.path.abspath(path))
    worlds = []
    for k, e in enumerate(entries):
        where = f"--suite {path}: paths[{k}]"
        if not isinstance(e, dict) or not isinstance(e.get("world"), str):
            raise UserError(f"{where}: expected an object with \"world\" (a mesh or URDF file)")
        if ("path" in e) == ("waypoints" in e):
            raise UserError(f"{where}: expected exactly one of \"path\" (a path file) and \"waypoints\"")
        if "path" in e:
            if not isinstance(e["path"], str):
                raise UserError(f"{where}: \"path\" must be a file name")
            rows = read_path(os.path.join(base, e["path"]), name=f"{where} path")
        else:
            rows = check_waypoints(e["waypoints"], where)
            if len(rows) < MIN_WAYPOINTS:
                raise UserError(f"{where}: expected at least {MIN_WAYPOINTS} waypoints, got {len(rows)}")
        poses = path_poses(rows)
        wfile = os.path.join(base, e["world"])
        try:
            world = load_world(wfile, poses[0], chain, name=e.get("name") or f"{os.path.basename(wfile)}#{k}")
        except (OSError, ValueError) as exc:
            raise UserError(f"{where}: world {e['world']}: {exc}") from None
        worlds.append(replace(world, path=poses))
    return str(data.get("name") or os.path.splitext(os.path.basename(path))[0]), worlds


@dataclass
class PathRun:
    """One path of a suite: its index, seed, world name and difficulty, the arm, and each method's
    :class:`agents.paths.base.PathResult` (name -> result)."""

    index: int
    seed: int
    world_name: str
    difficulty: float
    results: dict = field(default_factory=dict)
    chain: Chain | None = None
    world: object = None


def follow_path(worlds, index: int, planners, seed: int = 0, keep_world: bool = False) -> PathRun:
    """Follow path ``index`` of ``worlds`` with every planner (one Problem shared by them).

    Parameters
    ----------
    worlds : sequence of gsj_env.worlds.World
    index : int
    planners : list of agents.paths.PathPlanner
    seed : int, default 0
        The evaluation's seed; the path is followed with :func:`agents.evaluate.target_seed` (seed, index).
    keep_world : bool, default False

    Returns
    -------
    PathRun

    Raises
    ------
    UserError
        When a learned planner's model does not match the problem.
    """
    world = worlds[index]
    run = PathRun(index, target_seed(seed, index), world.name, difficulty_of(world),
                  world=world if keep_world else None)
    with Problem(world) as problem:
        run.chain = problem.chain
        for planner in planners:
            try:
                run.results[planner.name] = planner.follow(problem, world.path, seed=run.seed)
            except ModelMismatch as exc:
                raise UserError(f"method {planner.name!r}: the model does not match the environment: {exc}") from None
    return run


def _postfix(runs, names):
    return " ".join(f"{k} {100 * np.mean([r.results[k].followed() for r in runs]):.0f}%" for k in names)


def run_path_suite(worlds, planners, seed: int = 0, progress: bool = True, desc: str = "paths",
                   keep_worlds: bool = False) -> list:
    """Follow every path with every planner, in this process.

    Parameters
    ----------
    worlds : sequence of gsj_env.worlds.World
    planners : list of agents.paths.PathPlanner
    seed : int, default 0
    progress : bool, default True
        A tqdm bar (stderr) with each method's followed rate so far.
    desc : str, default "paths"
    keep_worlds : bool, default False

    Returns
    -------
    list of PathRun
    """
    from .console import progress_bar
    from .evaluate import one_blas_thread

    runs = []
    bar = progress_bar(total=len(worlds), desc=desc, unit="path", disable=not progress, leave=False, dynamic_ncols=True)
    with one_blas_thread():                  # the networks' small products gain nothing from BLAS threads
        for index in range(len(worlds)):
            runs.append(follow_path(worlds, index, planners, seed, keep_worlds))
            bar.update(1)
            if progress:
                bar.set_postfix_str(_postfix(runs, [p.name for p in planners]), refresh=False)
    bar.close()
    return runs


# one (suite, planners, seed) per worker process (set by the pool's initializer, or inherited by a fork)
_WORKER = None


def _init_worker(source, methods, model, seed):
    global _WORKER
    from .evaluate import one_blas_thread
    from .paths import build_path_planners

    worker_signals()
    one_blas_thread()                        # numpy is loaded already: the environment variables come too late
    suite = load_path_suite(source["spec"], source["limit"], source["chain"])
    _WORKER = (suite, build_path_planners(methods, model), int(seed))


def _follow_in_worker(index):
    suite, planners, seed = _WORKER
    return follow_path(suite.worlds, index, planners, seed)


def run_path_suite_parallel(suite: PathSuite, methods: str, model: str | None = None, seed: int = 0,
                            workers: int = 2, progress: bool = True, desc: str = "paths",
                            start_method: str | None = None) -> list:
    """:func:`run_path_suite` over ``workers`` local processes, with the same answers (only the decision
    times differ). Each worker rebuilds the suite from ``suite.source`` and the planners from the
    ``--methods`` text once, then follows the paths it is handed as it frees up; forked workers (Linux, this
    process running no other thread: :func:`agents.start_method.default_start_method`) start holding this
    process' suite and planners instead. An interrupt (Ctrl-C) or a failure stops the workers at once: the
    paths in progress are not waited for.

    Parameters
    ----------
    suite : PathSuite
    methods : str
        The ``--methods`` text (:func:`agents.paths.build_path_planners`).
    model : str, optional
        The ``--model`` path (made absolute for the workers).
    seed : int, default 0
    workers : int, default 2
    progress : bool, default True
    desc : str, default "paths"
    start_method : {"spawn", "forkserver", "fork"}, optional
        Default :func:`agents.start_method.default_start_method` (which says why where Linux spawns).

    Returns
    -------
    list of PathRun
        Sorted by index.

    Raises
    ------
    UserError
        For ``workers`` < 1 and what the workers raise.
    """
    global _WORKER
    from .console import progress_bar
    from .evaluate import one_blas_thread
    from .start_method import start_method_for
    from .paths import build_path_planners

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise UserError(f"--workers: expected a positive integer, got {workers!r}")
    start_method = start_method_for(start_method, say=True)
    model = os.path.abspath(model) if model else model
    planners = build_path_planners(methods, model)                          # fails here, not in a worker
    names = [p.name for p in planners]
    n = len(suite.worlds)
    runs = []
    bar = progress_bar(total=n, desc=desc, unit="path", disable=not progress, leave=False, dynamic_ncols=True)
    ctx = multiprocessing.get_context(start_method)
    before = set(multiprocessing.active_children())
    kept = _WORKER
    if start_method == "fork":               # they fork at the first submit, holding these and one BLAS thread
        _WORKER, init = (suite, planners, int(seed)), {"initializer": worker_signals}
    else:
        init = {"initializer": _init_worker, "initargs": (suite.source, methods, model, int(seed))}
    events = queue.SimpleQueue()             # finished futures, and Ctrl-C (interrupt_as_event)
    try:
        with interrupt_as_event(events.put, None), one_blas_thread(), \
                ProcessPoolExecutor(max_workers=min(workers, n), mp_context=ctx, **init) as pool:
            pending = set()
            for i in range(n):
                fut = pool.submit(_follow_in_worker, i)
                pending.add(fut)
                fut.add_done_callback(events.put)
            try:
                while pending:               # woken twice a second: a Ctrl-C another thread got is seen
                    try:
                        fut = events.get(timeout=0.5)
                    except queue.Empty:
                        continue
                    if fut is None:
                        raise KeyboardInterrupt
                    pending.discard(fut)
                    runs.append(fut.result())
                    bar.update(1)
                    if progress:
                        bar.set_postfix_str(_postfix(runs, names), refresh=False)
            except BaseException:                # Ctrl-C or a failure: the paths in progress are not waited for
                started = set(multiprocessing.active_children()) - before
                for proc in started:             # the pool then fails the pending futures itself (cancelling
                    proc.terminate()             # them too races its marking them failed: InvalidStateError)
                if not started:
                    for fut in pending:
                        fut.cancel()
                raise
    finally:
        _WORKER = kept
        bar.close()
    runs.sort(key=lambda r: r.index)
    return runs
