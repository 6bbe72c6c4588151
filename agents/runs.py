"""Run control: signals turned into a clean stop (of a training, of an evaluation across workers), and the
files of a ``gsj train`` run folder to resume.

:func:`interrupt_on_signals` makes SIGTERM stop a training as Ctrl-C does (a KeyboardInterrupt that
:func:`agents.train.train` catches to save the model); :func:`signals_deferred` holds a signal until a file
being written inside it is complete (the checkpoints and best models saved during the training:
:func:`saves_finish_first`), and :func:`signals_ignored` protects the final saving.
:func:`terminate_as_interrupt` makes SIGTERM stop every other command as Ctrl-C does (:func:`agents.cli.main`), and
:func:`interrupt_as_event` turns Ctrl-C into an event on the queue that an evaluation's main loop reads
(:mod:`agents.parallel`, :mod:`agents.evaluate_path`), raised there as KeyboardInterrupt; their workers start with
:func:`worker_signals`.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import threading

from .errors import UserError

__all__ = ["handlers_kept", "interrupt_on_signals", "signals_deferred", "saves_finish_first", "signals_ignored",
           "terminate_as_interrupt", "interrupt_as_event", "worker_signals", "run_model", "zip_timesteps"]

#: inside :func:`signals_deferred` blocks (depth) and the signal that arrived there, if any
_DEFERRED = {"depth": 0, "pending": None}


@contextlib.contextmanager
def handlers_kept(*sigs):
    """Context manager: the handlers of ``sigs`` as they were on entering, put back on leaving (the block
    may set others, or a library it calls may: Ray Tune's sweep does). A handler set outside Python, which
    :func:`signal.getsignal` gives as None and Python cannot set again, comes back as ``SIG_DFL``.

    Call it in the main thread (the only one where handlers can be set).

    Parameters
    ----------
    *sigs : signal.Signals

    Yields
    ------
    None
    """
    old = [(sig, signal.getsignal(sig)) for sig in sigs]
    try:
        yield
    finally:
        for sig, handler in old:
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)


@contextlib.contextmanager
def interrupt_on_signals():
    """Context manager: SIGINT and SIGTERM raise KeyboardInterrupt inside the block (at once, or at the
    end of a :func:`signals_deferred` block they arrive in).

    The old handlers are restored afterwards. Outside the main thread (where Python cannot set handlers)
    the block runs unchanged.

    Yields
    ------
    None
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _raise(signum, frame):
        if _DEFERRED["depth"]:
            _DEFERRED["pending"] = signum
            return
        raise KeyboardInterrupt(f"signal {signum}")

    with handlers_kept(signal.SIGINT, signal.SIGTERM):
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, _raise)
        yield


@contextlib.contextmanager
def signals_deferred():
    """Context manager: inside :func:`interrupt_on_signals`, a SIGINT or SIGTERM arriving in the block is
    held until the block has run to its end, then raised as KeyboardInterrupt (a zip being written is
    completed, not cut off with a corrupt file and an error that hides the interrupt).

    Yields
    ------
    None

    Raises
    ------
    KeyboardInterrupt
        On leaving the block, when a signal arrived inside it.
    """
    _DEFERRED["depth"] += 1
    signum = None
    try:
        yield
    finally:
        _DEFERRED["depth"] -= 1
        if not _DEFERRED["depth"]:                   # the outermost block: the held signal is this one's
            signum, _DEFERRED["pending"] = _DEFERRED["pending"], None
    if signum is not None:
        raise KeyboardInterrupt(f"signal {signum}")


def saves_finish_first(algorithm: type) -> type:
    """A subclass of a Stable-Baselines3 algorithm whose ``save`` runs inside :func:`signals_deferred`.

    The checkpoints and the best model written during ``learn`` (by SB3's callbacks, through ``save``)
    are then complete when Ctrl-C or SIGTERM stops the training; the zip is the algorithm's own.

    Parameters
    ----------
    algorithm : type
        E.g. ``stable_baselines3.PPO``.

    Returns
    -------
    type
        The subclass (same name; ``load`` returns instances of it).
    """

    class Saving(algorithm):
        def save(self, *args, **kwargs):
            with signals_deferred():
                return super().save(*args, **kwargs)

    Saving.__name__ = Saving.__qualname__ = algorithm.__name__
    return Saving


@contextlib.contextmanager
def signals_ignored():
    """Context manager: SIGINT and SIGTERM ignored inside the block (a model being saved).

    Yields
    ------
    None
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    with handlers_kept(signal.SIGINT, signal.SIGTERM):
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        yield


def worker_signals() -> None:
    """At a worker process' start (the pools' initializers): SIGINT and SIGTERM as Python starts them, and on
    Linux a SIGTERM when the thread that started it ends.

    A forked worker inherits the handlers of the process that forked it (:func:`interrupt_as_event`'s,
    :func:`terminate_as_interrupt`'s): the SIGTERM its pool stops it with would raise a KeyboardInterrupt
    in it instead of ending it quietly. A SIGINT the parent ignores stays ignored. The parent-death signal
    (``prctl(PR_SET_PDEATHSIG)``) ends the worker when the gsj process is killed outright (``kill -9``, the
    OOM killer), which leaves it no time to stop its workers: a worker would otherwise finish the targets
    it holds and then wait for more for ever. It comes when the *thread* that started the worker ends, so
    a pool must be started in a thread that outlives its use (the main thread, in gsj).
    """
    sigint = signal.getsignal(signal.SIGINT)
    if callable(sigint) and sigint is not signal.default_int_handler:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if callable(signal.getsignal(signal.SIGTERM)):
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import multiprocessing

    pr_set_pdeathsig = 1                             # <linux/prctl.h>
    if ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0) != 0:
        import warnings

        warnings.warn(f"gsj worker {os.getpid()}: prctl(PR_SET_PDEATHSIG) refused ({os.strerror(ctypes.get_errno())}): "
                      "it may outlive a gsj process killed outright", RuntimeWarning, stacklevel=2)
        return
    parent = multiprocessing.parent_process()
    if parent is not None and os.getppid() != parent.pid:       # the parent ended before the call above:
        os.kill(os.getpid(), signal.SIGTERM)                     # what its death signal would have done


@contextlib.contextmanager
def terminate_as_interrupt():
    """Context manager: SIGTERM inside the block is handled as SIGINT is at that moment, so that ``kill PID``
    (or a scheduler's or a CI runner's stop) ends a command as Ctrl-C does: exit 130 and its workers stopped
    (:func:`interrupt_as_event` then takes it as its event), not a process killed with its workers left
    orphaned. Where SIGINT is ignored or left to the operating system, SIGTERM raises KeyboardInterrupt: the
    SIGINT a shell script hands its background jobs ignored does not make them ignore SIGTERM too.

    Installed in the main thread only; the old handler is restored afterwards. :func:`interrupt_on_signals`
    (``gsj train``) sets its own for both signals inside it.

    Yields
    ------
    None
        The block runs with the handler installed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    with handlers_kept(signal.SIGTERM):
        signal.signal(signal.SIGTERM, _sigterm_as_sigint)
        yield


def _sigterm_as_sigint(signum, frame):
    """:func:`terminate_as_interrupt`'s SIGTERM handler (:func:`interrupt_as_event` takes its place)."""
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signum, frame)
    else:
        raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def interrupt_as_event(put, event):
    """Context manager: the first Ctrl-C (SIGINT) inside the block calls ``put(event)`` instead of raising
    KeyboardInterrupt wherever this thread happens to be; the loop that reads what ``put`` feeds raises it.

    A KeyboardInterrupt raised at an arbitrary point can land inside the locks of a future, a queue or a
    threading.Condition between their acquiring and the ``with`` that would release them (CPython does not
    guard that instant); a process pool's thread then blocks on the lock for ever, and with it the pool's
    shutdown and the interpreter's exit. Turned into an event, the interrupt is raised where the loop
    stands between two reads, its locks all released. A second Ctrl-C before that raises at once (the
    way out of a loop that does not read).

    The handler is installed in the main thread only, and only over Python's own
    (:func:`signal.default_int_handler`): a SIGINT the process was started ignoring (a background job
    of a shell script) stays ignored, and another handler (a notebook's, a library's) stays in charge.
    SIGTERM is taken the same way where :func:`terminate_as_interrupt` handles it (every ``gsj``
    command), whatever SIGINT's handler. Processes forked inside the block get the default behaviour back
    (a KeyboardInterrupt).

    Parameters
    ----------
    put : callable
        Called with ``event`` from the signal handler: it must be safe there (``queue.SimpleQueue.put``
        is; ``queue.Queue.put`` is not).
    event : object
        What ``put`` is handed.

    Yields
    ------
    None
        The block runs with the handler installed (where it is: above).

    Raises
    ------
    KeyboardInterrupt
        On leaving the block normally after a Ctrl-C (one the loop did not read in time).
    """
    ours = []                                        # the signals it takes (see above)
    if threading.current_thread() is threading.main_thread():
        ours = [sig for sig, theirs in ((signal.SIGINT, signal.default_int_handler),
                                        (signal.SIGTERM, _sigterm_as_sigint)) if signal.getsignal(sig) is theirs]
    if not ours:
        yield
        return
    owner, state = os.getpid(), {"noted": False, "raised": False}

    def _note(signum, frame):
        if os.getpid() != owner:                     # a forked worker: as Python's own handler
            raise KeyboardInterrupt
        if state["noted"]:                           # the second Ctrl-C: at once
            state["raised"] = True
            raise KeyboardInterrupt
        state["noted"] = True
        put(event)

    with handlers_kept(*ours):
        for sig in ours:
            signal.signal(sig, _note)
        yield
    if state["noted"] and not state["raised"]:       # it came after the loop's last read: raised here
        raise KeyboardInterrupt


def run_model(run: str) -> str:
    """The model of a run folder.

    Parameters
    ----------
    run : str
        A run folder of ``gsj train`` (``--resume RUN``).

    Returns
    -------
    str
        ``run/model.zip``.

    Raises
    ------
    UserError
        Naming ``--resume``: not a folder, or no ``model.zip`` in it.
    """
    if not os.path.isdir(run):
        raise UserError(f"--resume: expected a run folder (with model.zip and model.json), got {run!r}")
    path = os.path.join(run, "model.zip")
    if not os.path.isfile(path):
        raise UserError(f"--resume {run}: no model.zip in it")
    return path


def zip_timesteps(path: str) -> int:
    """The step count stored in an SB3 zip (``num_timesteps`` of its ``data`` JSON), read without SB3.

    Parameters
    ----------
    path : str

    Returns
    -------
    int

    Raises
    ------
    UserError
        For a truncated or corrupt zip, naming the file.
    """
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(z.read("data"))
        return int(data["num_timesteps"])
    except (OSError, zipfile.BadZipFile, KeyError, ValueError, TypeError) as exc:
        raise UserError(f"--resume: {path} is not a readable SB3 model ({type(exc).__name__}: {exc})") from None
