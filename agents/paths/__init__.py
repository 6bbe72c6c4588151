"""Path planners: every method that follows a path of targets, behind one interface
(:class:`agents.paths.base.PathPlanner`), and a registry name -> factory (like :mod:`agents.planners`).

    from agents.paths import make_path_planner
    planner = make_path_planner("continuation")                  # or "independent:planner=oracle"
    result = planner.follow(problem, world.path, seed=0)         # a PathResult

Methods: ``independent`` (a reach planner per waypoint, the baseline), ``continuation`` (the paper's
rule: keep the distances, branches by continuity, search nearby distances where that fails), and the
learned ``policy`` / ``policy-search`` (modules ``agents/paths/policy.py`` and
``agents/paths/policy_search.py``, registered by module path; imported only when asked, so a missing
module is one clear :class:`agents.errors.UserError`). Each method's module defines
``make(**options) -> PathPlanner`` and ``OPTIONS`` (:mod:`agents.planners.options`).

Specs on the command line: ``name`` or ``name:key=value[:key=value...]`` (:func:`agents.planners.parse_spec`),
e.g. ``independent:planner=oracle:budget=3000``, ``continuation:budget=400``.
"""

from __future__ import annotations

import importlib

from ..errors import ModelMismatch, UserError
from ..planners import Entry, parse_spec
from ..planners.options import check_options
from .base import MAX_STEP_DEG, PathPlanner, PathProposal, PathResult, check_path, joint_steps

__all__ = ["PATH_PLANNERS", "available_path_planners", "make_path_planner", "build_path_planners",
           "check_path_spec", "uses_path_model", "PathPlanner", "PathProposal", "PathResult", "joint_steps",
           "check_path", "MAX_STEP_DEG"]

#: name -> where its factory lives (imported only when the method is used)
PATH_PLANNERS: dict[str, Entry] = {
    "independent": Entry("agents.paths.independent", summary="a reach planner per waypoint, on its own (the baseline)"),
    "continuation": Entry("agents.paths.continuation",
                          summary="the paper's rule: keep the distances, branches by continuity; search nearby "
                                  "distances by joint change where that fails"),
    "policy": Entry("agents.paths.policy", learned=True, summary="the learned path policy (TunnelPath-v0)"),
    "policy-search": Entry("agents.paths.policy_search", learned=True,
                           summary="the path policy proposes, a small search keeps the smoothest clear candidate"),
}


def available_path_planners() -> list[str]:
    """Registered path-method names (whether or not a learned method's module is installed)."""
    return list(PATH_PLANNERS)


def uses_path_model(name: str) -> bool:
    """Whether a path method is a learned one (it accepts a ``model`` option).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    entry = PATH_PLANNERS.get(name)
    return bool(entry and entry.learned)


def _parse(spec: str) -> tuple[str, dict]:
    if not isinstance(spec, str) or not spec.strip():
        raise UserError(f"method: expected a path method such as {', '.join(PATH_PLANNERS)}, got {spec!r}")
    return parse_spec(spec)


def _module(name: str):
    if name not in PATH_PLANNERS:
        raise UserError(f"method: unknown path method {name!r}; choose from {', '.join(PATH_PLANNERS)}")
    entry = PATH_PLANNERS[name]
    try:
        module = importlib.import_module(entry.module)
    except ModuleNotFoundError as exc:
        if exc.name == entry.module:
            hint = " (the learned path methods come with the trained path policy)" if entry.learned else ""
            raise UserError(f"method {name!r}: its module {entry.module} is not installed{hint}") from None
        raise
    for attr in (entry.attr, "OPTIONS"):
        if attr not in vars(module):
            raise UserError(f"method {name!r}: {entry.module} defines no {attr}")
    return module


def check_path_spec(spec: str) -> tuple[str, dict]:
    """A path-method spec checked without building the planner (no model file is read).

    Parameters
    ----------
    spec : str
        ``name[:key=value...]``.

    Returns
    -------
    tuple of (str, dict)

    Raises
    ------
    UserError
        For an unknown method, an unknown option or a value its ``OPTIONS`` table refuses.
    """
    name, opts = _parse(spec)
    module = _module(name)
    try:
        return name, check_options(module.OPTIONS, opts)
    except ValueError as exc:
        raise UserError(f"method {name!r}: {exc}") from None


def make_path_planner(spec: str, **options) -> PathPlanner:
    """Build a path planner from a registry name or a spec ``name:key=value...``.

    Parameters
    ----------
    spec : str
    **options
        Keyword arguments of the method's factory; they override the spec's.

    Returns
    -------
    PathPlanner
        With ``name`` set to the registry name.

    Raises
    ------
    UserError
        One line naming the method: unknown methods or options, bad values, a missing module or model
        file, a model that does not match.
    """
    name, spec_options = _parse(spec)
    module = _module(name)
    opts = {**spec_options, **options}
    if not uses_path_model(name) and "model" in opts:
        if opts["model"] is not None:
            raise UserError(f"method {name!r}: takes no model file")
        del opts["model"]
    try:
        opts = check_options(module.OPTIONS, opts)
    except ValueError as exc:
        raise UserError(f"method {name!r}: {exc}") from None
    try:
        planner = getattr(module, PATH_PLANNERS[name].attr)(**opts)
    except FileNotFoundError as exc:
        raise UserError(f"method {name!r}: model file not found: {exc.filename or exc}") from None
    except ModelMismatch as exc:
        raise UserError(f"method {name!r}: the model does not match the environment: {exc}") from None
    except (ValueError, TypeError) as exc:
        raise UserError(f"method {name!r}: {exc}") from None
    except UserError as exc:
        raise UserError(f"method {name!r}: {exc}") from None
    if not isinstance(planner, PathPlanner):
        raise UserError(f"method {name!r}: its factory returned {type(planner).__name__}, not a PathPlanner")
    planner.name = name
    return planner


def build_path_planners(methods: str, model: str | None = None, flag: str = "--methods") -> list:
    """Path planners from a comma-separated list of specs (``--methods`` / ``--method``).

    Parameters
    ----------
    methods : str
        ``NAME[:key=value...]`` specs separated by commas.
    model : str, optional
        ``--model``: given to the learned path methods (refused when no listed method takes one).
    flag : str, default "--methods"
        The flag as the user typed it, named in every error.

    Returns
    -------
    list of PathPlanner
        Labels unique: a repeated name gets its full spec as its ``name``.

    Raises
    ------
    UserError
        For an empty list, a spec listed twice, ``--model`` with no learned method, or anything
        :func:`make_path_planner` refuses (prefixed with ``flag``).
    """
    specs = [s.strip() for s in (methods or "").split(",") if s.strip()]
    if not specs:
        raise UserError(f"{flag}: expected at least one path method, got {methods!r}")
    try:
        names = [_parse(s)[0] for s in specs]
    except UserError as exc:
        raise UserError(f"{flag}: {exc}") from None
    if model is not None and not any(uses_path_model(n) for n in names):
        learned = ", ".join(n for n in PATH_PLANNERS if uses_path_model(n))
        raise UserError(f"--model: {flag} {methods} takes no model file (only {learned} do)")
    out = []
    for spec, name in zip(specs, names):
        extra = {"model": model} if model is not None and uses_path_model(name) else {}
        try:
            planner = make_path_planner(spec, **extra)
        except UserError as exc:
            raise UserError(f"{flag}: {exc}") from None
        if names.count(name) > 1:
            planner.name = spec
        out.append(planner)
    labels = [p.name for p in out]
    if len(set(labels)) != len(labels):
        raise UserError(f"{flag}: a method is listed twice ({methods})")
    return out
