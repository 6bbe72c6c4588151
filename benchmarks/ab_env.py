"""The environments' step time of this tree against another checkout, interleaved block by block (the
machine's speed drifts over minutes and other processes share it: only an interleaved comparison
separates a code change from the drift).

    .venv/bin/python benchmarks/ab_env.py --base /path/to/other/checkout [--rounds 15] [--steps 2000]

Two worker processes (one per tree, each importing its own gsj_env) build the same seeded envs and warm
them; then, round by round, each runs the same block of steps in turn (the order alternating between
rounds). Cases: gsj/TunnelReach-v0 with seeded random actions (the default training family), whole
witness episodes of TunnelReach on ``heldout`` (every joint placed and the final verdict), and
gsj/TunnelPath-v0 with seeded random actions. Prints the median and best us/step of each side and the
median of the per-round ratios (this tree / base).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("reach-random", "reach-witness", "path-random")


def _worker() -> int:
    import gymnasium as gym
    import numpy as np

    import gsj_env  # noqa: F401  (registers the envs)

    envs = {"reach-random": gym.make("gsj/TunnelReach-v0").unwrapped,
            "reach-witness": gym.make("gsj/TunnelReach-v0", suite="heldout").unwrapped,
            "path-random": gym.make("gsj/TunnelPath-v0").unwrapped}
    plans = []
    env = envs["reach-witness"]
    for k in range(20):
        env.reset(options={"index": k})
        prob = env.problem
        J = prob.start()
        acts = []
        for s in prob.sections:
            a, _ = prob.action_for(s, J, prob.world.witness[s])
            acts.append(a.astype(np.float32))
            J = prob.with_joint(J, s, prob.world.witness[s])
        plans.append(acts)
    rngs = {}
    for name in ("reach-random", "path-random"):
        e = envs[name]
        e.reset(seed=0)
        rngs[name] = np.random.default_rng(0)

    def run(name, steps):
        e = envs[name]
        if name == "reach-witness":
            t = time.perf_counter()
            done = 0
            k = 0
            while done < steps:
                e.reset(options={"index": k % 20})
                for a in plans[k % 20]:
                    e.step(a)
                    done += 1
                k += 1
            return (time.perf_counter() - t) / done
        rng = rngs[name]
        acts = rng.uniform(-1, 1, (steps,) + e.action_space.shape).astype(np.float32)
        t = time.perf_counter()
        for k in range(steps):
            _, _, term, trunc, _ = e.step(acts[k])
            if term or trunc:
                e.reset()
        return (time.perf_counter() - t) / steps

    for name in CASES:                       # warm: worlds built, caches filled
        run(name, 2000)
    print("ready", flush=True)
    for line in sys.stdin:
        name, steps = line.split()
        print(json.dumps(run(name, int(steps)) * 1e6), flush=True)
    return 0


def _spawn(tree: Path):
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    p = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker"], cwd=str(tree), env=env,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    while True:
        line = p.stdout.readline()
        if not line:
            raise SystemExit(f"worker for {tree} died")
        if line.strip() == "ready":
            return p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", help="the other checkout (a directory with gsj_env/)")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return _worker()
    if not args.base or not (Path(args.base) / "gsj_env").is_dir():
        ap.error(f"--base: expected a checkout with a gsj_env/ folder, got {args.base!r}")
    sides = {"base": _spawn(Path(args.base).resolve()), "this": _spawn(ROOT)}
    times = {(c, s): [] for c in CASES for s in sides}
    try:
        for r in range(args.rounds):
            order = ("base", "this") if r % 2 == 0 else ("this", "base")
            for case in CASES:
                for side in order:
                    p = sides[side]
                    p.stdin.write(f"{case} {args.steps}\n")
                    p.stdin.flush()
                    times[(case, side)].append(json.loads(p.stdout.readline()))
    finally:
        for p in sides.values():
            p.stdin.close()
            p.wait()
    print(f"{args.rounds} rounds of {args.steps} steps per case, interleaved; us/step")
    print("| case | base median | this median | base best | this best | median ratio this/base |")
    print("|---|---:|---:|---:|---:|---:|")
    for case in CASES:
        b, t = times[(case, "base")], times[(case, "this")]
        ratio = statistics.median(x / y for x, y in zip(t, b))
        print(f"| {case} | {statistics.median(b):.1f} | {statistics.median(t):.1f} | {min(b):.1f} | {min(t):.1f} "
              f"| {ratio:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
