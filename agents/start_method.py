"""How parallel evaluations start their local workers (:mod:`agents.parallel`, :mod:`agents.evaluate_path`):
``fork`` on Linux while this process runs no other thread and has not loaded Ray, else ``spawn``, and why.
"""

from __future__ import annotations

import sys
import threading
import warnings

__all__ = ["default_start_method", "start_method_for"]


def default_start_method(say: bool = False) -> str:
    """How :func:`agents.parallel.run_suite_parallel` starts local workers unless told: ``"fork"`` on Linux
    while this process runs no other thread and has not imported Ray (:mod:`agents.parallel`'s module doc:
    why), else ``"spawn"``.

    The console's pumps (``gsj``'s filter of pybullet's lines) do not count:
    :func:`agents.console.fork_safe_threads`.

    Parameters
    ----------
    say : bool, default False
        Warn (``RuntimeWarning``, one line on the ``gsj`` console) when Linux spawns, naming why: the
        caller is about to start workers, which will import gsj and build the suite again.

    Returns
    -------
    str
    """
    from .console import fork_safe_threads

    if not sys.platform.startswith("linux"):
        return "spawn"
    safe = fork_safe_threads()
    others = [t.name for t in threading.enumerate() if t is not threading.main_thread() and t not in safe]
    if threading.current_thread() is not threading.main_thread():
        why = f"called from the thread {threading.current_thread().name!r}, not the main one"
    elif others:
        why = f"this process runs other threads ({', '.join(sorted(others))})"
    elif "ray" in sys.modules:
        why = "Ray is loaded in this process (its gRPC core is not fork-safe)"
    else:
        return "fork"
    if say:
        warnings.warn(f"local workers spawned, not forked: {why}; each imports gsj and builds the suite and the "
                      f"planners before its first target", RuntimeWarning, stacklevel=2)
    return "spawn"


def start_method_for(start_method: str | None, say: bool = False) -> str:
    """A parallel evaluation's ``start_method`` argument checked, None meaning :func:`default_start_method`.

    Parameters
    ----------
    start_method : {"spawn", "forkserver", "fork"} or None
    say : bool, default False
        As :func:`default_start_method`'s (for None).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        For another method.
    """
    if start_method is None:
        return default_start_method(say=say)
    if start_method not in ("spawn", "forkserver", "fork"):
        raise ValueError(f"start_method: expected 'spawn', 'forkserver' or 'fork', got {start_method!r}")
    return start_method
