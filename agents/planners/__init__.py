"""Planners: every method that chooses the closed form's distances, behind one interface
(:class:`agents.planners.base.Planner`), and a registry name -> factory.

    from agents.planners import make_planner
    planner = make_planner("greedy", k=32)           # or make_planner("greedy:k=32")
    result = planner.plan(problem, seed=0)           # a PlanResult

Built-in methods: ``random``, ``greedy``, ``grid``, ``oracle``. The learned methods ``policy`` and
``policy-search`` are registered lazily by module path: ``agents/planners/policy.py`` and
``agents/planners/policy_search.py`` each define ``make(**options) -> Planner`` and ``OPTIONS`` (the
option specs, :mod:`agents.planners.options`, checked before ``make`` is called); the registry imports
them only when asked, so a missing module (or a missing model file, which the module reports by raising
FileNotFoundError) becomes one clear :class:`agents.errors.UserError`.

Method specs on the command line: ``name`` or ``name:key=value[:key=value...]``, e.g.
``greedy:k=32``, ``grid:step=0.02``, ``policy:model=path/to/model.zip``. Values are parsed as int,
float, true/false, or kept as strings.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from ..errors import UserError
from .base import ModelMismatch, Planner, PlanResult, Proposal, make_rng
from .options import Option, check_options

__all__ = ["REGISTRY", "available", "make_planner", "parse_spec", "Planner", "PlanResult", "Proposal",
           "ModelMismatch", "make_rng", "uses_model", "Option", "check_options", "check_spec"]


@dataclass(frozen=True)
class Entry:
    """Where a method lives: ``module`` (imported on demand) and its factory ``attr``; ``learned`` methods
    take a ``model`` option (a model file)."""

    module: str
    attr: str = "make"
    learned: bool = False
    summary: str = ""


#: name -> where its factory lives (imported only when the method is used)
REGISTRY: dict[str, Entry] = {
    "random": Entry("agents.planners.random", summary="uniform actions in [-1, 1]^3 per section, a budget of attempts"),
    "greedy": Entry("agents.planners.greedy", summary="per section the best clearance of K candidates"),
    "grid": Entry("agents.planners.grid", summary="the paper's determination algorithm (Figure 7), depth-first"),
    "oracle": Entry("agents.planners.oracle", summary="sampling with backtracking, a large budget"),
    "policy": Entry("agents.planners.policy", learned=True, summary="the learned policy, one forward pass per section"),
    "policy-search": Entry("agents.planners.policy_search", learned=True,
                           summary="the policy proposes, a small beam keeps the best candidates"),
}


def available() -> list[str]:
    """Registered method names (whether or not a learned method's module is installed)."""
    return list(REGISTRY)


def uses_model(name: str) -> bool:
    """Whether a method is a learned one (it accepts a ``model`` option).

    Parameters
    ----------
    name : str
        A registry name.

    Returns
    -------
    bool
    """
    entry = REGISTRY.get(name)
    return bool(entry and entry.learned)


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


def parse_spec(spec: str) -> tuple[str, dict]:
    """A method spec as its name and options.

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
        For an empty spec, an option without ``=`` or a bad option name.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise UserError(f"method: expected a name such as {', '.join(REGISTRY)}, got {spec!r}")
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


def _module(name: str):
    """The module of a registered method (imported on demand)."""
    if name not in REGISTRY:
        raise UserError(f"method: unknown method {name!r}; choose from {', '.join(REGISTRY)}")
    entry = REGISTRY[name]
    try:
        return importlib.import_module(entry.module)
    except ModuleNotFoundError as exc:
        if exc.name == entry.module:
            hint = " (the learned methods come with the trained policy; see `gsj train`)" if entry.learned else ""
            raise UserError(f"method {name!r}: its module {entry.module} is not installed{hint}") from None
        raise


def check_spec(spec: str) -> tuple[str, dict]:
    """A method spec checked without building the planner (no model file is read).

    Parameters
    ----------
    spec : str
        ``name[:key=value...]``.

    Returns
    -------
    tuple of (str, dict)
        The name and the checked options.

    Raises
    ------
    UserError
        For an unknown method, an unknown option or a value its ``OPTIONS`` table refuses.
    """
    name, opts = parse_spec(spec)
    module = _module(name)
    if "OPTIONS" not in vars(module):
        raise UserError(f"method {name!r}: {REGISTRY[name].module} defines no OPTIONS")
    try:
        return name, check_options(module.OPTIONS, opts)
    except ValueError as exc:
        raise UserError(f"method {name!r}: {exc}") from None


def make_planner(spec: str, **options) -> Planner:
    """Build a planner from a registry name or a spec ``name:key=value...``.

    Parameters
    ----------
    spec : str
        A registry name or a spec (:func:`parse_spec`).
    **options
        Keyword arguments of the method's factory; they override the spec's.

    Returns
    -------
    Planner
        With ``name`` set to the registry name.

    Raises
    ------
    UserError
        One line naming the method: unknown methods, unknown options, bad option values, a missing
        module or model file, a model that does not match.
    """
    name, spec_options = parse_spec(spec)
    module = _module(name)
    entry = REGISTRY[name]
    for attr in (entry.attr, "OPTIONS"):      # the contract of a method's module (module doc)
        if attr not in vars(module):
            raise UserError(f"method {name!r}: {entry.module} defines no {attr}")
    factory = getattr(module, entry.attr)
    opts = {**spec_options, **options}
    if not uses_model(name) and "model" in opts:
        if opts["model"] is not None:
            raise UserError(f"method {name!r}: takes no model file (only {', '.join(k for k in REGISTRY if uses_model(k))} do)")
        del opts["model"]
    try:
        opts = check_options(module.OPTIONS, opts)
    except ValueError as exc:
        raise UserError(f"method {name!r}: {exc}") from None
    try:
        planner = factory(**opts)
    except FileNotFoundError as exc:
        what = exc.filename or str(exc)
        raise UserError(f"method {name!r}: model file not found: {what}") from None
    except ModelMismatch as exc:
        raise UserError(f"method {name!r}: the model does not match the environment: {exc}") from None
    except (ValueError, TypeError) as exc:
        raise UserError(f"method {name!r}: {exc}") from None
    except UserError as exc:                # e.g. an unreadable model file, named by agents.model
        raise UserError(f"method {name!r}: {exc}") from None
    except Exception as exc:                # a learned model file that cannot be read (zip, pickle, torch ...)
        if not REGISTRY[name].learned:
            raise
        text = str(exc).strip().splitlines()
        raise UserError(f"method {name!r}: cannot load the model {opts.get('model') or '(the shipped one)'} "
                        f"({type(exc).__name__}: {text[0] if text else 'no detail'})") from None
    if not isinstance(planner, Planner):
        raise UserError(f"method {name!r}: its factory returned {type(planner).__name__}, not a Planner")
    planner.name = name
    return planner
