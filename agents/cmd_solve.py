"""``gsj solve``: one world and one target from the command line.

    gsj solve --world examples/pipe.obj --target 1.1046 -0.9718 4.7188 0.3554 -0.3255 0.8762 [--method oracle] [--json] [--png arm.png]
    gsj solve --arm examples/arms/snake8.json --world pipe8.obj --target ...

``--arm FILE`` solves for the user's arm (docs/arms.md); without it, for the paper's 5-joint arm.

The target is the tip position X Y Z and the approach vector AX AY AZ in the base frame; the roll about
the approach vector is not controlled by the closed form (the pose's n axis follows the convention of
:func:`agents.evaluate.target_pose`, and the answer reports the roll error against it).
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .cli_args import add_arm_argument, build_planners, check_writable, int_arg, load_arm
from .errors import ModelMismatch, UserError

__all__ = ["register", "run", "DEFAULT_METHOD"]

DEFAULT_METHOD = "oracle"


def register(subparsers) -> None:
    """Add the ``solve`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("solve", help="solve one world and target",
                              description="Closed-form IK of the arm in a user's world: the chosen method picks "
                              "the distances; prints the joint angles (or why there is no solution).")
    p.add_argument("--world", required=True, metavar="FILE", help="the walls: a mesh (.obj .stl .ply .glb .gltf) or a .urdf, in the base frame")
    p.add_argument("--target", required=True, nargs="+", metavar="V",
                   help="X Y Z AX AY AZ: tip position and approach vector in the base frame")
    p.add_argument("--method", default=DEFAULT_METHOD,
                   help=f"NAME or NAME:key=value[:...] (default {DEFAULT_METHOD}; random, greedy, grid, oracle, "
                        "dls, policy, policy-search)")
    add_arm_argument(p)
    p.add_argument("--model", metavar="FILE", help="model file for the learned methods")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the stochastic methods (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.add_argument("--png", metavar="FILE", help="draw the arm in its world to FILE (PNG)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Solve one world and target; print the answer (text or JSON), draw it when asked.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0 when solved, 1 when not.

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    from gsj_core import arm_record
    from gsj_env import Problem

    from .evaluate import load_user_world, parse_target

    seed = int_arg(args.seed, "--seed")
    arm = load_arm(args.arm)
    pose = parse_target(args.target)
    if "," in args.method:
        raise UserError(f"--method: expected one method, got {args.method!r}")
    planner = build_planners(args.method, args.model, flag="--method")[0]
    if args.png is not None:
        if not args.png.lower().endswith(".png"):
            raise UserError(f"--png: expected a file name ending in .png, got {args.png!r}")
        check_writable(args.png, "--png")          # before solving: never a solve, then a failed write
    world = load_user_world(args.world, pose, name="--world", chain=arm)
    try:
        problem = Problem(world)
    except ValueError as exc:
        raise UserError(f"--world/--target: {exc}") from None
    with problem:
        chain = problem.chain
        try:
            result = planner.plan(problem, seed=seed)
        except ModelMismatch as exc:
            raise UserError(f"--method {planner.name}: the model does not match the environment: {exc}") from None
    out = result.to_dict(solution_only=True)
    out["world"] = args.world
    out["arm"] = arm_record(chain, args.arm)
    out["target"] = {"position": pose[:3, 3].tolist(), "approach": pose[:3, 2].tolist(), "pose": pose.tolist()}
    if args.png:
        from .plots import plot_solution

        plot_solution(world, result, args.png, title=f"{planner.describe()} on {args.world}", chain=chain)
    if args.json:
        print(json.dumps(out, allow_nan=False))
    else:
        _print_text(out, planner.describe(), args.png)
    return 0 if result.success else 1


def _print_text(out: dict, method: str, png) -> None:
    from gsj_core import arm_title

    def deg(xs):
        return "[" + ", ".join(f"{math.degrees(x):+.2f}" for x in xs) + "]"

    print(f"arm           {arm_title(out['arm'])}")
    print(f"method        {method}")
    if out["success"]:
        print("result        solved: collision-free, within the joint limits, target position and approach met")
    else:
        print(f"result        no solution: {out['reason']}")
    if out["beta"]:
        print(f"beta  (deg)   {deg(out['beta'])}")
        print(f"gamma (deg)   {deg(out['gamma'])}")
        print(f"distances     {np.round(out['distances'], 4).tolist()}")
        print(f"branches      {out['branches']}")
        print("joints        " + "\n              ".join(
            f"O{k} = [{', '.join(f'{c:+.4f}' for c in row)}]" for k, row in enumerate(out["joints"])))
    if out["min_clearance"] is not None:
        print(f"min clearance {out['min_clearance']:.4f}")
    if out["roll_error"] is not None:
        print(f"roll error    {math.degrees(out['roll_error']):+.2f} deg (not controlled by the closed form)")
    print(f"solve         {out['solve_ms']:.2f} ms, {out['queries']} collision queries")
    if png:
        print(f"picture       {png}")
    sys.stdout.flush()
