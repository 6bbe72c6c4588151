"""Argument helpers shared by the ``gsj`` subcommands (``agents/cmd_*.py``).

The ``cmd_*`` modules import these from here and never from one another: each subcommand module holds
only its parser and its ``run``.
"""

from __future__ import annotations

import os

import yaml

from .errors import UserError

__all__ = ["int_arg", "build_planners", "parse_key_values", "check_writable", "check_dir", "add_arm_argument",
           "load_arm", "ARM_HELP"]

#: the help of ``--arm`` (the same on every subcommand)
ARM_HELP = ("the arm: a JSON or YAML arm file, e.g. examples/arms/snake8.json (docs/arms.md); "
            "default the paper's 5-joint arm")


def int_arg(value, name: str, minimum: int = 0) -> int:
    """An integer command-line value.

    Parameters
    ----------
    value : str or int
        As typed (base 10).
    name : str
        The flag, as the user typed it (``"--seed"``), for the error.
    minimum : int, default 0

    Returns
    -------
    int

    Raises
    ------
    UserError
        When ``value`` is not an integer >= ``minimum``.
    """
    try:
        v = int(str(value), 10)
    except (TypeError, ValueError):
        raise UserError(f"{name}: expected an integer, got {value!r}") from None
    if v < minimum:
        raise UserError(f"{name}: expected an integer >= {minimum}, got {v}")
    return v


def build_planners(methods: str, model: str | None = None, flag: str = "--methods") -> list:
    """Planners from a comma-separated list of method specs (``--methods`` / ``--method``).

    Labels stay unique: a repeated name gets its full spec as its label.

    Parameters
    ----------
    methods : str
        ``NAME[:key=value...]`` specs separated by commas (:func:`agents.planners.parse_spec`).
    model : str, optional
        ``--model``: the model file given to the learned methods (refused when no listed method takes one).
    flag : str, default "--methods"
        The flag as the user typed it (``"--method"`` for ``gsj solve``), named in every error.

    Returns
    -------
    list of agents.planners.Planner

    Raises
    ------
    UserError
        For an empty list, a spec listed twice, ``--model`` with no learned method, or anything
        :func:`agents.planners.make_planner` refuses (prefixed with ``flag``; :meth:`agents.planners.registry.MethodRegistry.build`).
    """
    from .planners import METHODS

    return METHODS.build(methods, model, flag)


def parse_key_values(items, flag: str) -> dict:
    """rl-zoo style ``key:value`` pairs (``--hyperparams``, ``--env-kwargs``).

    Parameters
    ----------
    items : list of str or None
        ``key:value`` strings; a value is a YAML scalar, list or string (``0.01``, ``lin_3e-4``,
        ``"dict(net_arch=[64, 64])"``, ``"'hard'"``), kept as text when it is not valid YAML.
    flag : str
        The flag, for the error.

    Returns
    -------
    dict

    Raises
    ------
    UserError
        For an item without ``key:``.
    """
    out = {}
    for item in items or []:
        key, sep, text = item.partition(":")
        if not sep or not key:
            raise UserError(f"{flag}: expected key:value, got {item!r}")
        try:
            value = yaml.safe_load(text) if text.strip() else None
        except yaml.YAMLError:
            value = text
        out[key.strip()] = value
    return out


def check_writable(path: str, name: str) -> None:
    """Make sure a file can be written at ``path`` (its folder is created).

    Parameters
    ----------
    path : str
    name : str
        The flag, for the error.

    Raises
    ------
    UserError
        When ``path`` is a folder, a read-only file, or its folder cannot be created or written.
    """
    d = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise UserError(f"{name}: {path} is a directory")
    if not os.path.isdir(d):
        try:
            os.makedirs(d, exist_ok=True)
        except OSError as exc:
            raise UserError(f"{name}: cannot create the folder of {path}: {exc.strerror or exc}") from None
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise UserError(f"{name}: cannot write {path} (read-only)")
    _probe_write(d, path, name)


def _probe_write(d: str, path: str, name: str) -> None:
    """Create and remove a file in ``d``: the only test of writability that holds for every user."""
    import tempfile

    try:
        fd, tmp = tempfile.mkstemp(prefix=".gsj-write-test-", dir=d)
    except OSError as exc:
        raise UserError(f"{name}: cannot write in the folder of {path} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(tmp)


def check_dir(path: str, name: str = "--out") -> None:
    """Make sure ``path`` is a folder (created when missing).

    Parameters
    ----------
    path : str
    name : str, default "--out"
        The flag, for the error.

    Raises
    ------
    UserError
        When ``path`` exists and is not a folder, or cannot be created or written in.
    """
    if os.path.exists(path) and not os.path.isdir(path):
        raise UserError(f"{name}: {path} exists and is not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{name}: cannot create {path}: {exc.strerror or exc}") from None
    _probe_write(path, path, name)


def add_arm_argument(parser, required: bool = False) -> None:
    """Add ``--arm FILE`` (:data:`ARM_HELP`) to a subcommand's parser.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    required : bool, default False
    """
    parser.add_argument("--arm", metavar="FILE", required=required, default=None,
                        help=ARM_HELP if not required else "the arm: a JSON or YAML arm file (docs/arms.md)")


def load_arm(path, name: str = "--arm"):
    """The arm of ``--arm FILE``, or None when the flag was not given (the paper's arm).

    Parameters
    ----------
    path : str or None
        The file as typed.
    name : str, default "--arm"
        The flag, for the error.

    Returns
    -------
    gsj_core.Chain or None

    Raises
    ------
    UserError
        One line naming ``name`` and the file: missing or unreadable, not JSON/YAML, an unknown key, a
        missing ``n``, a bad value (:meth:`gsj_core.Chain.from_file`).
    """
    from gsj_core import Chain

    if path is None:
        return None
    if not isinstance(path, str) or not path:
        raise UserError(f"{name}: expected the path of a .json or .yaml arm file")
    try:
        return Chain.from_file(path)
    except ValueError as exc:
        text = str(exc).strip().splitlines()
        msg = text[0] if text else type(exc).__name__
        if not msg.startswith(path):
            msg = f"{path}: {msg}"
        raise UserError(f"{name}: {msg}") from None
