"""The option specs of the planners: one table per planner module (``OPTIONS``), checked by
:func:`agents.planners.make_planner` before the planner is built.

    OPTIONS = {"k": Option("int", low=1), "prefer_limits": Option("bool")}

A value from the command line arrives parsed by :func:`agents.planners.parse_spec` (int, float,
true/false/yes/no/on/off, or text); :meth:`Option.check` accepts it only when it has the option's type
and lies in its range, and otherwise raises one ``ValueError`` naming the option, the expected type and
range, and the value as typed: ``greedy:prefer_limits=maybe`` is refused, not read as True.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Option", "check_options", "bool_option"]

_KINDS = ("int", "float", "bool", "choice", "path")


@dataclass(frozen=True)
class Option:
    """One planner option: its type and range.

    Parameters
    ----------
    kind : {"int", "float", "bool", "choice", "path"}
        ``int`` (no bools, no floats), ``float`` (finite; ints accepted), ``bool`` (true/false only),
        ``choice`` (one of ``choices``), ``path`` (a non-empty string: a file, checked by the planner).
    low, high : float, optional
        The range of a number (inclusive unless ``strict``).
    strict : bool, default False
        ``low`` itself excluded.
    choices : tuple of str, default ()
        For ``choice``.
    none_ok : bool, default False
        None accepted (the factory's default is computed, e.g. ``policy-search``'s ``beam``).
    """

    kind: str
    low: float | None = None
    high: float | None = None
    strict: bool = False
    choices: tuple = ()
    none_ok: bool = False

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"kind: expected one of {', '.join(_KINDS)}, got {self.kind!r}")

    def describe(self) -> str:
        """What the option expects, in words (``an integer >= 1``, ``true or false``).

        Returns
        -------
        str
        """
        if self.kind == "bool":
            return "true or false"
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind == "path":
            return "a file name"
        word = "an integer" if self.kind == "int" else "a finite number"
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.strict else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}")
        return word + (" " + " and ".join(parts) if parts else "")

    def check(self, name: str, value):
        """``value`` when it fits the spec.

        Parameters
        ----------
        name : str
            The option's name, for the error.
        value : object
            As parsed from the spec or given by a caller.

        Returns
        -------
        object
            ``value`` (an int as int, a number as float, a bool as bool).

        Raises
        ------
        ValueError
            ``"{name}: expected {describe()}, got {value!r}"``.
        """
        if value is None and self.none_ok:
            return None
        bad = ValueError(f"{name}: expected {self.describe()}, got {value!r}")
        if self.kind == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            raise bad
        if self.kind == "choice":
            if isinstance(value, str) and value in self.choices:
                return value
            raise bad
        if self.kind == "path":
            if isinstance(value, str) and value.strip():
                return value
            raise bad
        if isinstance(value, (bool, np.bool_)):
            raise bad
        if self.kind == "int":
            if not isinstance(value, (int, np.integer)):
                raise bad
            v = int(value)
        else:
            if not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(float(value)):
                raise bad
            v = float(value)
        if self.low is not None and (v <= self.low if self.strict else v < self.low):
            raise bad
        if self.high is not None and v > self.high:
            raise bad
        return v


def check_options(table: dict, options: dict) -> dict:
    """Every option of ``options`` checked against ``table`` (name -> :class:`Option`).

    Parameters
    ----------
    table : dict
        A planner module's ``OPTIONS``.
    options : dict
        name -> value.

    Returns
    -------
    dict
        The checked values.

    Raises
    ------
    ValueError
        For an unknown option (the known ones listed with what they expect) or a bad value.
    """
    unknown = [k for k in options if k not in table]
    if unknown:
        known = "; ".join(f"{k} ({o.describe()})" for k, o in table.items()) or "none"
        raise ValueError(f"unknown option(s) {', '.join(unknown)}; it takes {known}")
    return {k: table[k].check(k, v) for k, v in options.items()}


def bool_option(name: str, value) -> bool:
    """A true/false planner option (a string such as ``'maybe'`` is refused, never read as True).

    Parameters
    ----------
    name : str
    value : bool

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        Naming the option, unless ``value`` is a bool.
    """
    return Option("bool").check(name, value)
