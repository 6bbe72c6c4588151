"""Path files: the waypoints of ``gsj follow --path FILE`` (and path suites from a file).

Two formats, by extension:

* ``.json``: ``{"waypoints": [[x, y, z, ax, ay, az], ...]}`` (other top-level keys are ignored);
* ``.csv`` (or ``.txt``): one waypoint a line, six comma-separated numbers ``x, y, z, ax, ay, az``;
  a first line of names (``x,y,z,ax,ay,az``) is read as a header, blank lines and lines starting
  with ``#`` are skipped.

Each waypoint is the tip position p and the approach vector a (base frame), as ``gsj solve --target``;
:func:`path_poses` turns them into (4, 4) poses with :func:`agents.evaluate.target_pose` (the roll about
a follows its convention and is not controlled by the closed form). Every check is made before any
work: one :class:`agents.errors.UserError` line naming the file and the waypoint (JSON: its index in
``waypoints``; CSV: its line number): wrong number of columns, a non-number, NaN or inf, a zero approach
vector, fewer than 2 waypoints.
"""

from __future__ import annotations

import csv
import json
import math
import os

import numpy as np

from gsj_core.atomic import write_text_atomic

from .errors import UserError

__all__ = ["read_path", "check_waypoints", "path_poses", "write_path", "PATH_COLUMNS", "MIN_WAYPOINTS"]

#: the columns of a waypoint
PATH_COLUMNS = ("x", "y", "z", "ax", "ay", "az")
#: the fewest waypoints of a path
MIN_WAYPOINTS = 2


def _row(values, where: str) -> list:
    """Six finite numbers with a non-zero approach, or a UserError naming ``where``."""
    if not isinstance(values, (list, tuple)) or len(values) != 6:
        got = len(values) if isinstance(values, (list, tuple)) else type(values).__name__
        raise UserError(f"{where}: expected 6 numbers x y z ax ay az, got {got}")
    out = []
    for v in values:
        if isinstance(v, bool):
            raise UserError(f"{where}: {v!r} is not a number")
        try:
            f = float(v.strip()) if isinstance(v, str) else float(v)
        except (TypeError, ValueError):
            raise UserError(f"{where}: {v!r} is not a number") from None
        out.append(f)
    if not all(math.isfinite(x) for x in out):
        raise UserError(f"{where}: expected finite numbers, found NaN or inf")
    a = out[3:]
    big = max(abs(x) for x in a)
    if big == 0.0 or big * math.sqrt(sum((x / big) ** 2 for x in a)) < 1e-9:
        raise UserError(f"{where}: the approach vector ax ay az must not be zero")
    return out


def read_path(path, name: str = "--path") -> np.ndarray:
    """The waypoints of a path file, checked (module doc).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.json`` or ``.csv`` / ``.txt`` file.
    name : str, default "--path"
        The flag, for the error.

    Returns
    -------
    numpy.ndarray
        (W, 6) float, W >= MIN_WAYPOINTS: x, y, z, ax, ay, az per waypoint.

    Raises
    ------
    UserError
        One line: ``{name}: {file}: ...`` naming the waypoint where one is at fault.
    """
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".json", ".csv", ".txt"):
        raise UserError(f"{name}: {path}: expected a .json or .csv path file")
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise UserError(f"{name}: {path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{name}: {path}: cannot read it ({getattr(exc, 'strerror', None) or exc})") from None
    rows = _json_rows(text, path, name) if ext == ".json" else _csv_rows(text, path, name)
    if len(rows) < MIN_WAYPOINTS:
        raise UserError(f"{name}: {path}: expected at least {MIN_WAYPOINTS} waypoints, got {len(rows)}")
    return np.array(rows, float)


def _json_rows(text, path, name):
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{name}: {path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(doc, dict) or "waypoints" not in doc:
        raise UserError(f'{name}: {path}: expected an object {{"waypoints": [[x, y, z, ax, ay, az], ...]}}')
    return check_waypoints(doc["waypoints"], f"{name}: {path}").tolist()


def check_waypoints(waypoints, where: str) -> np.ndarray:
    """A JSON list of waypoints checked as a path file's (module doc), e.g. a path-suite file's inline
    ``"waypoints"``.

    Parameters
    ----------
    waypoints : list
        ``[[x, y, z, ax, ay, az], ...]``.
    where : str
        Named in the error, before ``waypoints[k]``.

    Returns
    -------
    numpy.ndarray
        (W, 6) float (the count is not checked: :func:`read_path` does that).

    Raises
    ------
    UserError
        One line naming ``where`` and the waypoint.
    """
    if not isinstance(waypoints, list):
        raise UserError(f"{where}: expected waypoints to be a list of [x, y, z, ax, ay, az]")
    return np.array([_row(w, f"{where}: waypoints[{k}]") for k, w in enumerate(waypoints)], float).reshape(-1, 6)


def _csv_rows(text, path, name):
    rows = []
    for lineno, fields in enumerate(csv.reader(text.splitlines()), start=1):
        if not fields or all(not f.strip() for f in fields) or fields[0].lstrip().startswith("#"):
            continue
        if not rows and [f.strip().lower() for f in fields] == list(PATH_COLUMNS):
            continue                                    # the header line
        rows.append(_row(fields, f"{name}: {path}: line {lineno}"))
    return rows


def path_poses(rows) -> np.ndarray:
    """Waypoints (W, 6) as tip poses (W, 4, 4), each by :func:`agents.evaluate.target_pose`.

    Parameters
    ----------
    rows : array_like
        (W, 6) x, y, z, ax, ay, az (checked, e.g. by :func:`read_path`).

    Returns
    -------
    numpy.ndarray
        (W, 4, 4).
    """
    from .evaluate import target_pose

    arr = np.asarray(rows, float)
    if arr.ndim != 2 or arr.shape[1] != 6:
        raise ValueError(f"rows: expected shape (W, 6), got {arr.shape}")
    return np.stack([target_pose(r[:3], r[3:]) for r in arr])


def write_path(path, rows) -> None:
    """Write waypoints as a path file (``.json`` or ``.csv``, by extension; :func:`read_path` reads it back).

    Parameters
    ----------
    path : str or os.PathLike
    rows : array_like
        (W, 6) x, y, z, ax, ay, az.
    """
    path = os.fspath(path)
    arr = np.asarray(rows, float)
    if arr.ndim != 2 or arr.shape[1] != 6:
        raise ValueError(f"rows: expected shape (W, 6), got {arr.shape}")
    if path.lower().endswith(".json"):
        body = ",\n".join("    [" + ", ".join(f"{x:.6f}" for x in r) + "]" for r in arr)
        text = '{"waypoints": [\n' + body + "\n]}\n"
    elif path.lower().endswith(".csv"):
        text = ",".join(PATH_COLUMNS) + "\n" + "".join(",".join(f"{x:.6f}" for x in r) + "\n" for r in arr)
    else:
        raise ValueError(f"path: expected a .json or .csv file name, got {path!r}")
    write_text_atomic(path, text)
