"""agents.runs.interrupt_as_event: Ctrl-C as an event on the loop's queue, raised where the loop reads it.

Each test sends the SIGINT to this process (``os.kill``), as ``kill -INT`` or a terminal would."""

from __future__ import annotations

import os
import queue
import signal
import sys
import threading

import pytest

from agents.runs import interrupt_as_event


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
