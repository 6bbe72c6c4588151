"""``gsj arm``: what an arm file describes, and its URDF.

    gsj arm --arm examples/arms/snake8.json                      # the summary: n, reach, joints, Eq. (11) bounds
    gsj arm --arm examples/arms/snake8.json --json               # the same numbers as JSON (gsj_core.arm_summary)
    gsj arm --arm examples/arms/snake8.json --urdf snake8.urdf   # and the URDF (gsj_core.urdf)

The arm-file format is in docs/arms.md.
"""

from __future__ import annotations

import json
import sys

from .cli_args import add_arm_argument, check_writable, load_arm
from .errors import UserError

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add the ``arm`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("arm", help="summarise an arm file; export its URDF",
                              description="Print what an arm file describes (n, reach, the joint table, the "
                              "Eq. (11) bounds of the free distances); write its URDF with --urdf.")
    add_arm_argument(p, required=True)
    p.add_argument("--urdf", metavar="OUT.urdf", help="write the arm as a URDF file (revolute y, revolute x, "
                   "twist about z and the link along z per joint; capsule links)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    """Print the arm's summary (text or JSON); write its URDF when asked.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0.

    Raises
    ------
    UserError
        For a bad arm file or an OUT.urdf that cannot be written (checked before anything is printed).
    """
    from gsj_core import arm_summary, format_arm_summary, write_urdf

    chain = load_arm(args.arm)
    if args.urdf is not None:
        if not args.urdf.lower().endswith(".urdf"):
            raise UserError(f"--urdf: expected a file name ending in .urdf, got {args.urdf!r}")
        check_writable(args.urdf, "--urdf")
        try:
            write_urdf(chain, args.urdf)
        except ValueError as exc:
            raise UserError(f"--urdf: {str(exc).splitlines()[0]}") from None
    if args.json:
        print(json.dumps(arm_summary(chain), allow_nan=False))
    else:
        sys.stdout.write(format_arm_summary(chain, args.arm))
    if args.urdf is not None:
        print(f"wrote {args.urdf}", file=sys.stderr)
    return 0
