"""``gsj follow``: one world and a path of targets from the command line.

    gsj follow --world examples/pipe.obj --path examples/pipe_path.json [--method continuation] [--json] [--png p.png] [--gif p.gif]

The path file (:mod:`agents.pathfile`): JSON ``{"waypoints": [[x, y, z, ax, ay, az], ...]}`` or CSV with
those six columns; each waypoint is a tip position and approach vector in the base frame, made a pose as
``gsj solve --target`` makes one. The method is a path method (:data:`agents.paths.PATH_PLANNERS`:
``continuation``, ``independent:planner=oracle``, ...). Exit 0 when every waypoint is solved, 1 when not,
2 for bad input (checked before any work: the path file, the world, every waypoint within reach).
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .cli_args import add_arm_argument, check_writable, int_arg, load_arm
from .errors import ModelMismatch, UserError

__all__ = ["register", "run", "DEFAULT_PATH_METHOD"]

DEFAULT_PATH_METHOD = "continuation"


def register(subparsers) -> None:
    """Add the ``follow`` subcommand to the ``gsj`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    from .paths import PATH_PLANNERS

    p = subparsers.add_parser("follow", help="follow a path of targets in a world",
                              description="One configuration per waypoint of a path, chosen by a path method "
                              "(joints moving smoothly between waypoints); prints how far the path is followed.")
    p.add_argument("--world", required=True, metavar="FILE",
                   help="the walls: a mesh (.obj .stl .ply .glb .gltf) or a .urdf, in the base frame")
    p.add_argument("--path", required=True, metavar="FILE",
                   help='the waypoints: JSON {"waypoints": [[x, y, z, ax, ay, az], ...]} or CSV with those columns')
    p.add_argument("--method", default=DEFAULT_PATH_METHOD,
                   help=f"NAME or NAME:key=value[:...] (default {DEFAULT_PATH_METHOD}; {', '.join(PATH_PLANNERS)})")
    add_arm_argument(p)
    p.add_argument("--model", metavar="FILE", help="model file for the learned path methods")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the stochastic methods (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.add_argument("--png", metavar="FILE", help="draw the path and the arm in its world to FILE (PNG)")
    p.add_argument("--gif", metavar="FILE", help="animate the arm along the path in its world to FILE (GIF)")
    p.set_defaults(func=run)


def _out_file(value, flag, ext):
    if value is None:
        return
    if not value.lower().endswith(ext):
        raise UserError(f"{flag}: expected a file name ending in {ext}, got {value!r}")
    check_writable(value, flag)


def run(args) -> int:
    """Follow one path in one world; print the answer (text or JSON), draw it when asked.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed flags of :func:`register`'s parser.

    Returns
    -------
    int
        0 when every waypoint is solved, 1 when not.

    Raises
    ------
    UserError
        For bad arguments (printed as one line by :func:`agents.cli.main`).
    """
    from gsj_core import Chain, arm_record
    from gsj_env import Problem
    from gsj_env.worlds import check_reach, validate_pose

    from .evaluate import load_user_world
    from .pathfile import path_poses, read_path
    from .paths import build_path_planners

    seed = int_arg(args.seed, "--seed")
    arm = load_arm(args.arm)
    rows = read_path(args.path, "--path")
    poses = path_poses(rows)
    chain = arm if arm is not None else Chain.paper()
    for t, T in enumerate(poses):
        try:
            check_reach(chain, validate_pose("target", T))
        except ValueError as exc:
            where = f"waypoints[{t}]" if args.path.lower().endswith(".json") else f"waypoint {t}"
            raise UserError(f"--path: {args.path}: {where}: {str(exc).split(': ', 1)[-1]}") from None
    if "," in args.method:
        raise UserError(f"--method: expected one method, got {args.method!r}")
    planner = build_path_planners(args.method, args.model, flag="--method")[0]
    _out_file(args.png, "--png", ".png")
    _out_file(args.gif, "--gif", ".gif")
    world = load_user_world(args.world, poses[0], name="--world", chain=arm)
    try:
        problem = Problem(world)
    except ValueError as exc:
        raise UserError(f"--world/--path: {exc}") from None
    with problem:
        chain = problem.chain
        try:
            result = planner.follow(problem, poses, seed=seed)
        except ModelMismatch as exc:
            raise UserError(f"--method {planner.name}: the model does not match the environment: {exc}") from None
    out = result.to_json()
    out.update({"method": planner.describe(), "reason": result.reason, "world": args.world, "path": args.path,
                "arm": arm_record(chain, args.arm)})
    title = f"{planner.name} on {args.world}"
    if args.png:
        from .plots_path import plot_path

        plot_path(world, poses, result, args.png, title=title, chain=chain)
    if args.gif:
        from .plots_path import animate_path

        animate_path(world, poses, result, args.gif, title=title, progress=not args.json)
    if args.json:
        print(json.dumps(out, allow_nan=False))
    else:
        _print_text(out, result, args.png, args.gif)
    return 0 if result.success else 1


def _print_text(out: dict, result, png, gif) -> None:
    from gsj_core import arm_title

    W = result.n_waypoints
    print(f"arm           {arm_title(out['arm'])}")
    print(f"method        {out['method']}")
    if out["success"]:
        print(f"result        followed: all {W} waypoints solved (collision-free, within the joint limits, "
              "position and approach met)")
    else:
        print(f"result        {out['completed']} of {W} waypoints solved in order from the first: {out['reason']}")
    print(f"largest step  {out['max_joint_step_deg']:.2f} deg (a joint between consecutive solved waypoints)")
    print(f"solve         {out['solve_ms']:.1f} ms ({result.ms_per_waypoint:.2f} ms a waypoint), "
          f"{out['queries']} collision queries")
    print(" wp  solved  step(deg)  clearance  roll(deg)")
    for t, wp in enumerate(out["waypoints"]):
        step = result.joint_steps_deg[t - 1] if t else math.nan
        cl, roll = wp["min_clearance"], wp["roll_error"]
        print(f"{t:3d}  {'yes' if wp['success'] else 'no ':>6}  {_f(step, '9.2f')}  {_f(cl, '9.4f')}  "
              f"{_f(None if roll is None else math.degrees(roll), '+9.2f')}")
    for flag, f in (("picture", png), ("animation", gif)):
        if f:
            print(f"{flag:<13} {f}")
    sys.stdout.flush()


def _f(v, spec):
    if v is None or not np.isfinite(v):
        return "-".rjust(int(spec.lstrip("+").split(".")[0]))
    return format(v, spec)
