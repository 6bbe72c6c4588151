"""Errors of the agents layer: the ones meant for the person at the command line (printed as one line,
exit code 2) and a model that does not fit its environment; and the exit codes of ``gsj``.

Exit codes (README.md, "Exit codes"; every ``gsj ... --help`` ends with them):

* :data:`EXIT_OK` 0: done (``gsj solve``: solved);
* :data:`EXIT_NO_SOLUTION` 1: ``gsj solve`` found no solution (the answer says why);
* :data:`EXIT_USER` 2: bad input (one line naming the flag or file, before any long work);
* :data:`EXIT_INTERNAL` 3: an unexpected internal error (one line; the traceback with ``--debug``);
* :data:`EXIT_INTERRUPTED` 130: stopped by Ctrl-C or SIGTERM (``gsj train`` saves its model first);
* :data:`EXIT_PIPE` 141: the reader of the output went away (``gsj solve ... | head -3``), no message.
"""

__all__ = ["UserError", "ModelMismatch", "EXIT_OK", "EXIT_NO_SOLUTION", "EXIT_USER", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED", "EXIT_PIPE", "EXIT_CODES_HELP"]

EXIT_OK = 0
EXIT_NO_SOLUTION = 1
EXIT_USER = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130
EXIT_PIPE = 141

#: the epilog of every ``gsj`` parser (the README's "Exit codes" section says the same)
EXIT_CODES_HELP = ("exit codes: 0 done (solve: solved; follow: every waypoint solved), 1 no solution found "
                   "(follow: some waypoint not), 2 bad input (one line naming the "
                   "flag or file), 3 an unexpected internal error (one line; the traceback with --debug), "
                   "130 interrupted (train saves its model first). See README.md, 'Exit codes'.")


class UserError(Exception):
    """A bad argument, a missing or malformed file, an unknown method or suite."""


class ModelMismatch(ValueError):
    """A learned planner's model does not fit the problem (other n, observation or action layout).

    Raised by :func:`agents.model.check_model`, by :meth:`agents.planners.base.Planner.check_problem`
    or by a learned planner's constructor; the command line turns it into a one-line error."""
