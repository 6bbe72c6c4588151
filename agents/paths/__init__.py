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

from ..planners.registry import Entry, MethodRegistry
from .base import MAX_STEP_DEG, PathPlanner, PathProposal, PathResult, check_path, joint_steps

__all__ = ["PATH_PLANNERS", "PATH_METHODS", "available_path_planners", "make_path_planner", "build_path_planners",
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


#: the path planners' registry (agents.planners.registry.MethodRegistry over :data:`PATH_PLANNERS`)
PATH_METHODS = MethodRegistry(PATH_PLANNERS, PathPlanner, kind="path method",
                              learned_hint="the learned path methods come with the trained path policy")


def available_path_planners() -> list[str]:
    """Registered path-method names (whether or not a learned method's module is installed)."""
    return PATH_METHODS.names()


def uses_path_model(name: str) -> bool:
    """Whether a path method is a learned one (it accepts a ``model`` option).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    return PATH_METHODS.uses_model(name)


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
    return PATH_METHODS.check(spec)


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
        file, a model that does not match (:meth:`agents.planners.registry.MethodRegistry.make`).
    """
    return PATH_METHODS.make(spec, **options)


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
        As :meth:`agents.planners.registry.MethodRegistry.build`.
    """
    return PATH_METHODS.build(methods, model, flag)
