"""The ``gsj`` command line: one subcommand per module of ``agents``.

Each subcommand module exposes ``register(subparsers)`` which adds its parser and sets ``func``; a
function returning an int exit code. The exit codes (:mod:`agents.errors`, README.md "Exit codes", the
epilog of every ``--help``): 0 done (``solve``: solved), 1 no solution found, 2 bad input (a
:class:`agents.errors.UserError`, one line, no traceback), 3 an unexpected internal error (one line; the
traceback with ``--debug``), 130 interrupted.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import re
import sys
import textwrap
import traceback
import warnings

from .errors import EXIT_CODES_HELP, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_PIPE, EXIT_USER, UserError
from .runs import terminate_as_interrupt

__all__ = ["SUBCOMMANDS", "build_parser", "main", "console", "protect_negative_numbers"]

#: subcommand modules, in the order shown by --help
SUBCOMMANDS = ["demo", "train", "evaluate", "solve", "follow", "arm", "paper", "tune"]

_DEBUG_HELP = "on an internal error print the full traceback (exit code 3 either way)"


def build_parser() -> argparse.ArgumentParser:
    """The ``gsj`` parser with every subcommand of :data:`SUBCOMMANDS`.

    Every parser gets ``--debug`` and the exit codes as its epilog.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(prog="gsj", description="Closed-form IK of hyper-redundant arms, "
                                     "narrow-space Gymnasium environments, and agents that learn the distances.",
                                     epilog=EXIT_CODES_HELP)
    parser.add_argument("--debug", action="store_true", default=False, help=_DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"agents.cmd_{name}").register(sub)
    for sp in sub.choices.values():
        text = EXIT_CODES_HELP
        if issubclass(sp.formatter_class, argparse.RawDescriptionHelpFormatter):   # printed as is: wrap it here
            text = textwrap.fill(text, 79)
        sp.epilog = f"{sp.epilog}\n\n{text}" if sp.epilog else text
        # SUPPRESS: a subcommand's default must not overwrite a `gsj --debug CMD` given before it
        sp.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=_DEBUG_HELP)
    return parser


def _warning_line(command: str):
    """A ``warnings.showwarning`` that prints ``gsj COMMAND: warning: MESSAGE`` as one line on stderr
    (Python's default adds the file, line number and source line of the code that warned)."""

    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split())
        print(f"gsj {command}: warning: {text}", file=sys.stderr if file is None else file)

    return show


#: the negative numbers argparse itself reads as values (its own rule): "-1", "-0.5"
_PLAIN_NEGATIVE = re.compile(r"^-\d+$|^-\d*\.\d+$")


def protect_negative_numbers(argv: list[str]) -> list[str]:
    """``argv`` with every other negative number (``-1e3``, ``-1.7e308``, ``-inf``) prefixed by a space.

    argparse takes a word starting with ``-`` for an option unless it looks like ``-1`` or ``-0.5``, so
    ``--target -1e3 0 4 0 0 1`` failed with "expected at least one argument". A leading space makes the
    word a value; ``float`` ignores it, so the number is read exactly as typed.

    Parameters
    ----------
    argv : list of str

    Returns
    -------
    list of str
    """
    out = []
    for word in argv:
        if len(word) > 1 and word[0] == "-" and word[1] != "-" and not _PLAIN_NEGATIVE.match(word):
            try:
                float(word)
            except ValueError:
                out.append(word)
                continue
            word = " " + word
        out.append(word)
    return out


def main(argv: list[str] | None = None) -> int:
    """Run ``gsj`` with ``argv`` (default ``sys.argv[1:]``) in this process.

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        The subcommand's exit code (0 done, 1 no solution), 2 for a user error or no subcommand, 3 for an
        unexpected internal error (one line on stderr; the traceback too with ``--debug``), 130 when
        interrupted (Ctrl-C, or SIGTERM while the command runs: :func:`agents.runs.terminate_as_interrupt`), 141
        when the output pipe was closed by its reader.
    """
    parser = build_parser()
    args = parser.parse_args(protect_negative_numbers(sys.argv[1:] if argv is None else list(argv)))
    if args.command is None:
        parser.print_help()
        return EXIT_USER
    try:
        with warnings.catch_warnings(), terminate_as_interrupt():
            warnings.showwarning = _warning_line(args.command)
            return int(args.func(args) or 0)
    except UserError as exc:
        print(f"gsj {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        print(f"gsj {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:           # the reader went away (`gsj solve ... | head`): not an error of gsj
        sys.stdout = open(os.devnull, "w", encoding="utf-8")     # nothing more to flush into the closed pipe
        return EXIT_PIPE
    except Exception as exc:          # noqa: BLE001 - the documented exit code 3, never a bare traceback
        if args.debug:
            traceback.print_exc()
        text = str(exc).strip().splitlines()
        detail = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
        hint = "" if args.debug else " (rerun with --debug for the traceback)"
        print(f"gsj {args.command}: internal error: {detail}{hint}", file=sys.stderr)
        return EXIT_INTERNAL


def console(argv: list[str] | None = None) -> int:
    """The console entry point (``gsj``, ``python -m agents.cli``): :func:`main` with pybullet's
    C-level banners and ``b3Warning`` lines kept off stdout and stderr (:class:`agents.console.PybulletFilter`).

    The process is meant to exit next: the objects the command left are frozen (``gc.freeze``), so that
    the interpreter's shutdown does not run collections over them (memory the exit frees anyway; over what an
    evaluation leaves they are a noticeable part of its exit, benchmarks/README.md). Call :func:`main` to run
    gsj inside a longer-lived process.

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        :func:`main`'s exit code.
    """
    from .console import PybulletFilter

    with PybulletFilter():
        code = main(argv)
    gc.freeze()
    return code


if __name__ == "__main__":
    sys.exit(console())
