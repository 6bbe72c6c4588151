"""Atomic file writes: a file appears complete or not at all (temp file in the same folder + ``os.replace``).

Every file gsj writes for a user (arm files and URDFs here, the paper reproduction's outputs, models,
numpy exports, JSON results and pictures in agents) goes through :func:`atomic_path`, so a crash, a full
disk or a signal in the middle of a write never leaves a half-written file that then loads. The file gets
the permissions a plain ``open(path, "w")`` would give it (``0o666`` less the umask).

    with atomic_path("runs/x/model.zip") as tmp:   # tmp: runs/x/.model.zip.<random>.zip
        model.save(tmp)
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile

__all__ = ["atomic_path", "write_json_atomic", "write_text_atomic", "copy_atomic"]


@contextlib.contextmanager
def atomic_path(path: str):
    """A temporary path beside ``path`` (same folder, same extension); moved onto ``path`` on success.

    On an exception inside the block the temporary file is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str
        The file to write; its folder must exist.

    Yields
    ------
    str
        The temporary path to write (its extension is ``path``'s, for writers that append one, such as
        ``numpy.savez`` and SB3's ``save``).
    """
    d, base = os.path.split(os.path.abspath(path))
    ext = os.path.splitext(base)[1]
    fd, tmp = tempfile.mkstemp(prefix=f".{base}.", suffix=ext, dir=d)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())            # mkstemp's file is 0o600
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: str, text: str) -> str:
    """Write ``text`` (UTF-8) to ``path`` atomically.

    Parameters
    ----------
    path : str
    text : str

    Returns
    -------
    str
        ``path``.
    """
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return path


def write_json_atomic(path: str, obj, **dump_kwargs) -> str:
    """``json.dump(obj)`` to ``path`` atomically (a trailing newline added).

    Parameters
    ----------
    path : str
    obj : object
        JSON-serialisable.
    **dump_kwargs
        Passed to ``json.dump`` (``indent``, ``allow_nan`` ...).

    Returns
    -------
    str
        ``path``.
    """
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(obj, fh, **dump_kwargs)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
    return path


def copy_atomic(src: str, dst: str) -> str:
    """Copy ``src`` to ``dst`` atomically.

    Parameters
    ----------
    src, dst : str

    Returns
    -------
    str
        ``dst``.
    """
    import shutil

    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)
    return dst
