"""The process-level console of the ``gsj`` command: pybullet's C-level chatter kept off the terminal.

pybullet writes from C, straight to file descriptors 1 and 2 (its ``pybullet build time`` banner, and
``b3Warning[...]`` / ``b3Error[...]`` / ``b3Printf`` headers (sometimes after a stray character) each
followed by one message line, often without a newline, so that gsj's own one-line error ran into it). :class:`PybulletFilter` points fds 1
and 2 at pipes read by a thread, which drops exactly those lines and forwards every other byte, and gives
Python's ``sys.stdout`` / ``sys.stderr`` the original descriptors: gsj's output is not filtered at all.

Used only by the console entry point (:func:`agents.cli.console`); an in-process ``agents.cli.main``
(tests, notebooks) leaves the descriptors alone. Its pump threads hold no lock and only read and write file
descriptors, so a process may fork while they run (:func:`fork_safe_threads`, read by
:func:`agents.start_method.default_start_method`).

:func:`progress_bar` is the bar of gsj's long loops: ``tqdm.auto`` without tqdm's monitor thread, which
every tqdm bar (even a disabled one) starts otherwise and which would make a later parallel evaluation
spawn its workers instead of forking them.
"""

from __future__ import annotations

import io
import os
import re
import select
import sys
import threading

__all__ = ["PybulletFilter", "is_pybullet_line", "fork_safe_threads", "progress_bar"]

#: the pump threads of the active PybulletFilter(s)
_PUMPS: set = set()


def fork_safe_threads() -> frozenset:
    """The threads of this module now running that a fork may leave behind: the pumps of an active
    :class:`PybulletFilter` (no lock held, only ``select``, ``os.read`` and ``os.write`` on their own
    descriptors; a forked child writes to the same pipes, which they keep filtering).

    Returns
    -------
    frozenset of threading.Thread
    """
    return frozenset(t for t in _PUMPS if t.is_alive())


def progress_bar(**kwargs):
    """A ``tqdm.auto`` progress bar that starts no monitor thread (module doc).

    tqdm's monitor only lowers ``miniters`` of a bar that has not refreshed for ``maxinterval`` (10 s);
    these bars take ``miniters=1`` unless told (every update may refresh, at most every ``mininterval``), so
    slow items after fast ones still show at once.

    Parameters
    ----------
    **kwargs
        tqdm's arguments (``total``, ``desc``, ``unit``, ``disable``, ...).

    Returns
    -------
    tqdm.auto.tqdm
    """
    kwargs.setdefault("miniters", 1)
    return _bar_class()(**kwargs)


def _bar_class():
    global _BAR
    if _BAR is None:
        from tqdm.auto import tqdm

        class _Bar(tqdm):
            monitor_interval = 0          # no TMonitor thread (tqdm's documented switch)

        _BAR = _Bar
    return _BAR


_BAR = None

#: a line pybullet prints on its own (dropped), and the headers whose next line is their message
_BANNER = re.compile(rb"^(pybullet build time:|argv\[0\]=|startThreads|Warning: .*TinyRenderer)")
_HEADER = re.compile(rb"b3(Warning|Error|Printf)\[[^\]]*\]:?\s*$")
_INLINE = re.compile(rb"b3(Warning|Error|Printf)\[")


def is_pybullet_line(line: bytes) -> bool:
    """Whether one output line is pybullet's own (a banner, or a ``b3Warning[...]`` header line).

    Parameters
    ----------
    line : bytes
        One line, without its newline.

    Returns
    -------
    bool
    """
    s = line.lstrip()
    return bool(_BANNER.match(s) or _INLINE.search(s))


class _Pump(threading.Thread):
    """Copies ``src`` (a pipe) to ``dst`` (a file descriptor), line by line, without pybullet's lines.

    It ends at the pipe's end of file, or once :meth:`finish` was called and every byte written before
    is forwarded: a child process that outlives the filter (multiprocessing's resource tracker, started
    by ``gsj evaluate --workers``, lives until this process exits) holds the pipe's write end open, so
    the end of file would come only then."""

    def __init__(self, src: int, dst: int):
        super().__init__(daemon=True)
        self.src, self.dst = src, dst
        self._wake_r, self._wake_w = os.pipe()

    def finish(self) -> None:
        """Forward what the pipe holds now, then end (called once fd 1 / 2 is restored)."""
        os.write(self._wake_w, b"x")

    def run(self) -> None:
        buf, skip_next, finishing = b"", False, False
        while True:
            if not finishing:
                ready = select.select([self.src, self._wake_r], [], [])[0]
                if self._wake_r in ready:
                    finishing = True
                    os.set_blocking(self.src, False)      # what is in the pipe now, then the end
                if self.src not in ready and not finishing:
                    continue
            try:
                chunk = os.read(self.src, 65536)
            except BlockingIOError:
                break
            if not chunk:
                break
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for ln in lines:
                skip_next = self._emit(ln + b"\n", skip_next)
        if buf:
            self._emit(buf, skip_next)
        os.close(self.src)

    def close(self) -> None:
        """Close the wake-up pipe (after the pump ended)."""
        for fd in (self._wake_r, self._wake_w):
            os.close(fd)

    def _emit(self, line: bytes, skip_next: bool) -> bool:
        body = line.rstrip(b"\r\n")
        if skip_next:                 # the message line of a b3Warning[...]: header
            return False
        if _HEADER.search(body):
            return True
        if is_pybullet_line(body):
            return False
        os.write(self.dst, line)
        return False


class PybulletFilter:
    """Context manager: fds 1 and 2 filtered of pybullet's lines while it is active.

    Python's ``sys.stdout`` and ``sys.stderr`` write to duplicates of the original descriptors (not
    filtered); child processes and C code write to the pipes (filtered). On exit everything written is
    forwarded before the descriptors are restored.
    """

    def __init__(self):
        self._saved = {}
        self._pumps = []
        self._streams = None

    def __enter__(self) -> "PybulletFilter":
        for s in (sys.stdout, sys.stderr):
            s.flush()
        self._streams = (sys.stdout, sys.stderr)
        new = []
        for fd in (1, 2):
            keep = os.dup(fd)
            r, w = os.pipe()
            os.dup2(w, fd)
            os.close(w)
            self._saved[fd] = keep
            pump = _Pump(r, keep)
            pump.start()
            self._pumps.append(pump)
            _PUMPS.add(pump)
            new.append(io.TextIOWrapper(io.FileIO(os.dup(keep), "w"), encoding=sys.stdout.encoding or "utf-8",
                                        errors="backslashreplace", line_buffering=True, write_through=True))
        sys.stdout, sys.stderr = new
        return self

    def __exit__(self, *exc) -> None:
        for s in (sys.stdout, sys.stderr):
            try:
                s.flush()
            except (OSError, ValueError):
                pass
        out, err = sys.stdout, sys.stderr
        sys.stdout, sys.stderr = self._streams
        for fd, keep in self._saved.items():
            os.dup2(keep, fd)           # closes the pipe's write end held by fd (children may hold others)
        for pump in self._pumps:
            pump.finish()
        for pump in self._pumps:
            pump.join(timeout=5.0)
            if not pump.is_alive():
                pump.close()
                _PUMPS.discard(pump)
        for fd, keep in self._saved.items():
            os.close(keep)
        for s in (out, err):
            try:
                s.close()
            except (OSError, ValueError):
                pass
