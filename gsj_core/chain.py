"""The arm: n identical universal joints (UJ), n links (paper Section 2, Figure 1).

Link ``i`` has length ``l_i`` and a constant twist ``alpha_i`` about its own axis; UJ ``i`` turns by
``beta_i`` about ``y_{i-1}`` and ``gamma_i`` about ``x_{i-1}`` (Eq. 1). The joint limits are a box per
joint, ``beta_lo[i] <= beta_i <= beta_hi[i]`` and likewise for gamma (the paper: +/-25 deg, a box, not a
cone). ``link_radius`` is the envelope radius delta of every link (Eq. 16), used by collision checks.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import yaml

from ._validate import finite_array

__all__ = ["Chain", "ARM_KEYS", "ARM_DEFAULTS"]

_HALF_PI = np.pi / 2


def _per_joint(name: str, value, n: int) -> np.ndarray:
    arr = finite_array(name, value)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or an array of shape ({n},), got shape {arr.shape}")
    arr = arr.astype(float, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Chain:
    """A 2n-DOF arm of n universal joints.

    Attributes
    ----------
    n : int
        Number of universal joints (and links), ``n >= 3``.
    lengths : (n,) array
        Link lengths ``l_1 .. l_n`` (> 0).
    twists : (n,) array
        Constant twist ``alpha_i`` of link i about its axis, radians, in ``[-pi/2, pi/2]`` (Eq. 5).
    beta_lo, beta_hi, gamma_lo, gamma_hi : (n,) arrays
        Joint limits in radians, strictly inside ``(-pi/2, pi/2)`` (the range of Eq. 6), ``lo < hi``.
    link_radius : float
        Envelope radius delta of every link (> 0).
    """

    n: int
    lengths: np.ndarray
    twists: np.ndarray
    beta_lo: np.ndarray
    beta_hi: np.ndarray
    gamma_lo: np.ndarray
    gamma_hi: np.ndarray
    link_radius: float = 0.2

    def __init__(self, n, lengths, twists, beta_lo, beta_hi, gamma_lo, gamma_hi, link_radius=0.2):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise ValueError(f"n: expected an integer >= 3, got {n!r}")
        n = int(n)
        if n < 3:
            raise ValueError(f"n: expected an integer >= 3 (the closed form needs three joints), got {n}")
        lengths = _per_joint("lengths", lengths, n)
        if np.any(lengths <= 0):
            raise ValueError(f"lengths: expected every link length > 0, got {lengths.tolist()}")
        twists = _per_joint("twists", twists, n)
        if np.any(np.abs(twists) > _HALF_PI):
            raise ValueError(f"twists: expected every alpha in [-pi/2, pi/2], got {twists.tolist()}")
        limits = {}
        for name, value in (("beta_lo", beta_lo), ("beta_hi", beta_hi), ("gamma_lo", gamma_lo), ("gamma_hi", gamma_hi)):
            arr = _per_joint(name, value, n)
            if np.any(np.abs(arr) >= _HALF_PI):
                raise ValueError(f"{name}: expected every limit strictly inside (-pi/2, pi/2), got {arr.tolist()}")
            limits[name] = arr
        for angle in ("beta", "gamma"):
            lo, hi = limits[f"{angle}_lo"], limits[f"{angle}_hi"]
            if np.any(lo >= hi):
                raise ValueError(f"{angle}_lo, {angle}_hi: expected lo < hi at every joint, got lo={lo.tolist()}, hi={hi.tolist()}")
        radius = finite_array("link_radius", link_radius)
        if radius.ndim != 0 or float(radius) <= 0:
            raise ValueError(f"link_radius: expected a positive scalar, got {link_radius!r}")
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "twists", twists)
        for name, arr in limits.items():
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "link_radius", float(radius))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def uniform(cls, n: int, length: float = 1.0, twist: float = np.deg2rad(9.0),
                limit: float = np.deg2rad(25.0), link_radius: float = 0.2) -> "Chain":
        """n identical links and joints; defaults are the paper's (l = 1, alpha = 9 deg, +/-25 deg box,
        envelope 0.2)."""
        lim = finite_array("limit", limit)
        if lim.ndim != 0 or not (0 < float(lim) < _HALF_PI):
            raise ValueError(f"limit: expected a scalar in (0, pi/2), got {limit!r}")
        lim = float(lim)
        return cls(n, length, twist, -lim, lim, -lim, lim, link_radius)

    @classmethod
    def paper(cls) -> "Chain":
        """The arm of the paper's Section 4: n = 5, l_i = 1.0, alpha_i = 9 deg, |beta|, |gamma| <= 25 deg,
        link envelope delta = 0.2."""
        return cls.uniform(5)

    # ------------------------------------------------------------------ arm files (dicts, JSON, YAML)
    @classmethod
    def from_dict(cls, d: Mapping, source: str | None = None) -> "Chain":
        """The arm described by a dict in the arm-file format (docs/arms.md).

        Parameters
        ----------
        d : Mapping
            ``n`` (required, integer >= 3) and optionally: the links ``length`` (one for all) or
            ``lengths`` (one per link), the twists ``twist_deg`` / ``twists_deg`` (or in radians
            ``twist`` / ``twists``), the joint limits ``limit_deg`` (symmetric, every angle) and
            ``beta_limits_deg`` / ``gamma_limits_deg`` (one ``[lo, hi]`` for all joints or one pair per
            joint; in radians ``limit``, ``beta_limits``, ``gamma_limits``), and ``link_radius`` (the
            envelope delta, Eq. 16). Absent keys take the paper's values (l = 1, alpha = 9 deg,
            +/-25 deg, delta = 0.2), as :meth:`uniform` does. ``limit_deg`` sets the angle whose own
            limits key is absent.
        source : str, optional
            Where the dict came from (a file name), put in front of every error message.

        Returns
        -------
        Chain

        Raises
        ------
        ValueError
            One line naming the key and what was expected: an unknown key, a missing ``n``, a value that
            is not a number, not finite, out of range, a list of the wrong length, ``lo >= hi``, or two
            keys for the same quantity.
        """
        return _chain_from_dict(cls, d, source)

    def to_dict(self, degrees: bool = False) -> dict:
        """The arm as an arm-file dict (plain Python numbers): ``Chain.from_dict(c.to_dict())``
        rebuilds ``c`` exactly (every float to full precision).

        Parameters
        ----------
        degrees : bool, default False
            Angles in degrees (``twist_deg``, ``limit_deg``, ...), the form people write. Converting
            radians to degrees and back can change the last bit, so only the radians form
            (``twist``, ``limit``, ...) round-trips exactly.

        Returns
        -------
        dict
            The shortest form: one value where every joint has the same (``length``, ``twist``,
            ``limit`` for a symmetric box equal for beta and gamma, one ``[lo, hi]`` for
            ``beta_limits`` / ``gamma_limits``), else one value per joint.
        """
        conv = (lambda a: np.rad2deg(a)) if degrees else (lambda a: a)
        suffix = "_deg" if degrees else ""
        out = {"n": self.n}
        if _all_equal(self.lengths):
            out["length"] = float(self.lengths[0])
        else:
            out["lengths"] = self.lengths.tolist()
        tw = conv(self.twists)
        if _all_equal(tw):
            out["twist" + suffix] = float(tw[0])
        else:
            out["twists" + suffix] = tw.tolist()
        lims = [conv(a) for a in (self.beta_lo, self.beta_hi, self.gamma_lo, self.gamma_hi)]
        b_lo, b_hi, g_lo, g_hi = lims
        if (_all_equal(np.concatenate(lims[1::2]))
                and np.array_equal(b_lo, -b_hi) and np.array_equal(g_lo, -g_hi)):
            out["limit" + suffix] = float(b_hi[0])
        else:
            for angle, lo, hi in (("beta", b_lo, b_hi), ("gamma", g_lo, g_hi)):
                if _all_equal(lo) and _all_equal(hi):
                    out[f"{angle}_limits{suffix}"] = [float(lo[0]), float(hi[0])]
                else:
                    out[f"{angle}_limits{suffix}"] = np.stack([lo, hi], axis=1).tolist()
        out["link_radius"] = self.link_radius
        return out

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "Chain":
        """The arm of an arm file: JSON (``.json``) or YAML (``.yaml``, ``.yml``), format as
        :meth:`from_dict`.

        Parameters
        ----------
        path : str or os.PathLike
            The file.

        Returns
        -------
        Chain

        Raises
        ------
        ValueError
            One line naming the file: missing or unreadable, not valid JSON/YAML, a repeated key, not a
            mapping at the top, or any error of :meth:`from_dict`.
        """
        return cls.from_dict(_read_mapping(path), source=str(os.fspath(path)))

    def to_file(self, path: str | os.PathLike, degrees: bool = False) -> None:
        """Write :meth:`to_dict` as JSON (``.json``) or YAML (``.yaml``, ``.yml``); with ``degrees=False``
        :meth:`from_file` reads back exactly this arm.

        Parameters
        ----------
        path : str or os.PathLike
            The file (its suffix picks the format); overwritten.
        degrees : bool, default False
            As in :meth:`to_dict`.

        Raises
        ------
        ValueError
            An unknown suffix, or a file that cannot be written (naming the file).
        """
        text = _dump_mapping(path, self.to_dict(degrees=degrees))
        try:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        except OSError as exc:
            raise ValueError(f"{os.fspath(path)}: cannot write the arm file ({exc.strerror or exc})") from None

    def same_as(self, other: "Chain") -> bool:
        """True when ``other`` is a Chain with exactly (bit for bit) the same n, lengths, twists, limits and
        link radius.

        Parameters
        ----------
        other : Chain

        Returns
        -------
        bool
        """
        if not isinstance(other, Chain) or other.n != self.n or other.link_radius != self.link_radius:
            return False
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in _ARRAY_FIELDS)

    # ------------------------------------------------------------------ derived
    @property
    def n_distances(self) -> int:
        """Number of free distances of the closed form, ``2n - 5`` (Section 3.3.1)."""
        return 2 * self.n - 5

    @property
    def n_sections(self) -> int:
        """Number of sphere intersections (sections i = n-2 .. 1), one branch each: ``n - 2``."""
        return self.n - 2

    @property
    def max_bend(self) -> np.ndarray:
        """Largest bend angle theta at each joint allowed by the box: cos(theta) = cos(beta) cos(gamma)
        (the z axis of frame i in frame i-1 is (s_beta c_gamma, -s_gamma, c_beta c_gamma), Eq. 2)."""
        b = np.maximum(np.abs(self.beta_lo), np.abs(self.beta_hi))
        g = np.maximum(np.abs(self.gamma_lo), np.abs(self.gamma_hi))
        return np.arccos(np.cos(b) * np.cos(g))

    @property
    def reach(self) -> float:
        """Sum of the link lengths."""
        return float(self.lengths.sum())

    def within_limits(self, beta, gamma, tol: float = 1e-9) -> np.ndarray:
        """True where every beta_i, gamma_i of (..., n) arrays lies in the box (with ``tol`` slack)."""
        beta = np.asarray(beta, dtype=float)
        gamma = np.asarray(gamma, dtype=float)
        ok = (beta >= self.beta_lo - tol) & (beta <= self.beta_hi + tol)
        ok &= (gamma >= self.gamma_lo - tol) & (gamma <= self.gamma_hi + tol)
        return np.all(ok, axis=-1)

    def __repr__(self) -> str:
        return (f"Chain(n={self.n}, lengths={np.round(self.lengths, 4).tolist()}, "
                f"twists_deg={np.round(np.rad2deg(self.twists), 3).tolist()}, "
                f"beta=[{np.rad2deg(self.beta_lo).min():.1f}, {np.rad2deg(self.beta_hi).max():.1f}] deg, "
                f"gamma=[{np.rad2deg(self.gamma_lo).min():.1f}, {np.rad2deg(self.gamma_hi).max():.1f}] deg, "
                f"link_radius={self.link_radius})")


# ---------------------------------------------------------------------- arm files: parsing and checks
_ARRAY_FIELDS = ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi")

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


class _ArmError(ValueError):
    """A bad value of one key (the message is completed with the source)."""


def _all_equal(arr: np.ndarray) -> bool:
    return bool(np.all(arr == arr[0]))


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
        raise _ArmError(f"arm key '{key}': expected {what}, got {_short(value)}{hint}")
    x = float(value)
    if not np.isfinite(x):
        raise _ArmError(f"arm key '{key}': expected {what}, got {_short(value)}")
    return x


def _numbers(key: str, value, n: int, what: str) -> np.ndarray:
    """A list of n finite numbers."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise _ArmError(f"arm key '{key}': expected a list of {n} numbers (one per joint), got {_short(value)}")
    if len(value) != n:
        raise _ArmError(f"arm key '{key}': expected a list of {n} numbers (one per joint, n = {n}), "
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
        raise _ArmError(f"{shape_msg}, got {_short(value)}")
    if all(isinstance(v, (list, tuple)) for v in value):
        if len(value) != n:
            raise _ArmError(f"{shape_msg}, got {len(value)} pairs")
        pairs = value
    else:
        pairs = [value] * n
    if any(not isinstance(p, (list, tuple)) or len(p) != 2 for p in pairs):
        raise _ArmError(f"{shape_msg}, got {_short(value)}")
    arr = np.array([[_number(key, v, "numbers " + what) for v in p] for p in pairs])
    lo, hi = _to_rad(key, arr[:, 0]), _to_rad(key, arr[:, 1])
    bad = np.flatnonzero(~((-_HALF_PI < lo) & (lo < hi) & (hi < _HALF_PI)))
    if bad.size:
        j = int(bad[0])
        raise _ArmError(f"arm key '{key}': expected {what} at every joint, got {arr[j].tolist()} at joint {j + 1}")
    return lo, hi


def _to_rad(key: str, x):
    """Radians from the unit of ``key`` (degrees for keys ending in ``_deg``)."""
    return np.deg2rad(x) if key.endswith("_deg") else x


def _bound(key: str) -> str:
    return "90" if key.endswith("_deg") else "pi/2"


def _chain_from_dict(cls, d, source: str | None) -> Chain:
    where = f"{source}: " if source else ""
    try:
        return cls(**_chain_kwargs(d))
    except _ArmError as exc:
        raise ValueError(f"{where}{exc}") from None
    except ValueError as exc:      # Chain's own checks: a backstop, the key checks above come first
        raise ValueError(f"{where}arm: {exc}") from None


def _chain_kwargs(d) -> dict:
    if not isinstance(d, Mapping):
        raise _ArmError(f"arm: expected a mapping of keys ({', '.join(_KNOWN)}), got {type(d).__name__}")
    for key in d:
        if key not in _KNOWN:
            raise _ArmError(f"arm key {key!r}: unknown; expected one of {', '.join(_KNOWN)}")
    for keys in ARM_KEYS.values():
        given = [k for k in keys if k in d]
        if len(given) > 1:
            raise _ArmError(f"arm keys {', '.join(repr(k) for k in given)}: expected one of them (they set the "
                            f"same quantity)")
    if "n" not in d:
        raise _ArmError("arm key 'n': missing; expected the number of universal joints (an integer >= 3)")
    n = d["n"]
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 3:
        raise _ArmError(f"arm key 'n': expected an integer >= 3 (the number of universal joints), got {_short(n)}")
    n = int(n)

    if "lengths" in d:
        lengths = _numbers("lengths", d["lengths"], n, "positive link lengths")
        key = "lengths"
    else:
        lengths = np.full(n, _number("length", d.get("length", ARM_DEFAULTS["length"]), "a positive link length"))
        key = "length"
    if np.any(lengths <= 0):
        raise _ArmError(f"arm key '{key}': expected link lengths > 0, got {_short(d[key])}")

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
            raise _ArmError(f"arm key '{twist_key}': expected {what}, got {_short(d[twist_key])}")

    limit_key = next((k for k in ARM_KEYS["limit"] if k in d), None)
    if limit_key is not None and all(any(k in d for k in ARM_KEYS[a]) for a in ("beta", "gamma")):
        raise _ArmError(f"arm key '{limit_key}': unused, both the beta and the gamma limits are given; "
                        f"expected it only where one of them is absent")
    if limit_key is None:
        limit_key, lim_value = "limit_deg", ARM_DEFAULTS["limit_deg"]
    else:
        lim_value = d[limit_key]
    what = f"a limit in (0, {_bound(limit_key)})"
    lim = _to_rad(limit_key, _number(limit_key, lim_value, what))
    if not (0 < lim < _HALF_PI):
        raise _ArmError(f"arm key '{limit_key}': expected {what}, got {_short(lim_value)}")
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
        raise _ArmError(f"arm key 'link_radius': expected a link radius > 0, got {_short(d['link_radius'])}")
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
            raise _ArmError(f"key {key!r} given twice")
        out[key] = value
    return out


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a key given twice in one mapping (safe_load keeps the last)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise _ArmError(f"key {key!r} given twice (line {key_node.start_mark.line + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _read_mapping(path) -> dict:
    """The top-level mapping of a JSON / YAML arm file; ValueError (one line naming the file) otherwise."""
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
    except _ArmError as exc:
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


def _dump_mapping(path, d: dict) -> str:
    if _format(path) == "JSON":
        return json.dumps(d, indent=2) + "\n"
    return yaml.safe_dump(d, sort_keys=False, default_flow_style=None)
