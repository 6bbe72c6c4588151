"""Numba's on-disk cache kept in step with the sources (called first by ``gsj_core`` and ``gsj_env``: the
kernels of gsj_env.meshbvh, meshrays and boxes).

Kernels compiled with ``cache=True`` are stored in the package's ``__pycache__`` and reused while the
*file that defines each kernel* is unchanged (numba compares that one file's modification time and
size). A kernel that calls kernels of other files (``ik.ik_batch`` calls ``kernels`` and ``ik_joint``)
has them compiled into it, so after an edit of ``kernels.py`` alone (a ``git pull``, a checkout) the cached
``ik_batch`` would still run the old code. :func:`refresh_cache` therefore keeps a digest of every source
file of the package beside the cache and deletes the package's numba cache files when the digest changes:
the next call compiles afresh (the first-call cost of benchmarks/README.md), never a stale kernel.
"""

from __future__ import annotations

import contextlib
import glob
import hashlib
import os

__all__ = ["refresh_cache", "STAMP"]

#: the digest file inside the package's ``__pycache__``
STAMP = "numba-sources.sha256"


def refresh_cache(package_dir: str) -> bool:
    """Delete the numba cache of ``package_dir`` if any of its ``.py`` files changed since it was stamped.

    Parameters
    ----------
    package_dir : str
        A package folder (``os.path.dirname(__file__)`` of its ``__init__``).

    Returns
    -------
    bool
        True when cache files were deleted (the sources changed), False otherwise, or when the folder
        cannot be written (an installed read-only package: numba then caches elsewhere, per its own rules).
    """
    digest = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(package_dir, "*.py"))):
        digest.update(os.path.basename(path).encode())
        with open(path, "rb") as fh:
            digest.update(fh.read())
    text = digest.hexdigest()
    cache = os.path.join(package_dir, "__pycache__")
    stamp = os.path.join(cache, STAMP)
    with contextlib.suppress(OSError):
        with open(stamp, encoding="ascii") as fh:
            if fh.read().strip() == text:
                return False
    stale = glob.glob(os.path.join(cache, "*.nbi")) + glob.glob(os.path.join(cache, "*.nbc"))
    try:
        os.makedirs(cache, exist_ok=True)
        for path in stale:
            with contextlib.suppress(FileNotFoundError):      # another process may have removed it
                os.unlink(path)
        tmp = f"{stamp}.{os.getpid()}"
        with open(tmp, "w", encoding="ascii") as fh:
            fh.write(text + "\n")
        os.replace(tmp, stamp)
    except OSError:
        return False
    return bool(stale)
