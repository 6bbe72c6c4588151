"""The ``gsj`` command line: one subcommand per module of ``agents``.

Each subcommand module exposes ``register(subparsers)`` which adds its parser and sets ``func``; a
function returning an int exit code. User errors raise :class:`agents.errors.UserError` and are
printed as one line (no traceback), exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import UserError

#: subcommand modules, in the order shown by --help
SUBCOMMANDS = ["demo", "train", "evaluate", "solve", "arm", "paper", "tune"]


def build_parser() -> argparse.ArgumentParser:
    """The ``gsj`` parser with every subcommand of :data:`SUBCOMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(prog="gsj", description="Closed-form IK of hyper-redundant arms, "
                                     "narrow-space Gymnasium environments, and agents that learn the distances.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"agents.cmd_{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``gsj`` with ``argv`` (default ``sys.argv[1:]``).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        The exit code: the subcommand's (0 on success), 2 for a user error or no subcommand, 130 when
        interrupted.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"gsj {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"gsj {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
