"""Method registries: a name -> the module that builds it, method specs ``name:key=value``, and the one
way every registry builds its methods (reach planners, :mod:`agents.planners`; path planners,
:mod:`agents.paths`).

A method's module defines a factory (``make(**options)`` by default) and ``OPTIONS`` (the option specs,
:mod:`agents.planners.options`, checked before the factory is called). Modules are imported only when a
method is asked for, so a missing module (or a missing model file, which the module reports by raising
FileNotFoundError) becomes one clear :class:`agents.errors.UserError` naming the method.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from ..errors import ModelMismatch, UserError
from .options import check_options

__all__ = ["Entry", "MethodRegistry", "split_spec"]


@dataclass(frozen=True)
class Entry:
    """Where a method lives: ``module`` (imported on demand) and its factory ``attr``; ``learned`` methods
    take a ``model`` option (a model file)."""

    module: str
    attr: str = "make"
    learned: bool = False
    summary: str = ""


def _value(text: str):
    low = text.lower()
    if low in ("true", "yes", "on"):
        return True
    if low in ("false", "no", "off"):
        return False
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def split_spec(spec: str) -> tuple[str, dict]:
    """A non-empty method spec as its name and options (:meth:`MethodRegistry.parse` checks the
    emptiness first, naming the registry's methods).

    ``'grid:step=0.02:budget=1000'`` -> ``('grid', {'step': 0.02, 'budget': 1000})``; values are parsed as
    int, float, true/false, or kept as strings.

    Parameters
    ----------
    spec : str

    Returns
    -------
    tuple of (str, dict)

    Raises
    ------
    UserError
        For an option without ``=`` or a bad option name.
    """
    name, *parts = spec.strip().split(":")
    options = {}
    for part in parts:
        if "=" not in part:
            raise UserError(f"method {spec!r}: expected options as key=value after ':', got {part!r}")
        key, val = part.split("=", 1)
        key = key.strip().replace("-", "_")
        if not key.isidentifier():
            raise UserError(f"method {spec!r}: bad option name {key!r}")
        options[key] = _value(val.strip())
    return name.strip(), options


class MethodRegistry:
    """Methods by name, built from specs.

    Parameters
    ----------
    entries : dict of str to Entry
        Name -> where the method lives (kept by reference: adding to it registers a method).
    base : type
        The class every factory must return (``Planner``, ``PathPlanner``).
    kind : str
        How errors call a method ("method", "path method").
    learned_hint : str
        Said when a learned method's module is missing.
    """

    def __init__(self, entries: dict, base: type, kind: str = "method", learned_hint: str = ""):
        self.entries = entries
        self.base = base
        self.kind = kind
        self.learned_hint = learned_hint

    def names(self) -> list[str]:
        """Registered names (whether or not a learned method's module is installed)."""
        return list(self.entries)

    def uses_model(self, name: str) -> bool:
        """Whether ``name`` is a learned method (it accepts a ``model`` option)."""
        entry = self.entries.get(name)
        return bool(entry and entry.learned)

    def parse(self, spec: str) -> tuple[str, dict]:
        """A method spec as its name and options (:func:`split_spec`); an empty spec is refused naming this
        registry's methods."""
        if not isinstance(spec, str) or not spec.strip():
            raise UserError(f"method: expected a {self.kind} such as {', '.join(self.entries)}, got {spec!r}")
        return split_spec(spec)

    def module(self, name: str):
        """The module of a registered method, imported on demand, its contract (factory, ``OPTIONS``)
        checked.

        Raises
        ------
        UserError
            An unknown name, a missing module, a module without its factory or ``OPTIONS``.
        """
        if name not in self.entries:
            raise UserError(f"method: unknown {self.kind} {name!r}; choose from {', '.join(self.entries)}")
        entry = self.entries[name]
        try:
            module = importlib.import_module(entry.module)
        except ModuleNotFoundError as exc:
            if exc.name == entry.module:
                hint = f" ({self.learned_hint})" if entry.learned and self.learned_hint else ""
                raise UserError(f"method {name!r}: its module {entry.module} is not installed{hint}") from None
            raise
        for attr in (entry.attr, "OPTIONS"):
            if attr not in vars(module):
                raise UserError(f"method {name!r}: {entry.module} defines no {attr}")
        return module

    def check(self, spec: str) -> tuple[str, dict]:
        """A spec checked without building the method (no model file is read): the name and the checked
        options; UserError for an unknown method or option or a refused value."""
        name, opts = self.parse(spec)
        module = self.module(name)
        try:
            return name, check_options(module.OPTIONS, opts)
        except ValueError as exc:
            raise UserError(f"method {name!r}: {exc}") from None

    def make(self, spec: str, **options):
        """Build the method of ``spec``; keyword ``options`` override the spec's.

        Raises
        ------
        UserError
            One line naming the method: unknown methods or options, bad values, a missing module or model
            file, a model that does not match, a model file that cannot be read.
        """
        name, spec_options = self.parse(spec)
        module = self.module(name)
        entry = self.entries[name]
        opts = {**spec_options, **options}
        if not self.uses_model(name) and "model" in opts:
            if opts["model"] is not None:
                learned = ", ".join(k for k in self.entries if self.uses_model(k))
                raise UserError(f"method {name!r}: takes no model file (only {learned} do)")
            del opts["model"]
        try:
            opts = check_options(module.OPTIONS, opts)
        except ValueError as exc:
            raise UserError(f"method {name!r}: {exc}") from None
        try:
            method = getattr(module, entry.attr)(**opts)
        except FileNotFoundError as exc:
            raise UserError(f"method {name!r}: model file not found: {exc.filename or exc}") from None
        except ModelMismatch as exc:
            raise UserError(f"method {name!r}: the model does not match the environment: {exc}") from None
        except (ValueError, TypeError) as exc:
            raise UserError(f"method {name!r}: {exc}") from None
        except UserError as exc:                # e.g. an unreadable model file, named by agents.model
            raise UserError(f"method {name!r}: {exc}") from None
        except Exception as exc:                # a learned model file that cannot be read (zip, pickle ...)
            if not entry.learned:
                raise
            text = str(exc).strip().splitlines()
            raise UserError(f"method {name!r}: cannot load the model {opts.get('model') or '(the shipped one)'} "
                            f"({type(exc).__name__}: {text[0] if text else 'no detail'})") from None
        if not isinstance(method, self.base):
            raise UserError(f"method {name!r}: its factory returned {type(method).__name__}, "
                            f"not a {self.base.__name__}")
        method.name = name
        return method

    def build(self, methods: str, model: str | None = None, flag: str = "--methods") -> list:
        """Methods from a comma-separated list of specs (``--methods`` / ``--method``).

        Parameters
        ----------
        methods : str
            ``NAME[:key=value...]`` specs separated by commas.
        model : str, optional
            ``--model``: given to the learned methods (refused when no listed method takes one).
        flag : str, default "--methods"
            The flag as the user typed it, named in every error.

        Returns
        -------
        list
            Labels unique: a repeated name gets its full spec as its ``name``.

        Raises
        ------
        UserError
            For an empty list, a spec listed twice, ``--model`` with no learned method, or anything
            :meth:`make` refuses (prefixed with ``flag``).
        """
        specs = [s.strip() for s in (methods or "").split(",") if s.strip()]
        if not specs:
            raise UserError(f"{flag}: expected at least one {self.kind}, got {methods!r}")
        try:
            names = [self.parse(s)[0] for s in specs]
        except UserError as exc:
            raise UserError(f"{flag}: {exc}") from None
        if model is not None and not any(self.uses_model(n) for n in names):
            learned = ", ".join(n for n in self.entries if self.uses_model(n))
            raise UserError(f"--model: {flag} {methods} takes no model file (only {learned} do)")
        out = []
        for spec, name in zip(specs, names):
            extra = {"model": model} if model is not None and self.uses_model(name) else {}
            try:
                method = self.make(spec, **extra)
            except UserError as exc:
                raise UserError(f"{flag}: {exc}") from None
            if names.count(name) > 1:
                method.name = spec
            out.append(method)
        labels = [m.name for m in out]
        if len(set(labels)) != len(labels):
            raise UserError(f"{flag}: a method is listed twice ({methods})")
        return out
