"""Errors meant for the person at the command line: printed as one line, exit code 2."""


class UserError(Exception):
    """A bad argument, a missing or malformed file, an unknown method or suite."""
