"""agents.runs.interrupt_as_event: Ctrl-C as an event on the loop's queue, raised where the loop reads it.

Each test sends the SIGINT to this process (``os.kill``), as ``kill -INT`` or a terminal would."""

from __future__ import annotations

import os
import queue
import signal
import sys
import threading

import pytest

from agents.runs import interrupt_as_event, terminate_as_interrupt, worker_signals


def _sigint():
    os.kill(os.getpid(), signal.SIGINT)


def test_the_first_ctrl_c_is_an_event_and_raised_on_leaving(ctrl_c):
    events = queue.SimpleQueue()
    with pytest.raises(KeyboardInterrupt):
        with interrupt_as_event(events.put, "stop"):
            _sigint()
            assert events.get(timeout=5.0) == "stop"              # no KeyboardInterrupt in the block itself
            assert events.empty()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_the_loop_raises_it_where_it_reads(ctrl_c):
    """The way agents.parallel and agents.evaluate_path read it: the exception leaves the block as it is."""
    events = queue.SimpleQueue()

    def loop():
        while True:
            if events.get(timeout=5.0) == "stop":
                raise KeyboardInterrupt("read")

    with pytest.raises(KeyboardInterrupt, match="read"):
        with interrupt_as_event(events.put, "stop"):
            threading.Timer(0.1, _sigint).start()
            loop()


def test_a_second_ctrl_c_raises_at_once(ctrl_c):
    events = queue.SimpleQueue()
    with interrupt_as_event(events.put, "stop"):
        _sigint()
        with pytest.raises(KeyboardInterrupt):
            _sigint()
        assert events.qsize() == 1
        with pytest.raises(KeyboardInterrupt):                    # and every one after it
            _sigint()
    # one was raised in the block already: leaving it raises nothing more


def test_an_ignored_sigint_stays_ignored():
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        events = queue.SimpleQueue()
        with interrupt_as_event(events.put, "stop"):
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            _sigint()
        assert events.empty() and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, old)


def test_another_handler_stays_in_charge():
    seen = []

    def mine(signum, frame):
        seen.append(signum)

    old = signal.signal(signal.SIGINT, mine)
    try:
        events = queue.SimpleQueue()
        with interrupt_as_event(events.put, "stop"):
            _sigint()
        assert seen == [signal.SIGINT] and events.empty() and signal.getsignal(signal.SIGINT) is mine
    finally:
        signal.signal(signal.SIGINT, old)


def test_outside_the_main_thread_nothing_is_installed(ctrl_c):
    seen = []

    def run():
        with interrupt_as_event(seen.append, "stop"):
            seen.append(signal.getsignal(signal.SIGINT))

    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert seen == [signal.default_int_handler]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="os.fork")
def test_a_forked_process_gets_the_default_behaviour_back(ctrl_c):
    events = queue.SimpleQueue()
    with interrupt_as_event(events.put, "stop"):
        pid = os.fork()
        if pid == 0:                                               # the child: KeyboardInterrupt, as before
            code = 1
            try:
                _sigint()
            except KeyboardInterrupt:
                code = 7
            os._exit(code)
        _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 7 and events.empty()


# ------------------------------------------------------------------------------- SIGTERM as Ctrl-C
def _sigterm():
    os.kill(os.getpid(), signal.SIGTERM)


def test_sigterm_is_handled_as_sigint_is(ctrl_c):
    old = signal.getsignal(signal.SIGTERM)
    with terminate_as_interrupt():
        with pytest.raises(KeyboardInterrupt):                    # Python's SIGINT handler: raised at once
            _sigterm()
        events = queue.SimpleQueue()
        with pytest.raises(KeyboardInterrupt):
            with interrupt_as_event(events.put, "stop"):          # an evaluation's loop: its event
                _sigterm()
                assert events.get(timeout=5.0) == "stop"
    assert signal.getsignal(signal.SIGTERM) is old


def test_sigterm_stops_even_where_sigint_is_ignored():
    """At once outside an evaluation's loop; inside one, its event all the same (SIGINT stays ignored)."""
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with terminate_as_interrupt():
            with pytest.raises(KeyboardInterrupt):
                _sigterm()
            events = queue.SimpleQueue()
            with pytest.raises(KeyboardInterrupt):
                with interrupt_as_event(events.put, "stop"):
                    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
                    _sigint()
                    _sigterm()
                    assert events.get(timeout=5.0) == "stop" and events.empty()
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, old)


def _children(pid: int) -> set:
    """The pids whose parent is ``pid`` (Linux /proc)."""
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.add(int(entry))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc, the parent-death signal")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_kill_stops_a_parallel_evaluation_and_its_workers(sig):
    """``kill PID`` (SIGTERM) on ``gsj evaluate --workers 2``: exit 130 with its one line, as Ctrl-C, and the
    worker it started gone with it (before, the command died by the signal and the worker lived on, holding
    the command's output pipes). ``kill -9``: no line, but the worker gone too (its parent-death signal)."""
    import subprocess
    import time

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    proc = subprocess.Popen([sys.executable, "-m", "agents.cli", "evaluate", "--suite", "heldout", "--arm",
                             "examples/arms/snake12.json", "--methods", "grid", "--workers", "2", "--no-progress"],
                            cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.perf_counter()
        while not _children(proc.pid):                          # the worker is started
            assert proc.poll() is None and time.perf_counter() - t0 < 120, proc.communicate()[1][-2000:]
            time.sleep(0.1)
        workers = _children(proc.pid)
        time.sleep(1.0)                                         # in its targets
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)                   # the worker holds stderr too: its end as well
    finally:
        proc.kill()
    if sig == signal.SIGTERM:
        assert proc.returncode == 130 and err.strip().splitlines()[-1] == "gsj evaluate: interrupted", err[-2000:]
    else:
        assert proc.returncode == -signal.SIGKILL
    assert "Traceback" not in err, err[-2000:]
    t0 = time.perf_counter()
    while any(_alive(w) for w in workers) and time.perf_counter() - t0 < 10.0:
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers)


def test_a_worker_starts_with_the_signals_python_starts_with(ctrl_c):
    """What a forked worker inherits from an evaluation (its Ctrl-C event, SIGTERM as Ctrl-C) is undone."""
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            with terminate_as_interrupt(), interrupt_as_event(lambda e: None, "stop"):
                worker_signals()
                if (signal.getsignal(signal.SIGINT) is signal.default_int_handler
                        and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL):
                    code = 7
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 7


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for a parent that reaps it is not)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False
