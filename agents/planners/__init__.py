"""Planners: every method that chooses the closed form's distances, behind one interface
(:class:`agents.planners.base.Planner`), and a registry name -> factory.

    from agents.planners import make_planner
    planner = make_planner("greedy", k=32)           # or make_planner("greedy:k=32")
    result = planner.plan(problem, seed=0)           # a PlanResult

Built-in methods: ``random``, ``greedy``, ``grid``, ``oracle``, ``dls``. The learned methods ``policy`` and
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

from .base import ModelMismatch, Planner, PlanResult, Proposal, make_rng
from .options import Option, check_options
from .registry import Entry, MethodRegistry

__all__ = ["REGISTRY", "METHODS", "available", "make_planner", "parse_spec", "Planner", "PlanResult", "Proposal",
           "ModelMismatch", "make_rng", "uses_model", "Option", "check_options", "check_spec", "Entry"]

#: name -> where its factory lives (imported only when the method is used)
REGISTRY: dict[str, Entry] = {
    "random": Entry("agents.planners.random", summary="uniform actions in [-1, 1]^3 per section, a budget of attempts"),
    "greedy": Entry("agents.planners.greedy", summary="per section the best clearance of K candidates"),
    "grid": Entry("agents.planners.grid", summary="the paper's determination algorithm (Figure 7), depth-first"),
    "oracle": Entry("agents.planners.oracle", summary="sampling with backtracking, a large budget"),
    "dls": Entry("agents.planners.dls", summary="damped least squares from random seeds in the joint box, "
                                              "the first clear configuration"),
    "policy": Entry("agents.planners.policy", learned=True, summary="the learned policy, one forward pass per section"),
    "policy-search": Entry("agents.planners.policy_search", learned=True,
                           summary="the policy proposes, a small beam keeps the best candidates"),
}

#: the reach planners' registry (agents.planners.registry.MethodRegistry over :data:`REGISTRY`)
METHODS = MethodRegistry(REGISTRY, Planner, kind="method",
                         learned_hint="the learned methods come with the trained policy; see `gsj train`")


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
        For an empty spec (naming the methods), an option without ``=`` or a bad option name.
    """
    return METHODS.parse(spec)


def available() -> list[str]:
    """Registered method names (whether or not a learned method's module is installed)."""
    return METHODS.names()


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
    return METHODS.uses_model(name)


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
    return METHODS.check(spec)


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
        module or model file, a model that does not match (:meth:`MethodRegistry.make`).
    """
    return METHODS.make(spec, **options)
