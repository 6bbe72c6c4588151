"""Run control of ``gsj train``: signals turned into a clean stop, and the files of a run folder to resume.

:func:`interrupt_on_signals` makes SIGTERM stop a training as Ctrl-C does (a KeyboardInterrupt that
:func:`agents.train.train` catches to save the model); :func:`signals_ignored` protects the saving.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import threading

from .errors import UserError

__all__ = ["interrupt_on_signals", "signals_ignored", "run_model", "zip_timesteps"]


@contextlib.contextmanager
def interrupt_on_signals():
    """Context manager: SIGTERM raises KeyboardInterrupt (as SIGINT does) inside the block.

    The old handler is restored afterwards. Outside the main thread (where Python cannot set handlers)
    the block runs unchanged.

    Yields
    ------
    None
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _raise(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    old = signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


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
    old = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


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
