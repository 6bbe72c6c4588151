"""Errors of the agents layer: the ones meant for the person at the command line (printed as one line,
exit code 2) and a model that does not fit its environment."""

__all__ = ["UserError", "ModelMismatch"]


class UserError(Exception):
    """A bad argument, a missing or malformed file, an unknown method or suite."""


class ModelMismatch(ValueError):
    """A learned planner's model does not fit the problem (other n, observation or action layout).

    Raised by :func:`agents.model.check_model`, by :meth:`agents.planners.base.Planner.check_problem`
    or by a learned planner's constructor; the command line turns it into a one-line error."""
