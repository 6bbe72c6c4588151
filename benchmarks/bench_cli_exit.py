"""How long ``gsj`` takes to exit once its answer is out (not a test): the seconds from the command's last
line on stdout to the end of its process, and the whole command's wall-clock time.

The command runs as a user runs it (``python -m agents.cli``, the console entry point, in this checkout),
in a subprocess whose stdout is read line by line; the last line of ``gsj evaluate --json F`` ("wrote F")
comes after everything it writes, so what follows it is the interpreter's shutdown (and the wait for any
worker processes). Then the same evaluation once in this process (``agents.cli.main``, no output) and the
count of the objects the garbage collector tracks after it: what the shutdown collected before
``agents.cli.console`` froze them. Run it from two checkouts in turn for an A/B (benchmarks/README.md).

    .venv/bin/python benchmarks/bench_cli_exit.py [--repeats 5] [--suite heldout-hard]
        [--methods oracle,policy-search] [--workers N]
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import io
import os
import statistics
import subprocess
import sys
import tempfile
import time

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, _ROOT)                    # this checkout's gsj, as the commands it times


def one_run(args, path: str) -> tuple[float, float]:
    """(seconds from the last stdout line to the exit, seconds of the whole command) of one command."""
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--suite", args.suite, "--methods", args.methods,
           "--no-progress", "--json", path]
    cmd += ["--workers", str(args.workers)] if args.workers else []
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=_ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            env={**os.environ, "MPLBACKEND": "Agg"})
    last = t0
    for _ in proc.stdout:
        last = time.perf_counter()
    code = proc.wait()
    end = time.perf_counter()
    if code != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {code}")
    return end - last, end - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--suite", default="heldout-hard")
    ap.add_argument("--methods", default="oracle,policy-search")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"--repeats: expected a positive integer, got {args.repeats}")
    exits, walls = [], []
    with tempfile.TemporaryDirectory(prefix="bench_cli_exit_") as tmp:
        for rep in range(args.repeats):
            e, w = one_run(args, os.path.join(tmp, "out.json"))
            exits.append(e)
            walls.append(w)
            print(f"repeat {rep}: exit {e:.3f} s, command {w:.2f} s", flush=True)
    print(f"{_ROOT}: gsj evaluate --suite {args.suite} --methods {args.methods}"
          f"{f' --workers {args.workers}' if args.workers else ''}, {args.repeats} runs: exit median "
          f"{statistics.median(exits):.3f} s ({min(exits):.3f}-{max(exits):.3f}), command median "
          f"{statistics.median(walls):.2f} s")
    from agents.cli import main as gsj_main

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        code = gsj_main(["evaluate", "--suite", args.suite, "--methods", args.methods, "--no-progress"])
    if code != 0:
        raise RuntimeError(f"agents.cli.main: exit {code}")
    print(f"objects the garbage collector tracks after the same evaluation in this process: {len(gc.get_objects()):,}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
