"""Arm files: the keys of an arm dict, their checks, and reading / writing JSON and YAML (docs/arms.md).

``gsj_core.Chain.from_dict`` / ``from_file`` / ``to_file`` use these; every error is one line naming the
key as the user wrote it (and the file) and what was expected.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping

import numpy as np
import yaml

__all__ = ["ARM_KEYS", "ARM_DEFAULTS", "ArmKeyError", "arm_kwargs", "read_arm_mapping", "arm_text"]

_HALF_PI = np.pi / 2
#: the paper's values, taken for absent keys (as Chain.uniform's defaults)
ARM_DEFAULTS = {"length": 1.0, "twist_deg": 9.0, "limit_deg": 25.0, "link_radius": 0.2}

#: every key of an arm file, grouped by the quantity it sets (one key per group at most)
ARM_KEYS = {
    "n": ("n",),
    "lengths": ("length", "lengths"),
    "twists": ("twist_deg", "twists_deg", "twist", "twists"),
    "limit": ("limit_deg", "limit"),
    "beta": ("beta_limits_deg", "beta_limits"),
    "gamma": ("gamma_limits_deg", "gamma_limits"),
    "link_radius": ("link_radius",),
}
_KNOWN = tuple(k for keys in ARM_KEYS.values() for k in keys)
_SUFFIXES = {".json": "JSON", ".yaml": "YAML", ".yml": "YAML"}


class ArmKeyError(ValueError):
    """A bad key or value of an arm dict; the message names the key (Chain.from_dict puts the source in
    front)."""


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(key: str, value, what: str) -> float:
    """A finite real number (int or float, not bool, not a string)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        hint = ""
        if isinstance(value, str):
            hint = " (text, not a number)"
            if "e" in value.lower() and "." not in value and _is_float(value):
                hint = " (text: YAML reads 2e-1 as text, write 2.0e-1)"
        raise ArmKeyError(f"arm key '{key}': expected {what}, got {_short(value)}{hint}")
    x = float(value)
    if not np.isfinite(x):
        raise ArmKeyError(f"arm key '{key}': expected {what}, got {_short(value)}")
    return x


def _numbers(key: str, value, n: int, what: str) -> np.ndarray:
    """A list of n finite numbers."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise ArmKeyError(f"arm key '{key}': expected a list of {n} numbers (one per joint), got {_short(value)}")
    if len(value) != n:
        raise ArmKeyError(f"arm key '{key}': expected a list of {n} numbers (one per joint, n = {n}), "
                          f"got {len(value)}")
    return np.array([_number(key, v, what) for v in value])


def _limits(key: str, value, n: int) -> tuple[np.ndarray, np.ndarray]:
    """One ``[lo, hi]`` for all joints or n pairs, in the key's unit; returned in radians."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    bound = _bound(key)
    what = f"[lo, hi] with -{bound} < lo < hi < {bound}"
    shape_msg = f"arm key '{key}': expected one {what} for all joints or {n} such pairs (one per joint)"
    if not isinstance(value, (list, tuple)) or not value:
        raise ArmKeyError(f"{shape_msg}, got {_short(value)}")
    if all(isinstance(v, (list, tuple)) for v in value):
        if len(value) != n:
            raise ArmKeyError(f"{shape_msg}, got {len(value)} pairs")
        pairs = value
    else:
        pairs = [value] * n
    if any(not isinstance(p, (list, tuple)) or len(p) != 2 for p in pairs):
        raise ArmKeyError(f"{shape_msg}, got {_short(value)}")
    arr = np.array([[_number(key, v, "numbers " + what) for v in p] for p in pairs])
    lo, hi = _to_rad(key, arr[:, 0]), _to_rad(key, arr[:, 1])
    bad = np.flatnonzero(~((-_HALF_PI < lo) & (lo < hi) & (hi < _HALF_PI)))
    if bad.size:
        j = int(bad[0])
        note = " (lo = hi in radians)" if arr[j, 0] < arr[j, 1] and lo[j] == hi[j] else ""
        raise ArmKeyError(f"arm key '{key}': expected {what} at every joint, got {arr[j].tolist()} at joint "
                          f"{j + 1}{note}")
    return lo, hi


def _to_rad(key: str, x):
    """Radians from the unit of ``key`` (degrees for keys ending in ``_deg``)."""
    return np.deg2rad(x) if key.endswith("_deg") else x


def _bound(key: str) -> str:
    return "90" if key.endswith("_deg") else "pi/2"


def arm_kwargs(d) -> dict:
    """The keyword arguments of ``Chain(...)`` that an arm dict describes (docs/arms.md).

    Parameters
    ----------
    d : Mapping
        An arm dict (keys of ``ARM_KEYS``).

    Returns
    -------
    dict
        ``n``, ``lengths``, ``twists``, ``beta_lo``, ``beta_hi``, ``gamma_lo``, ``gamma_hi`` (radians, arrays
        of shape (n,)) and ``link_radius``.

    Raises
    ------
    ArmKeyError
        One line naming the key and what was expected.
    """
    if not isinstance(d, Mapping):
        raise ArmKeyError(f"arm: expected a mapping of keys ({', '.join(_KNOWN)}), got {type(d).__name__}")
    for key in d:
        if key not in _KNOWN:
            raise ArmKeyError(f"arm key {key!r}: unknown; expected one of {', '.join(_KNOWN)}")
    for keys in ARM_KEYS.values():
        given = [k for k in keys if k in d]
        if len(given) > 1:
            raise ArmKeyError(f"arm keys {', '.join(repr(k) for k in given)}: expected one of them (they set the "
                              f"same quantity)")
    if "n" not in d:
        raise ArmKeyError("arm key 'n': missing; expected the number of universal joints (an integer >= 3)")
    n = d["n"]
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 3:
        raise ArmKeyError(f"arm key 'n': expected an integer >= 3 (the number of universal joints), got {_short(n)}")
    n = int(n)

    if "lengths" in d:
        lengths = _numbers("lengths", d["lengths"], n, "positive link lengths")
        key = "lengths"
    else:
        lengths = np.full(n, _number("length", d.get("length", ARM_DEFAULTS["length"]), "a positive link length"))
        key = "length"
    if np.any(lengths <= 0):
        raise ArmKeyError(f"arm key '{key}': expected link lengths > 0, got {_short(d[key])}")

    twist_key = next((k for k in ARM_KEYS["twists"] if k in d), None)
    if twist_key is None:
        twists = np.full(n, np.deg2rad(ARM_DEFAULTS["twist_deg"]))
    else:
        what = f"twists alpha in [-{_bound(twist_key)}, {_bound(twist_key)}]"
        if twist_key.startswith("twists"):
            twists = _to_rad(twist_key, _numbers(twist_key, d[twist_key], n, what))
        else:
            twists = np.full(n, _to_rad(twist_key, _number(twist_key, d[twist_key], what)))
        if np.any(np.abs(twists) > _HALF_PI):
            raise ArmKeyError(f"arm key '{twist_key}': expected {what}, got {_short(d[twist_key])}")

    limit_key = next((k for k in ARM_KEYS["limit"] if k in d), None)
    if limit_key is not None and all(any(k in d for k in ARM_KEYS[a]) for a in ("beta", "gamma")):
        raise ArmKeyError(f"arm key '{limit_key}': unused, both the beta and the gamma limits are given; "
                          f"expected it only where one of them is absent")
    if limit_key is None:
        limit_key, lim_value = "limit_deg", ARM_DEFAULTS["limit_deg"]
    else:
        lim_value = d[limit_key]
    what = f"a limit in (0, {_bound(limit_key)})"
    lim = _to_rad(limit_key, _number(limit_key, lim_value, what))
    if not (0 < lim < _HALF_PI):
        raise ArmKeyError(f"arm key '{limit_key}': expected {what}, got {_short(lim_value)}")
    out = {}
    for angle in ("beta", "gamma"):
        key = next((k for k in ARM_KEYS[angle] if k in d), None)
        if key is None:
            lo, hi = np.full(n, -lim), np.full(n, lim)
        else:
            lo, hi = _limits(key, d[key], n)
        out[f"{angle}_lo"], out[f"{angle}_hi"] = lo, hi
    radius = _number("link_radius", d.get("link_radius", ARM_DEFAULTS["link_radius"]), "a link radius > 0")
    if radius <= 0:
        raise ArmKeyError(f"arm key 'link_radius': expected a link radius > 0, got {_short(d['link_radius'])}")
    return dict(n=n, lengths=lengths, twists=twists, link_radius=radius, **out)


def _format(path) -> str:
    suffix = os.path.splitext(os.fspath(path))[1].lower()
    if suffix not in _SUFFIXES:
        raise ValueError(f"{os.fspath(path)}: expected an arm file ending in .json, .yaml or .yml")
    return _SUFFIXES[suffix]


def _no_repeats_json(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise ArmKeyError(f"key {key!r} given twice")
        out[key] = value
    return out


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a key given twice in one mapping (safe_load keeps the last)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise ArmKeyError(f"key {key!r} given twice (line {key_node.start_mark.line + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_arm_mapping(path) -> dict:
    """The top-level mapping of a JSON (``.json``) or YAML (``.yaml``, ``.yml``) arm file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        One line naming the file: an unknown suffix, missing or unreadable, not valid JSON/YAML, a key given
        twice, not a mapping at the top.
    """
    name = os.fspath(path)
    kind = _format(path)
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise ValueError(f"{name}: cannot read the arm file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: cannot read the arm file (not UTF-8 text: {exc.reason})") from None
    try:
        if kind == "JSON":
            data = json.loads(text, object_pairs_hook=_no_repeats_json)
        else:
            data = yaml.load(text, Loader=_UniqueKeyLoader)   # noqa: S506 (a SafeLoader)
    except ArmKeyError as exc:
        raise ValueError(f"{name}: not a valid arm file: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{name}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") from None
    except yaml.YAMLError as exc:
        if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
            mark = exc.problem_mark
            detail = f"{exc.problem} at line {mark.line + 1} column {mark.column + 1}"
        else:
            detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"{name}: not valid YAML ({detail})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{name}: expected a mapping of arm keys at the top (n, length, ...), "
                         f"got {type(data).__name__}")
    return data


def arm_text(path, d: dict) -> str:
    """An arm dict as the text of a JSON or YAML file, by the suffix of ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        Only its suffix is used (``.json``, ``.yaml``, ``.yml``).
    d : dict
        Plain Python values (``Chain.to_dict``); floats are written with ``repr`` (exact).

    Returns
    -------
    str
    """
    if _format(path) == "JSON":
        return json.dumps(d, indent=2) + "\n"
    return yaml.safe_dump(d, sort_keys=False, default_flow_style=None)
