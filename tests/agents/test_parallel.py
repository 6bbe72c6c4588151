"""``gsj evaluate --workers N`` / ``--ray``: the same per-target answers as one process, the same JSON and pictures."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from agents.cli import main
from agents.cli_args import build_planners
from agents.errors import UserError
from agents.evaluate import Suite, load_suite, run_suite
from agents.report import summarize
from agents.parallel import check_ray_address, run_suite_parallel

METHODS = "random:budget=10,greedy,oracle:budget=3000"
TIMES = ("solve_ms", "solve_ms_median", "solve_ms_max")


def _without_times(records):
    """The records with the decision times (the only thing allowed to differ) removed."""
    out = []
    for r in records:
        r = {k: v for k, v in r.items() if k not in TIMES}
        r["targets"] = [{k: v for k, v in t.items() if k != "solve_ms"} for t in r["targets"]]
        out.append(r)
    return out


def _same_answers(a, b):
    assert [r.index for r in a] == [r.index for r in b] == list(range(len(a)))
    for x, y in zip(a, b):
        assert (x.name, x.seed) == (y.name, y.seed)
        assert x.difficulty == y.difficulty or (np.isnan(x.difficulty) and np.isnan(y.difficulty))
        assert list(x.results) == list(y.results)
        for k in x.results:
            p, q = x.results[k], y.results[k]
            assert (p.success, p.reason, p.queries, p.seed) == (q.success, q.reason, q.queries, q.seed)
            for field in ("distances", "branches", "beta", "gamma"):
                assert np.array_equal(getattr(p, field), getattr(q, field)), (k, field)


@pytest.fixture(scope="module")
def serial():
    """heldout-hard's first 5 targets and the paper's world, solved in this process."""
    suite = load_suite("heldout-hard", limit=5)
    planners = build_planners(METHODS)
    return suite, planners, run_suite(suite.worlds, planners, seed=4, progress=False)


def test_two_processes_give_the_answers_of_one(serial):
    suite, planners, one = serial
    two = run_suite_parallel(suite, METHODS, seed=4, workers=2, progress=False)
    _same_answers(one, two)
    assert all(r.world is not None for r in two)          # rebuilt in this process (pictures)
    assert _without_times(summarize(one, planners, suite.name, 4)) == _without_times(summarize(two, planners, suite.name, 4))


def test_ray_gives_the_answers_of_one(serial, local_ray):
    suite, planners, one = serial
    ray_runs = run_suite_parallel(suite, METHODS, seed=4, ray="local", progress=False, keep_worlds=False)
    _same_answers(one, ray_runs)
    assert all(r.world is None for r in ray_runs)
    assert local_ray.is_initialized()                     # a Ray this call did not start is left running


def test_cli_workers_and_ray_write_the_same_json_and_pictures(tmp_path, capsys, pipe_kit, local_ray):
    """A suite file mixing built-in worlds and a user's mesh with a relative path (rebuilt by the workers)."""
    pipe_kit.obj(tmp_path / "pipe.obj", pipe_kit.joints())
    (tmp_path / "mixed.json").write_text(json.dumps({
        "name": "mixed", "worlds": [{"suite": "heldout", "limit": 2},
                                    {"world": "pipe.obj", "target": pipe_kit.target(), "name": "pipe"},
                                    {"paper": True}]}))
    outs = {}
    for label, extra in (("one", []), ("two", ["--workers", "2"]), ("ray", ["--ray", "--workers", "2"])):
        out = tmp_path / f"{label}.json"
        code = main(["evaluate", "--suite", str(tmp_path / "mixed.json"), "--methods", METHODS, "--json", str(out),
                     "--out", str(tmp_path / label), "--no-progress", "--seed", "1", *extra])
        assert code == 0, capsys.readouterr().err
        outs[label] = _without_times(json.loads(out.read_text()))
        for name in ("success_vs_difficulty.png", "arms.png"):
            assert (tmp_path / label / name).stat().st_size > 20000
    assert outs["one"] == outs["two"] == outs["ray"]
    assert [t["world"] for t in outs["two"][0]["targets"]][2:] == ["pipe", "paper"]


@pytest.mark.parametrize("value", ["0", "-1", "two"])
def test_bad_workers(value, bad):
    bad(["evaluate", "--suite", "heldout", "--methods", "greedy", "--limit", "2", "--workers", value], "--workers")


def test_bad_workers_in_the_library(serial):
    with pytest.raises(UserError, match="--workers"):
        run_suite_parallel(serial[0], METHODS, workers=0, progress=False)


def test_a_suite_built_by_hand_is_refused(serial):
    with pytest.raises(UserError, match="load_suite"):
        run_suite_parallel(Suite("by-hand", list(serial[0].worlds)), METHODS, workers=2, progress=False)


def test_a_bad_method_fails_before_any_worker(serial):
    with pytest.raises(UserError, match="method"):
        run_suite_parallel(serial[0], "no-such-method", workers=2, progress=False)



@pytest.mark.parametrize("address, word", [("127.0.0.1:1", "nothing answers"), ("nohostport", "HOST:PORT"),
                                           ("host:port", "HOST:PORT")])
def test_an_unreachable_cluster_fails_at_once(address, word):
    with pytest.raises(UserError, match="--ray") as exc:
        check_ray_address(address, timeout=2.0)
    assert word in str(exc.value)


def _refuse_here(*args, **kwargs):
    raise AssertionError("this process was not to solve any target")


def test_workers_alone_give_the_answers_of_one(serial, monkeypatch):
    """here=False: the started processes solve every target (this process' solve_target would fail)."""
    import agents.evaluate

    suite, _, one = serial
    monkeypatch.setattr(agents.evaluate, "solve_target", _refuse_here)      # spawned workers import their own
    _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, workers=2, here=False, progress=False,
                                          start_method="spawn"))


def test_one_worker_is_this_process(serial):
    suite, _, one = serial
    _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, workers=1, progress=False))


def test_the_solving_thread_uses_this_threads_sims(serial):
    """The thread that solves beside the workers solves in the Sims of the thread that started it (which only
    hands out targets meanwhile): no pybullet client of its own."""
    from gsj_env.chainconsts import chain_key

    from agents.evaluate import target_sim, thread_sims

    suite, _, one = serial
    arm = one[0].chain
    sim = target_sim(arm)
    before = dict(thread_sims())
    q = sim.query_count
    _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, workers=1, progress=False))
    assert thread_sims() == before and thread_sims()[chain_key(arm)] is sim
    assert sim.query_count > q                  # the targets were solved in it


_SHARED = {}


def _solve_after_the_worker_started(worlds, index, *args, **kwargs):
    """This process waits, at its first target, until the forked worker has begun one: both solve some."""
    import os

    if os.getpid() == _SHARED["parent"]:
        assert _SHARED["worker_started"].wait(120), "the worker never started a target"
    else:
        _SHARED["worker_started"].set()
    _SHARED["who"].put((os.getpid(), int(index)))
    return _SHARED["solve"](worlds, index, *args, **kwargs)


def test_this_process_and_a_worker_share_the_targets(serial, monkeypatch, no_ray):
    """The targets of this process and of a worker merge into the answers of one process (fork: the worker
    inherits the wrapper that tells who solved what)."""
    import multiprocessing
    import os

    import agents.evaluate

    suite, _, one = serial
    ctx = multiprocessing.get_context("fork")
    _SHARED.update(parent=os.getpid(), worker_started=ctx.Event(), who=ctx.SimpleQueue(),
                   solve=agents.evaluate.solve_target)
    monkeypatch.setattr(agents.evaluate, "solve_target", _solve_after_the_worker_started)
    two = run_suite_parallel(suite, METHODS, seed=4, workers=2, progress=False, start_method="fork")
    _same_answers(one, two)
    who = {}
    while not _SHARED["who"].empty():
        pid, index = _SHARED["who"].get()
        who.setdefault(pid, []).append(index)
    assert len(who) == 2 and os.getpid() in who, who
    assert sorted(sum(who.values(), [])) == list(range(len(one)))        # each target solved once
    # the worker's runs came with the worlds it built (copies), this process' runs with its own
    for run in two:
        mine = run.index in who[os.getpid()]
        assert (run.world is suite.worlds[run.index]) == mine
        assert run.world.name == suite.worlds[run.index].name
        assert np.array_equal(run.world.boxes, suite.worlds[run.index].boxes)


def test_an_error_here_stops_the_workers(serial, monkeypatch):
    import agents.evaluate

    def broken(*args, **kwargs):
        raise UserError("method 'x': broken here")

    monkeypatch.setattr(agents.evaluate, "solve_target", broken)
    with pytest.raises(UserError, match="broken here"):
        run_suite_parallel(serial[0], METHODS, seed=4, workers=2, progress=False)


def test_ray_actors_alone_give_the_answers_of_one(serial, local_ray, monkeypatch):
    import agents.evaluate

    suite, _, one = serial
    monkeypatch.setattr(agents.evaluate, "solve_target", _refuse_here)
    _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, ray="local", here=False, progress=False,
                                          keep_worlds=False))


def test_a_pool_started_ahead_serves_several_evaluations(serial, monkeypatch):
    """LocalWorkers reused by two evaluations (another seed, other methods): each gets its own answers."""
    import agents.evaluate
    from agents.parallel import LocalWorkers

    suite, _, one = serial
    other = run_suite(suite.worlds, build_planners("greedy"), seed=5, progress=False)
    monkeypatch.setattr(agents.evaluate, "solve_target", _refuse_here)        # the pool's processes solve all
    with LocalWorkers(2) as pool:
        _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, pool=pool, here=False, progress=False))
        _same_answers(other, run_suite_parallel(suite, "greedy", seed=5, pool=pool, here=False, progress=False))


def test_a_pool_is_not_for_ray(serial):
    from agents.parallel import LocalWorkers

    with pytest.raises(UserError, match="--workers"):
        LocalWorkers(0)
    with LocalWorkers(1) as pool, pytest.raises(ValueError, match="pool"):
        run_suite_parallel(serial[0], METHODS, ray="local", pool=pool, progress=False)


def test_a_pool_closed_without_waiting_stops_its_processes():
    """close(wait=False) returns at once, takes no new work, and its processes exit on their own."""
    import multiprocessing
    import time

    from agents.parallel import LocalWorkers

    pool = LocalWorkers(1)
    pool.executor.submit(int, 3).result()                  # the process is up
    pids = {p.pid for p in multiprocessing.active_children()}
    assert pids
    pool.close(wait=False)
    with pytest.raises(RuntimeError):
        pool.executor.submit(int, 4)
    deadline = time.monotonic() + 60
    while pids & {p.pid for p in multiprocessing.active_children()} and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not pids & {p.pid for p in multiprocessing.active_children()}


def test_forked_workers_start_holding_the_evaluation(serial, monkeypatch, no_ray):
    """start_method="fork": the workers inherit the suite and the planners built here (EvalWorker.from_parts)
    and never rebuild them from the specs (that would raise here), with the answers of one process (here=False:
    the worker solves every target)."""
    from agents.parallel import EvalWorker

    suite, _, one = serial

    def rebuilt(self, *args, **kwargs):
        raise AssertionError("a forked worker rebuilt its EvalWorker")

    monkeypatch.setattr(EvalWorker, "__init__", rebuilt)            # inherited by the fork, as the suite is
    _same_answers(one, run_suite_parallel(suite, METHODS, seed=4, workers=1, here=False, progress=False,
                                          start_method="fork"))


def test_the_start_method(serial, monkeypatch):
    """fork on Linux while this process runs no other thread and has not loaded Ray, else spawn, and said
    (why) when workers are about to start; a bad method or a worker handed to spawned processes is refused."""
    import sys
    import threading
    import types
    import warnings

    from agents.parallel import LocalWorkers, default_start_method

    monkeypatch.delitem(sys.modules, "ray", raising=False)
    main = threading.main_thread()
    monkeypatch.setattr(threading, "enumerate", lambda: [main])          # whatever pytest's plugins run
    assert default_start_method() == ("fork" if sys.platform.startswith("linux") else "spawn")
    monkeypatch.setitem(sys.modules, "ray", types.ModuleType("ray"))       # Ray loaded: its gRPC does not fork
    assert default_start_method() == "spawn"
    if sys.platform.startswith("linux"):                                    # the fallback says why
        with pytest.warns(RuntimeWarning, match="spawned, not forked: Ray is loaded"):
            default_start_method(say=True)
    monkeypatch.delitem(sys.modules, "ray")
    other = threading.Thread(target=lambda: None, name="someone-elses")
    monkeypatch.setattr(threading, "enumerate", lambda: [main, other])
    with warnings.catch_warnings():
        warnings.simplefilter("error")                                      # silent unless asked
        assert default_start_method() == "spawn"
    if sys.platform.startswith("linux"):
        with pytest.warns(RuntimeWarning, match=r"not forked: this process runs other threads \(someone-elses\)"):
            default_start_method(say=True)
        with pytest.warns(RuntimeWarning, match="spawned, not forked"):    # run_suite_parallel says so too,
            with pytest.raises(UserError):                                  # before anything is built
                run_suite_parallel(serial[0], "no-such-method", workers=2, progress=False)
    with pytest.raises(ValueError, match="start_method: expected"):
        run_suite_parallel(serial[0], METHODS, workers=2, progress=False, start_method="thread")
    with pytest.raises(ValueError, match="prebuilt: only forked processes"):
        LocalWorkers(1, "spawn", prebuilt=("key", None))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork is Linux's default here")
def test_the_console_and_bars_do_not_stop_a_fork(monkeypatch):
    """``gsj``'s console filter (two pump threads) and gsj's progress bars leave fork the default; another
    thread, or a plain tqdm bar's monitor, does not."""
    import threading

    from tqdm import tqdm

    from agents.console import PybulletFilter, fork_safe_threads, progress_bar
    from agents.parallel import default_start_method

    monkeypatch.delitem(sys.modules, "ray", raising=False)
    main = threading.main_thread()
    before = set(threading.enumerate()) - {main}
    with PybulletFilter():
        pumps = fork_safe_threads()
        assert len(pumps) == 2 and all(t.is_alive() for t in pumps)
        assert pumps <= set(threading.enumerate())
        live = list(pumps)
        monkeypatch.setattr(threading, "enumerate", lambda: [main, *live])
        assert default_start_method() == "fork"
        monkeypatch.setattr(threading, "enumerate", lambda: [main, *live, threading.Thread(target=print)])
        assert default_start_method() == "spawn"
        monkeypatch.undo()
        monkeypatch.delitem(sys.modules, "ray", raising=False)
    assert not fork_safe_threads()

    if tqdm.monitor is not None:                      # another test's bar started one: stop it
        tqdm.monitor.exit()
        tqdm.monitor = None
    progress_bar(total=3, disable=True).close()
    assert set(threading.enumerate()) - {main} <= before
    plain = tqdm(total=3, disable=True)               # what gsj's bars avoid: tqdm's monitor thread
    try:
        assert tqdm.monitor is not None and tqdm.monitor.is_alive()
    finally:
        plain.close()
        tqdm.monitor.exit()
        tqdm.monitor = None


def test_an_interrupt_does_not_wait_for_the_target_being_solved(serial, monkeypatch, ctrl_c):
    """Ctrl-C (a SIGINT to this process) while the thread solving beside the workers is in a long target:
    the evaluation raises KeyboardInterrupt at once, the helper finishes that target in the Sims it holds,
    and this thread has Sims of its own from then on (never two threads in one pybullet client)."""
    import os
    import signal
    import threading
    import time

    import agents.evaluate as E

    real, started = E.solve_target, threading.Event()

    def slow(*a, **k):
        started.set()
        time.sleep(2.0)
        return real(*a, **k)

    def interrupt():
        started.wait(10.0)
        os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(E, "solve_target", slow)
    mine = E.thread_sims()
    threading.Thread(target=interrupt, daemon=True).start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        run_suite_parallel(serial[0], METHODS, seed=4, workers=1, progress=False)
    assert time.perf_counter() - t0 < 1.5                    # not after the 2-second target
    helpers = [t for t in threading.enumerate() if t.name == "gsj-solve-here"]
    assert len(helpers) == 1 and helpers[0].is_alive()
    assert E.thread_sims() is not mine
    helpers[0].join(30.0)
    assert not helpers[0].is_alive()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers")
def test_an_interrupt_stops_the_workers_too(serial, monkeypatch, ctrl_c):
    """Ctrl-C sent to this process only (``kill -INT``, a notebook's interrupt): the workers it started are
    stopped at once, not after the targets they hold."""
    import multiprocessing
    import os
    import signal
    import threading
    import time

    import agents.evaluate as E

    real, started = E.solve_target, threading.Event()

    def slow(*a, **k):                       # forked workers inherit it
        started.set()
        time.sleep(5.0)
        return real(*a, **k)

    def interrupt():
        started.wait(20.0)
        time.sleep(1.0)                      # the worker is in its first target by now
        os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(E, "solve_target", slow)
    before = set(multiprocessing.active_children())
    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        run_suite_parallel(serial[0], METHODS, seed=4, workers=2, progress=False, start_method="fork")
    t0 = time.perf_counter()
    while set(multiprocessing.active_children()) - before and time.perf_counter() - t0 < 10.0:
        time.sleep(0.05)
    assert not set(multiprocessing.active_children()) - before
    assert time.perf_counter() - t0 < 2.0                 # not after the worker's 5-second targets
    for t in threading.enumerate():
        if t.name == "gsj-solve-here":
            t.join(30.0)


def test_local_workers_terminate():
    """``LocalWorkers.close(terminate=True)`` stops a process in the middle of a task."""
    import time

    from agents.parallel import LocalWorkers

    pool = LocalWorkers(1, "spawn")
    fut = pool.executor.submit(time.sleep, 60)
    t0 = time.perf_counter()
    while not fut.running() and time.perf_counter() - t0 < 60:
        time.sleep(0.05)
    t0 = time.perf_counter()
    pool.close(wait=True, terminate=True)
    assert time.perf_counter() - t0 < 10.0
    assert not any(p.is_alive() for p in pool.processes_started)


def test_progress_bars_refresh_slow_items_after_fast_ones():
    """Without tqdm's monitor, gsj's bars do not let dynamic ``miniters`` hide slow items: each update after
    ``mininterval`` refreshes."""
    import io
    import time

    from agents.console import progress_bar

    out = io.StringIO()
    bar = progress_bar(total=1000, file=out, mininterval=0.01, disable=False)
    for _ in range(300):                       # fast items over several refreshes: tqdm's dynamic
        bar.update(1)                          # miniters would grow to tens here
        time.sleep(0.0005)
    time.sleep(0.05)
    before = out.getvalue().count("\r")
    bar.update(1)                              # one slow item: shown now
    assert out.getvalue().count("\r") > before
    bar.close()
