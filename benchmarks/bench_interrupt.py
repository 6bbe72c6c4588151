"""How long ``gsj evaluate`` takes to stop after a Ctrl-C (not a test): the command runs in a process group
of its own, gets SIGINT after ``--after`` seconds (the whole group, as a terminal's Ctrl-C; ``--parent-only``:
the gsj process alone, as ``kill -INT PID``), and the time to its exit is printed with its exit code and its
last line.

    .venv/bin/python benchmarks/bench_interrupt.py --workers 2
    .venv/bin/python benchmarks/bench_interrupt.py --workers 2 --parent-only
    .venv/bin/python benchmarks/bench_interrupt.py --ray
    .venv/bin/python benchmarks/bench_interrupt.py --env path --workers 2 --parent-only

The default reach evaluation is slow per target on purpose (``grid`` on the 12-joint arm's held-out suite:
seconds for some targets), so that a run that waits for the targets in progress shows it; ``--env path``
runs the path suite ``heldout-hard`` with the command's default methods.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--ray", action="store_true", help="--ray (a local Ray) instead of local workers")
    ap.add_argument("--after", type=float, default=6.0, help="seconds before the SIGINT (default 6)")
    ap.add_argument("--parent-only", action="store_true", help="SIGINT to the gsj process only")
    ap.add_argument("--env", default="reach", choices=("reach", "path"))
    ap.add_argument("--suite", default=None, help="default heldout (reach), heldout-hard (path)")
    ap.add_argument("--arm", default=None, help="default examples/arms/snake12.json (reach), the paper's (path)")
    ap.add_argument("--methods", default=None, help="default grid (reach), the command's (path)")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)
    reach = args.env == "reach"
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--env", args.env, "--no-progress",
           "--suite", args.suite or ("heldout" if reach else "heldout-hard")]
    arm = args.arm or ("examples/arms/snake12.json" if reach else None)
    methods = args.methods or ("grid" if reach else None)
    cmd += ["--arm", arm] if arm else []
    cmd += ["--methods", methods] if methods else []
    cmd += ["--workers", str(args.workers)] if args.workers else []
    cmd += ["--ray"] if args.ray else []
    print(" ".join(cmd[1:]), f"; SIGINT to {'the gsj process' if args.parent_only else 'its process group'} "
          f"after {args.after:g} s")
    # the command gets SIGINT as from a terminal, even where this script was started ignoring it (a background
    # job of a shell script): a handler of Python's, unlike SIG_IGN, is not inherited across exec
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for rep in range(args.repeats):
        proc = subprocess.Popen(cmd, cwd=_ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        time.sleep(args.after)
        if proc.poll() is not None:
            print(f"repeat {rep}: the command ended before the SIGINT (exit {proc.returncode}); use a longer run")
            return 1
        (os.kill if args.parent_only else os.killpg)(proc.pid, signal.SIGINT)
        t0 = time.perf_counter()
        _, err = proc.communicate()
        wait = time.perf_counter() - t0
        last = (err.strip().splitlines() or [""])[-1]
        print(f"repeat {rep}: exit {proc.returncode} {wait:.2f} s after the SIGINT; last line: {last}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
