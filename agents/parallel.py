"""Evaluations across local processes or a Ray cluster (``gsj evaluate --workers N`` / ``--ray``).

    from agents.evaluate import load_suite
    from agents.parallel import run_suite_parallel
    suite = load_suite("heldout-hard")
    runs = run_suite_parallel(suite, "oracle,policy-search", seed=0, workers=2)            # this one and another
    runs = run_suite_parallel(suite, "oracle", seed=0, ray="local")                        # a Ray on this machine
    runs = run_suite_parallel(suite, "oracle", seed=0, ray="10.0.0.1:6379", workers=8)     # a Ray cluster

The answers are those of :func:`agents.evaluate.run_suite` in one process: target t is solved by
:func:`agents.evaluate.solve_target` with the seed ``target_seed(seed, t)``, which comes from the target and
never from the worker, and the runs come back sorted by index. Only the decision times differ.

Workers never receive pybullet state nor worlds: each rebuilds the suite from ``Suite.source`` (how
:func:`agents.evaluate.load_suite` was called) and the planners from the ``--methods`` text and ``--model``
path, once. The targets are handed out one at a time to whoever is free first: this process (it solves
from the start, while the workers or the Ray start: ``here=True``, the default) and each worker once a
probe says it is built (a worker holds two, one solving and one queued; the targets' costs differ, so a
fixed split would leave a core idle at the end). ``--workers N`` counts this process: N - 1 processes are
started. This process solves in a thread of its own, in the Sims of the thread that called (which only
hands out targets meanwhile: :func:`agents.evaluate.use_sims`), and a model's observation probe is
computed once per process (:func:`agents.model.observation_probe`), so that neither this process nor a
worker forked from it pays a pybullet client or the probe at its first target once this process had them.
A run comes back without its world (name and difficulty kept); when ``keep_worlds`` is set (pictures) a
worker sends the world it built with the run (pickled, far cheaper than building it again here).

An interrupt (Ctrl-C, or a SIGINT to this process alone) or an error answers at once: no more targets are
handed out, the thread solving here is not waited for (it ends after its current target, in the Sims it was
handed, while the calling thread gets Sims of its own), and the local workers this call started are
stopped (``LocalWorkers.close(terminate=True)``; a caller's own ``pool=`` keeps its processes, which finish
the targets they hold); a Ray's actors are killed and a Ray this call started is shut down.

How local workers start (:func:`default_start_method`): on Linux, while this process runs no other thread
(the console's pumps aside: :func:`agents.console.fork_safe_threads`) and has not loaded Ray, by
``fork`` once the suite and the planners are built here, so that a worker holds
them from its first instant (no imports, no model to load: a 4-second evaluation on two cores took 2.1 s
with a forked worker against 2.6 s with a spawned one, benchmarks/README.md); elsewhere, with other
threads running (a fork copies only the calling thread, and a lock another thread held would stay held in
the child), or once Ray was loaded (its gRPC core is not fork-safe: a forked worker of a process that had
run a local Ray died in one of three benchmark calls, and the tests saw a Ray call hang after a fork), by
``spawn``: fresh interpreters that import gsj and rebuild the suite and the planners from the command
line (on Linux with a warning that names why: ``default_start_method(say=True)``, in
:mod:`agents.start_method`). A script that calls :func:`run_suite_parallel` with spawned processes needs
the ``if __name__ == "__main__":`` guard (``gsj`` and ``benchmarks/`` have it). On a Ray cluster every node
needs gsj installed (the same version) and the world and model files at the same absolute paths (README,
"More cores, a Ray cluster, sweeps").
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import threading
import uuid
from concurrent.futures import ProcessPoolExecutor

from .errors import UserError
from .runs import interrupt_as_event, worker_signals
from .start_method import default_start_method, start_method_for

__all__ = ["EvalWorker", "LocalWorkers", "run_suite_parallel", "default_start_method", "start_method_for",
           "ray_connect", "check_ray_address", "LOCAL_RAY"]

#: the ``--ray`` value that starts a Ray on this machine (any other value is a cluster's address)
LOCAL_RAY = "local"


class EvalWorker:
    """What one worker holds: the suite's worlds and the planners, built once from picklable specs.

    Parameters
    ----------
    source : dict
        ``Suite.source`` (the :func:`agents.evaluate.load_suite` arguments).
    methods : str
        The ``--methods`` text (:func:`agents.cli_args.build_planners`).
    model : str, optional
        The ``--model`` path.
    seed : int, default 0
        The evaluation's seed.
    chain : gsj_core.Chain, optional
        The arm given to :func:`agents.evaluate.solve_target`.
    keep_worlds : bool, default False
        Send each run with its world (the evaluation's pictures need them).
    """

    def __init__(self, source: dict, methods: str, model: str | None = None, seed: int = 0, chain=None,
                 keep_worlds: bool = False):
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):   # one core per worker
            os.environ.setdefault(var, "1")
        from .cli_args import build_planners
        from .evaluate import load_suite, one_blas_thread

        one_blas_thread()              # numpy may be loaded already (a Ray actor): the variables come too late
        self.suite = load_suite(source["spec"], target=source["target"], limit=source["limit"],
                                chain=source["chain"], arm_file=source["arm_file"])
        self.planners = build_planners(methods, model)
        self.seed = int(seed)
        self.chain = chain
        self.keep_worlds = bool(keep_worlds)

    @classmethod
    def from_parts(cls, suite, planners, seed: int = 0, chain=None, keep_worlds: bool = False) -> "EvalWorker":
        """A worker holding a suite and planners built already (a forked process inherits them).

        Parameters
        ----------
        suite : agents.evaluate.Suite
        planners : list of agents.planners.Planner
        seed : int, default 0
        chain : gsj_core.Chain, optional
        keep_worlds : bool, default False
            As the constructor's.

        Returns
        -------
        EvalWorker
        """
        worker = cls.__new__(cls)
        worker.suite, worker.planners, worker.seed, worker.chain = suite, list(planners), int(seed), chain
        worker.keep_worlds = bool(keep_worlds)
        return worker

    def solve(self, index: int):
        """Target ``index`` solved by every planner, with its world only when ``keep_worlds``.

        Parameters
        ----------
        index : int

        Returns
        -------
        agents.evaluate.Run
        """
        from .evaluate import solve_target

        return solve_target(self.suite.worlds, int(index), self.planners, self.seed, self.chain,
                            keep_world=self.keep_worlds)

    def ready(self) -> bool:
        """True: the probe that this worker is built (targets are handed to it only then).

        Returns
        -------
        bool
        """
        return True


# the EvalWorker of this worker process, and the key of the evaluation it was built for
_WORKER: EvalWorker | None = None
_WORKER_KEY: str | None = None


def _warm_process() -> None:
    """A local worker's initializer: its signals (:func:`agents.runs.worker_signals`), one core, and gsj's
    imports done before any evaluation is known."""
    worker_signals()
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from . import cli_args, evaluate  # noqa: F401 - imported for their cost: gsj_core, numba, gsj_env, pybullet


def _worker_for(key: str, args) -> EvalWorker:
    global _WORKER, _WORKER_KEY
    if _WORKER_KEY != key:
        _WORKER, _WORKER_KEY = EvalWorker(*args), key
    return _WORKER


def _solve_in_process(key: str, args, index: int):
    return _worker_for(key, args).solve(index)


def _ready_in_process(key: str, args) -> bool:
    return _worker_for(key, args).ready()


def _started() -> None:
    """The task that makes the pool start a process (it does so when no process is idle)."""


class LocalWorkers:
    """Local worker processes started now, ahead of the work, and reused by every
    :func:`run_suite_parallel` given them (``pool=``) until :meth:`close`.

    Spawned, they import gsj while this process loads the suite and the models (``gsj evaluate
    --workers`` starts them first where workers are spawned), and a script that evaluates several suites
    starts them once. Each builds its :class:`EvalWorker` for an evaluation at the first target it gets
    of it, unless it was forked holding one (``prebuilt``).

    Start them in a thread that outlives their use (the main thread, in gsj): on Linux each ends when the
    thread that started it does (:func:`agents.runs.worker_signals`, so that a gsj process killed outright
    leaves no worker behind).

    Parameters
    ----------
    processes : int
        How many (>= 1).
    start_method : {"spawn", "forkserver", "fork"}, default "spawn"
        How they start (spawn: fresh interpreters, nothing of this process inherited; fork: copies of
        this process as it is now, started here, before this call returns).
    prebuilt : tuple, optional
        ``(key, EvalWorker)`` with ``start_method="fork"``: every process starts holding that worker for
        the evaluation of that key (the key :func:`run_suite_parallel` hands its targets with).

    Raises
    ------
    UserError
        For ``processes`` < 1 (named ``--workers``).
    ValueError
        For ``prebuilt`` without ``fork``.
    """

    def __init__(self, processes: int, start_method: str = "spawn", prebuilt: tuple | None = None):
        global _WORKER, _WORKER_KEY
        if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
            raise UserError(f"--workers: expected a positive integer, got {processes!r}")
        if prebuilt is not None and start_method != "fork":
            raise ValueError(f"prebuilt: only forked processes inherit a worker, not {start_method!r} ones")
        self.processes = processes
        self.executor = ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context(start_method),
                                            initializer=_warm_process)
        kept = _WORKER, _WORKER_KEY
        if prebuilt is not None:
            _WORKER_KEY, _WORKER = prebuilt
        before = set(multiprocessing.active_children())
        try:
            # forked processes all start at the first submit, spawned ones one per submit while none is idle
            for _ in range(processes):
                self.executor.submit(_started)
        finally:
            _WORKER, _WORKER_KEY = kept
        #: the processes started here (multiprocessing.Process; :meth:`close` with ``terminate`` stops them)
        self.processes_started = [p for p in multiprocessing.active_children() if p not in before]

    def close(self, wait: bool = True, terminate: bool = False) -> None:
        """Stop the processes (after the targets they are solving; those not started are cancelled).

        Parameters
        ----------
        wait : bool, default True
            Return once they have exited. False: return at once and let them exit meanwhile (a later
            ``close()`` does not wait either; this interpreter waits for them when it exits).
        terminate : bool, default False
            Stop them at once (SIGTERM), the targets they are solving unfinished and those not started
            failed by the pool (BrokenProcessPool) instead of cancelled: an interrupted or failed
            evaluation, whose answers nobody waits for.
        """
        stopped = [p for p in self.processes_started if p.is_alive()] if terminate else []
        for proc in stopped:
            proc.terminate()
        # a terminated pool fails its pending futures itself; cancelling them as well races that (the pool's
        # thread then raises InvalidStateError on a cancelled one)
        self.executor.shutdown(wait=wait, cancel_futures=not stopped)

    def __enter__(self) -> "LocalWorkers":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def ray_connect(address: str, workers: int | None = None) -> bool:
    """Connect this process to Ray: start one on this machine (``"local"``) or join a cluster.

    Parameters
    ----------
    address : str
        :data:`LOCAL_RAY`, or a cluster's address (``HOST:PORT`` of ``ray start --head``, or ``auto``); a
        ``HOST:PORT`` where nothing listens fails at once.
    workers : int, optional
        With ``"local"``: the CPUs of the Ray started (default all of this machine's).

    Returns
    -------
    bool
        True when this call connected (the caller then disconnects with ``ray.shutdown()``); False when
        this process was connected already (the connection is reused as it is).

    Raises
    ------
    UserError
        When Ray is not installed or the cluster cannot be reached.
    """
    try:
        import ray
    except ImportError:
        raise UserError("--ray: Ray is not installed (pip install -c constraints.txt -e \".[ray]\")") from None
    if ray.is_initialized():
        return False
    if address != LOCAL_RAY and address != "auto":
        check_ray_address(address)
    kwargs = {"include_dashboard": False, "logging_level": "ERROR", "log_to_driver": False}
    try:
        if address == LOCAL_RAY:
            ray.init(num_cpus=workers, **kwargs)
        else:
            ray.init(address=address, **kwargs)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise UserError(f"--ray {address}: cannot connect ({str(exc).strip().splitlines()[0]})") from None
    return True


def check_ray_address(address: str, timeout: float = 5.0) -> None:
    """Fail fast (Ray itself retries for minutes) when nothing listens at a cluster's ``HOST:PORT``.

    Parameters
    ----------
    address : str
        ``HOST:PORT``; ``ray://``, ``http(s)://`` addresses are left to Ray.
    timeout : float, default 5.0
        Seconds to wait for the TCP connection.

    Raises
    ------
    UserError
        Naming ``--ray``: not ``HOST:PORT``, or nothing listens there.
    """
    import socket

    host, sep, port = address.rpartition(":")
    if address.startswith(("ray://", "http://", "https://")):
        return                                         # a Ray client / dashboard address: Ray checks it
    if not sep or not host or not port.isdigit():
        raise UserError(f"--ray: expected 'local', 'auto' or a cluster's HOST:PORT (ray start --head), got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise UserError(f"--ray {address}: nothing answers there ({exc.strerror or exc}); "
                        f"is the head started (ray start --head --port={port})?") from None


def run_suite_parallel(suite, methods: str, model: str | None = None, seed: int = 0, chain=None,
                       workers: int | None = None, ray: str | None = None, progress: bool = True,
                       desc: str = "targets", keep_worlds: bool = True, start_method: str | None = None,
                       here: bool = True, pool: LocalWorkers | None = None) -> list:
    """:func:`agents.evaluate.run_suite` over several processes or a Ray cluster, with the same answers.

    The targets are handed out one at a time to whoever is free first: this process (``here``, from the
    start: it solves while the workers or the Ray start), and every worker once it is built (one target
    in hand and one queued, so that a worker never waits for the next; a worker's start is probed, and
    targets are handed to it only then, so that a slow start never holds back targets another could solve).

    Parameters
    ----------
    suite : agents.evaluate.Suite
        From :func:`agents.evaluate.load_suite` (its ``source`` says how to rebuild it).
    methods : str
        The ``--methods`` text.
    model : str, optional
        The ``--model`` path (made absolute for the workers).
    seed : int, default 0
    chain : gsj_core.Chain, optional
    workers : int, optional
        Local: the processes solving in all, this one included when ``here`` is set (default 1: this
        process alone; ``workers - 1`` are started). Ray: the actors, this process working beside them
        when ``here`` is set (default: one per CPU of the cluster; with :data:`LOCAL_RAY` and ``here``,
        one fewer than this machine's CPUs, since this process takes one: the Ray started gets that many).
    ray : str, optional
        None: local processes; :data:`LOCAL_RAY` or a cluster's address: Ray actors (:func:`ray_connect`).
    progress : bool, default True
        One tqdm bar over the targets of all workers (stderr).
    desc : str, default "targets"
    keep_worlds : bool, default True
        Give each run its world (pictures need them): a worker sends the world it built with the run, this
        process' runs take theirs from its suite.
    start_method : {"spawn", "forkserver", "fork"}, optional
        How local worker processes start (default :func:`default_start_method`, decided at the call).
        ``fork``: after the suite and the planners are built here, before any thread of this call
        starts, each process holding them (:meth:`EvalWorker.from_parts`); otherwise each rebuilds them.
    here : bool, default True
        This process solves targets too (False: the workers alone; ``workers`` local processes are started).
    pool : LocalWorkers, optional
        Local processes started earlier (and left running): they solve, beside this process when
        ``here`` is set; ``workers`` and ``start_method`` are not used then. Not with ``ray``.

    Returns
    -------
    list of agents.evaluate.Run
        Sorted by index, as :func:`agents.evaluate.run_suite` returns them.

    Raises
    ------
    UserError
        For ``workers`` < 1, a suite without ``source``, Ray missing or unreachable, and what the
        workers raise (bad methods, a model that does not match the environment).
    """
    from .cli_args import build_planners

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise UserError(f"--workers: expected a positive integer, got {workers!r}")
    if suite.source is None:
        raise UserError("a suite built by hand cannot be sent to workers: load it with agents.evaluate.load_suite")
    if pool is not None and ray is not None:
        raise ValueError("pool: local processes, not with ray")
    # says so when it will spawn workers
    start_method = start_method_for(start_method, say=ray is None and pool is None and (workers or 1) > int(here))
    model = os.path.abspath(model) if model else model
    planners = build_planners(methods, model)                         # fails here, not in a worker
    n = len(suite.worlds)
    args = (suite.source, methods, model, int(seed), chain, bool(keep_worlds))
    if ray is not None and ray not in (LOCAL_RAY, "auto"):
        check_ray_address(ray)                                         # at once, before anything starts
    from .evaluate import one_blas_thread

    key = uuid.uuid4().hex                   # this evaluation: a reused process rebuilds its EvalWorker
    sched = _Scheduler(n, here)
    # this process solves on one core too (forked workers inherit it); Ctrl-C reaches sched.drain as an event
    with one_blas_thread(), interrupt_as_event(sched.events.put, ("interrupt", None)):
        return _run_parallel(suite, planners, args, key, n, seed, chain, workers, ray, progress, desc,
                             keep_worlds, start_method, here, pool, sched)


def _run_parallel(suite, planners, args, key, n, seed, chain, workers, ray, progress, desc, keep_worlds,
                  start_method, here, pool, sched) -> list:
    from .console import progress_bar
    from .evaluate import thread_sims, use_sims

    own = None
    spawned = min((workers or 1) - 1 if here else (workers or 1), n)
    if ray is None and pool is None and spawned > 0:                  # started before any thread of ours
        prebuilt = ((key, EvalWorker.from_parts(suite, planners, seed, chain, keep_worlds))
                    if start_method == "fork" else None)
        own = LocalWorkers(spawned, start_method, prebuilt=prebuilt)
    done = False
    try:
        bar = progress_bar(total=n, desc=desc, unit="target", disable=not progress, leave=False, dynamic_ncols=True)
        tally = _Tally([p.name for p in planners], bar if progress else None)
        helper = None
        if here:
            helper = threading.Thread(target=sched.solve_here, name="gsj-solve-here", daemon=True,
                                      args=(suite.worlds, planners, int(seed), chain, thread_sims()))
        try:
            if helper is not None:
                helper.start()
            if ray is None and pool is not None:
                _local(args, pool, sched, tally, key)
            elif own is not None:
                _local(args, own, sched, tally, key, cancel=False)
            elif ray is None:
                sched.drain(tally, None)
            else:
                _ray(args, ray, workers, n, sched, tally)
        except BaseException:
            sched.stop()
            if helper is not None:
                # answered now, not after the helper's current target: it ends after it (a daemon thread) in
                # the Sims it was handed; this thread gets Sims of its own (never two threads in one client)
                use_sims({})
                helper = None
            raise
        finally:
            if helper is not None:
                helper.join()
            bar.close()
        done = True
    finally:
        if own is not None:                  # every run is back: the answer does not wait for their exit
            own.close(wait=False, terminate=not done)     # interrupted or failed: their targets are not wanted
    runs = sorted(tally.runs, key=lambda r: r.index)
    if keep_worlds:                          # a worker's runs came with their worlds, this process' need its own
        for run in runs:
            if run.world is None:
                run.world = suite.worlds[run.index]
    return runs


#: targets a worker holds at once (one solving, one queued): it never waits for the next one; near the
#: end (fewer targets left than solvers) one, so that no queued target waits while another solver idles
_IN_HAND = 2


class _Tally:
    """The runs collected so far, and the progress bar (each method's success rate so far)."""

    def __init__(self, names, bar):
        self.runs, self.names, self.bar = [], names, bar
        self.solved = dict.fromkeys(names, 0)

    def add(self, run) -> None:
        self.runs.append(run)
        if self.bar is not None:
            for k in self.names:
                self.solved[k] += bool(run.results[k].success)
            self.bar.update(1)
            self.bar.set_postfix_str(" ".join(f"{k} {100 * v / len(self.runs):.0f}%" for k, v in self.solved.items()),
                                     refresh=False)


class _Scheduler:
    """Hands out the indices 0..n-1 to this process' helper thread and to the workers, and gathers what
    they return as events on one queue (read by the main thread only), Ctrl-C among them
    (:func:`agents.runs.interrupt_as_event`)."""

    def __init__(self, n: int, here: bool):
        self.n = n
        self.here = here              # the helper thread is solving (until its "here-done" event)
        self._next = 0
        self._lock = threading.Lock()
        self._halt = threading.Event()
        self.events = queue.SimpleQueue()

    def take(self) -> int | None:
        """The next index nobody has, or None when all are handed out (or the run is stopped)."""
        with self._lock:
            if self._halt.is_set() or self._next >= self.n:
                return None
            self._next += 1
            return self._next - 1

    def in_hand(self, solvers: int) -> int:
        """How many targets a worker should hold now (:data:`_IN_HAND`, 1 near the end)."""
        with self._lock:
            return _IN_HAND if self.n - self._next > solvers else 1

    @property
    def exhausted(self) -> bool:
        with self._lock:
            return self._halt.is_set() or self._next >= self.n

    def stop(self) -> None:
        """No more targets handed out (an error, Ctrl-C); the helper ends after its current target."""
        self._halt.set()

    def solve_here(self, worlds, planners, seed: int, chain, sims: dict | None = None) -> None:
        from .evaluate import solve_target, use_sims

        if sims is not None:                 # the starting thread's Sims: it only hands out targets meanwhile
            use_sims(sims)
        try:
            while True:
                index = self.take()
                if index is None:
                    break
                self.events.put(("run", solve_target(worlds, index, planners, seed, chain, keep_world=False)))
        except BaseException as exc:         # noqa: BLE001 - handed to the main thread, raised there
            self.events.put(("error", exc))
        finally:
            self.events.put(("here-done", None))

    def drain(self, tally: _Tally, on_event) -> None:
        """Read events until every handed-out target is back and nothing is left to hand out.

        ``on_event(kind, payload)`` handles the workers' events (their futures) and returns how many
        targets are still out with the workers."""
        out = 0
        while True:
            if not self.here and out == 0 and self.exhausted:
                return
            try:
                kind, payload = self.events.get(timeout=0.5)
            except queue.Empty:
                continue
            if kind == "run":
                tally.add(payload)
            elif kind == "error":
                raise payload
            elif kind == "here-done":
                self.here = False
            elif kind == "interrupt":
                raise KeyboardInterrupt
            else:
                out = on_event(kind, payload)


def _local(args, pool: LocalWorkers, sched: _Scheduler, tally: _Tally, key: str, cancel: bool = True) -> None:
    """The processes of ``pool`` beside this one: each is probed (built) before targets are handed to it;
    ``key`` names this evaluation (a process holding another key's worker rebuilds it). On an error or an
    interrupt the targets not started are cancelled when ``cancel`` (a pool about to be terminated fails
    them itself: :meth:`LocalWorkers.close`)."""
    futures, out = set(), 0
    procs = pool.processes

    def send(kind, fn, *a):
        fut = pool.executor.submit(fn, key, args, *a)
        futures.add(fut)
        fut.add_done_callback(lambda f: sched.events.put((kind, f)))

    ready, solvers = 0, procs + sched.here

    def top_up():
        nonlocal out
        while out < ready * sched.in_hand(solvers):
            index = sched.take()
            if index is None:
                return
            send("solved", _solve_in_process, index)
            out += 1

    def on_event(kind, fut):
        nonlocal out, ready
        futures.discard(fut)
        if kind == "ready":
            fut.result()                         # a worker that could not start raises here
            ready += 1
        else:
            out -= 1
            tally.add(fut.result())
        top_up()
        return out

    try:
        for _ in range(procs):
            send("ready", _ready_in_process)
        sched.drain(tally, on_event)
    except BaseException:
        sched.stop()
        if cancel:
            for fut in futures:
                fut.cancel()
        raise


def _ray(args, address: str, workers: int | None, n: int, sched: _Scheduler, tally: _Tally) -> None:
    """Ray actors (started on this machine or on a cluster): each is probed (built) before targets are
    handed to it, then it holds :data:`_IN_HAND` targets until none is left."""
    # a local Ray gets the CPUs its actors use: this machine's, less the one this process solves on
    local = workers or max(1, (os.cpu_count() or 1) - int(sched.here))
    started = ray_connect(address, local if address == LOCAL_RAY else workers)
    import ray

    actors, held, out = [], {}, 0

    def send(kind, actor, ref):
        ref.future().add_done_callback(lambda f: sched.events.put((kind, (actor, f))))

    def top_up(actor):
        nonlocal out
        while held[actor] < sched.in_hand(len(actors) + sched.here):
            index = sched.take()
            if index is None:
                return
            send("solved", actor, actor.solve.remote(index))
            held[actor] += 1
            out += 1

    def result(fut):
        try:
            return fut.result()
        except ray.exceptions.RayTaskError as exc:
            cause = exc.as_instanceof_cause()
            if isinstance(cause, UserError):
                raise UserError(str(cause).splitlines()[0]) from None
            raise

    def on_event(kind, payload):
        nonlocal out
        actor, fut = payload
        if kind == "ready":
            result(fut)
            held[actor] = 0
        else:
            out -= 1
            held[actor] -= 1
            tally.add(result(fut))
        top_up(actor)
        return out

    try:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        count = workers or (min(local, cpus) if address == LOCAL_RAY else cpus)
        remote = ray.remote(num_cpus=1)(EvalWorker)
        actors = [remote.remote(*args) for _ in range(min(count, n))]
        for actor in actors:
            send("ready", actor, actor.ready.remote())
        sched.drain(tally, on_event)
    except BaseException:
        sched.stop()
        raise
    finally:
        for actor in actors:
            ray.kill(actor)
        if started:
            ray.shutdown()
