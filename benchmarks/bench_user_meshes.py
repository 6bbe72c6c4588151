"""User meshes solved from the command line for the user's arm, each answer verified independently.

For each suite file (default examples/worlds/pipes8.json and pipes12.json, written by
examples/make_pipes.py) and each method, every world is solved by ``gsj solve --arm ARM --world W
--target ... --method M --json`` in a fresh process (as a user would run it); the answer is then
checked here, apart from the planner: the joint angles inside the arm's box (``Chain.within_limits``),
the tip of ``gsj_core.forward`` at the target position and approach (1e-5), the joint centres equal to
the printed ones, and the configuration collision-free in the world (``Problem.check``). Prints one
Markdown row per suite and method: solved and verified, the solve time printed by gsj (``solve_ms``,
planning only) and the wall time of the whole command.

Usage: .venv/bin/python benchmarks/bench_user_meshes.py [--suites FILE ...] [--methods greedy,oracle]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from gsj_core import Chain, forward  # noqa: E402


def verify(chain: Chain, world_path: str, target: list, out: dict) -> bool:
    """True when ``out`` (``gsj solve --json``) is a solution of ``chain`` in the world, checked here."""
    from gsj_env import Problem
    from agents.evaluate import load_user_world, parse_target

    beta, gamma = np.array(out["beta"]), np.array(out["gamma"])
    if beta.shape != (chain.n,) or not bool(chain.within_limits(beta, gamma)):
        return False
    frames = forward(chain, beta, gamma)
    a = np.array(target[3:]) / np.linalg.norm(target[3:])
    if not (np.allclose(frames[-1, :3, 3], target[:3], atol=1e-5) and np.allclose(frames[-1, :3, 2], a, atol=1e-5)):
        return False
    joints = np.array(out["joints"])
    if not np.allclose(frames[1:, :3, 3], joints[1:], atol=1e-6):
        return False
    world = load_user_world(world_path, parse_target([repr(v) for v in target]), chain=chain)
    with Problem(world) as prob:
        return not prob.check(joints).collides


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suites", nargs="+", default=[os.path.join(ROOT, "examples", "worlds", f"pipes{n}.json")
                                                     for n in (8, 12)])
    ap.add_argument("--methods", default="greedy,oracle")
    args = ap.parse_args(argv)
    gsj = [sys.executable, "-m", "agents.cli"]
    rows = ["| suite | arm | method | solved and verified | solve_ms (median) | command wall time (median) |",
            "| --- | --- | --- | ---: | ---: | ---: |"]
    for suite_path in args.suites:
        with open(suite_path) as fh:
            suite = json.load(fh)
        base = os.path.dirname(os.path.abspath(suite_path))
        arm_path = os.path.normpath(os.path.join(base, suite["arm"]))
        chain = Chain.from_file(arm_path)
        for method in args.methods.split(","):
            ok, ms, wall = 0, [], []
            for entry in suite["worlds"]:
                world = os.path.join(base, entry["world"])
                cmd = gsj + ["solve", "--arm", os.path.relpath(arm_path, ROOT), "--world", os.path.relpath(world, ROOT),
                             "--target", *map(repr, entry["target"]), "--method", method, "--json"]
                t0 = time.perf_counter()
                proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
                wall.append(time.perf_counter() - t0)
                if proc.returncode not in (0, 1):
                    raise SystemExit(f"{' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()}")
                out = json.loads(proc.stdout)
                ms.append(out["solve_ms"])
                good = bool(out["success"]) and verify(chain, world, entry["target"], out)
                if out["success"] and not good:
                    raise SystemExit(f"{entry['world']} {method}: gsj says solved, the check here disagrees")
                ok += good
                print(f"{suite['name']} {entry['name']} {method}: {'solved' if good else out['reason']}, "
                      f"{out['solve_ms']:.0f} ms", file=sys.stderr)
            rows.append(f"| {suite['name']} ({len(suite['worlds'])}) | n = {chain.n} | {method} | "
                        f"{ok}/{len(suite['worlds'])} | {statistics.median(ms):,.0f} ms | "
                        f"{statistics.median(wall):.1f} s |")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
