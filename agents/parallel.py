"""Evaluations across local processes or a Ray cluster (``gsj evaluate --workers N`` / ``--ray``).

    from agents.evaluate import load_suite
    from agents.parallel import run_suite_parallel
    suite = load_suite("heldout-hard")
    runs = run_suite_parallel(suite, "oracle,policy-search", seed=0, workers=2)            # 2 processes
    runs = run_suite_parallel(suite, "oracle", seed=0, ray="local")                        # a Ray on this machine
    runs = run_suite_parallel(suite, "oracle", seed=0, ray="10.0.0.1:6379", workers=8)     # a Ray cluster

The answers are those of :func:`agents.evaluate.run_suite` in one process: target t is solved by
:func:`agents.evaluate.solve_target` with the seed ``target_seed(seed, t)``, which comes from the target and
never from the worker, and the runs come back sorted by index. Only the decision times differ.

Workers never receive pybullet state nor worlds: each rebuilds the suite from ``Suite.source`` (how
:func:`agents.evaluate.load_suite` was called) and the planners from the ``--methods`` text and ``--model``
path, once, then solves the indices it is given one at a time (the targets' costs differ, so they are
handed out as workers free up). A run comes back without its world (name and difficulty kept); when
``keep_worlds`` is set (pictures) the main process rebuilds the worlds of the runs.

Local workers are started with ``spawn`` (fresh interpreters: nothing of this process is inherited), so a
script that calls :func:`run_suite_parallel` with local processes needs the ``if __name__ == "__main__":``
guard (``gsj`` and ``benchmarks/`` have it). On a Ray cluster every node needs gsj installed (the same
version) and the world and model files at the same absolute paths (README, "More cores, a Ray cluster,
sweeps").
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from .errors import UserError

__all__ = ["EvalWorker", "run_suite_parallel", "ray_connect", "check_ray_address", "LOCAL_RAY"]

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
    """

    def __init__(self, source: dict, methods: str, model: str | None = None, seed: int = 0, chain=None):
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):   # one core per worker
            os.environ.setdefault(var, "1")
        from .cli_args import build_planners
        from .evaluate import load_suite

        self.suite = load_suite(source["spec"], target=source["target"], limit=source["limit"],
                                chain=source["chain"], arm_file=source["arm_file"])
        self.planners = build_planners(methods, model)
        self.seed = int(seed)
        self.chain = chain

    def solve(self, index: int):
        """Target ``index`` solved by every planner, without its world.

        Parameters
        ----------
        index : int

        Returns
        -------
        agents.evaluate.Run
        """
        from .evaluate import solve_target

        return solve_target(self.suite.worlds, int(index), self.planners, self.seed, self.chain, keep_world=False)


# one EvalWorker per process of the local pool (set by the pool's initializer)
_WORKER: EvalWorker | None = None


def _init_process(source, methods, model, seed, chain) -> None:
    global _WORKER
    _WORKER = EvalWorker(source, methods, model, seed, chain)


def _solve_in_process(index: int):
    return _WORKER.solve(index)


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
                       desc: str = "targets", keep_worlds: bool = True, start_method: str = "spawn") -> list:
    """:func:`agents.evaluate.run_suite` over several processes or a Ray cluster, with the same answers.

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
        Local processes (default 1), or Ray actors (default: the cluster's CPUs).
    ray : str, optional
        None: local processes; :data:`LOCAL_RAY` or a cluster's address: Ray actors (:func:`ray_connect`).
    progress : bool, default True
        One tqdm bar over the targets of all workers (stderr).
    desc : str, default "targets"
    keep_worlds : bool, default True
        Rebuild each run's world in this process (pictures need them).
    start_method : {"spawn", "forkserver", "fork"}, default "spawn"
        How local worker processes start (spawn: fresh interpreters, nothing inherited).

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
    from tqdm.auto import tqdm

    from .cli_args import build_planners
    from .evaluate import progress_postfix

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise UserError(f"--workers: expected a positive integer, got {workers!r}")
    if suite.source is None:
        raise UserError("a suite built by hand cannot be sent to workers: load it with agents.evaluate.load_suite")
    model = os.path.abspath(model) if model else model
    names = [p.name for p in build_planners(methods, model)]          # fails here, not in a worker
    n = len(suite.worlds)
    args = (suite.source, methods, model, int(seed), chain)
    started = ray_connect(ray, workers) if ray is not None else False       # before the bar: errors are one line
    bar = tqdm(total=n, desc=desc, unit="target", disable=not progress, leave=False, dynamic_ncols=True)
    runs = []

    def collect(run):
        runs.append(run)
        bar.update(1)
        if progress:
            bar.set_postfix_str(progress_postfix(runs, names), refresh=False)

    try:
        if ray is None:
            _local(args, n, workers or 1, start_method, collect)
        else:
            _ray(args, n, workers, collect)
    finally:
        bar.close()
        if started:
            import ray as ray_module

            ray_module.shutdown()
    runs.sort(key=lambda r: r.index)
    if keep_worlds:
        for run in runs:
            run.world = suite.worlds[run.index]
    return runs


def _local(args, n: int, workers: int, start_method: str, collect) -> None:
    ctx = multiprocessing.get_context(start_method)
    with ProcessPoolExecutor(max_workers=min(workers, n), mp_context=ctx, initializer=_init_process,
                             initargs=args) as pool:
        pending = {pool.submit(_solve_in_process, i) for i in range(n)}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    collect(fut.result())
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise


def _ray(args, n: int, workers: int | None, collect) -> None:
    import ray
    from ray.util import ActorPool

    count = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    actor = ray.remote(num_cpus=1)(EvalWorker)
    actors = [actor.remote(*args) for _ in range(min(count, n))]
    pool = ActorPool(actors)
    try:
        for run in pool.map_unordered(lambda a, i: a.solve.remote(i), range(n)):
            collect(run)
    except ray.exceptions.RayTaskError as exc:
        cause = exc.as_instanceof_cause()
        if isinstance(cause, UserError):
            raise UserError(str(cause).splitlines()[0]) from None
        raise
    finally:
        for a in actors:
            ray.kill(a)
