"""How long ``gsj evaluate`` takes to stop after a Ctrl-C (not a test): the command runs in a process group
of its own, gets SIGINT after ``--after`` seconds (the whole group, as a terminal's Ctrl-C; ``--parent-only``:
the gsj process alone, as ``kill -INT PID``), and the time to its exit is printed with its exit code and its
last line.

    .venv/bin/python benchmarks/bench_interrupt.py --workers 2
    .venv/bin/python benchmarks/bench_interrupt.py --workers 2 --parent-only
    .venv/bin/python benchmarks/bench_interrupt.py --ray
    .venv/bin/python benchmarks/bench_interrupt.py --env path --workers 2 --parent-only
    .venv/bin/python benchmarks/bench_interrupt.py --env path --workers 2 --parent-only --after 6 --jitter 4 \
        --load 3 --repeats 40 --quiet             # how reliably: the SIGINT at a random moment, the cores busy

The default reach evaluation is slow per target on purpose (``grid`` on the 12-joint arm's held-out suite:
seconds for some targets), so that a run that waits for the targets in progress shows it; ``--env path``
runs the path suite ``heldout-hard`` with the command's default methods.

For reliability rather than speed: ``--jitter S`` adds a random 0..S s to each ``--after`` (seeded:
``--seed``), ``--load K`` keeps K busy processes running meanwhile (a loaded machine, as a CI runner may
be), and a command that has not exited ``--timeout`` s after the SIGINT is counted as a hang: every
thread's stack is printed (the command is started as ``python -m agents.cli`` would be, with Python's fault
handler registered on SIGUSR1 and writing to a file of its own: gsj's console filters fd 2 through a
thread that a stuck process may not run), then the command is killed. The last line counts the exits.
"""

from __future__ import annotations

import argparse
import collections
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: ``python -c _BOOT DUMP ARGS``: ``python -m agents.cli ARGS``, every thread's stack written to DUMP on SIGUSR1
_BOOT = ("import faulthandler, runpy, signal, sys; "
         "faulthandler.register(signal.SIGUSR1, file=open(sys.argv.pop(1), 'w'), all_threads=True); "
         "runpy.run_module('agents.cli', run_name='__main__', alter_sys=True)")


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
    ap.add_argument("--jitter", type=float, default=0.0, help="a random 0..S s more before each SIGINT")
    ap.add_argument("--seed", type=int, default=0, help="of --jitter's delays")
    ap.add_argument("--load", type=int, default=0, help="busy processes kept running meanwhile")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds after the SIGINT that count as a hang")
    ap.add_argument("--quiet", action="store_true", help="a line per repeat only when it did not exit 130")
    args = ap.parse_args(argv)
    for name in ("after", "jitter", "timeout"):
        if getattr(args, name) < 0:
            ap.error(f"--{name}: expected seconds >= 0, got {getattr(args, name)}")
    if args.load < 0 or args.repeats < 1:
        ap.error("--load: expected >= 0; --repeats: expected >= 1")
    reach = args.env == "reach"
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--env", args.env, "--no-progress",
           "--suite", args.suite or ("heldout" if reach else "heldout-hard")]
    arm = args.arm or ("examples/arms/snake12.json" if reach else None)
    methods = args.methods or ("grid" if reach else None)
    cmd += ["--arm", arm] if arm else []
    cmd += ["--methods", methods] if methods else []
    cmd += ["--workers", str(args.workers)] if args.workers else []
    cmd += ["--ray"] if args.ray else []
    dump = tempfile.NamedTemporaryFile(prefix="bench_interrupt_", suffix=".txt", delete=False).name
    cmd[1:3] = ["-c", _BOOT, dump]
    print("-m agents.cli", " ".join(cmd[4:]), f"; SIGINT to {'the gsj process' if args.parent_only else 'its process group'} "
          f"after {args.after:g} s")
    # the command gets SIGINT as from a terminal, even where this script was started ignoring it (a background
    # job of a shell script): a handler of Python's, unlike SIG_IGN, is not inherited across exec
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rng = random.Random(args.seed)
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.load)]
    codes, waits = collections.Counter(), []
    try:
        for rep in range(args.repeats):
            proc = subprocess.Popen(cmd, cwd=_ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                    start_new_session=True)
            time.sleep(args.after + rng.uniform(0.0, args.jitter))
            if proc.poll() is not None:
                print(f"repeat {rep}: the command ended before the SIGINT (exit {proc.returncode}); use a longer run")
                return 1
            (os.kill if args.parent_only else os.killpg)(proc.pid, signal.SIGINT)
            t0 = time.perf_counter()
            try:
                _, err = proc.communicate(timeout=args.timeout)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGUSR1)                # the fault handler writes the threads' stacks
                time.sleep(1.0)
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
                codes["hang"] += 1
                with open(dump) as fh:
                    stacks = fh.read()
                print(f"repeat {rep}: HANG, no exit {args.timeout:g} s after the SIGINT; its threads:\n{stacks[-8000:]}")
                continue
            wait = time.perf_counter() - t0
            codes[proc.returncode] += 1
            waits.append(wait)
            last = (err.strip().splitlines() or [""])[-1]
            if not args.quiet or proc.returncode != 130:
                print(f"repeat {rep}: exit {proc.returncode} {wait:.2f} s after the SIGINT; last line: {last}")
    finally:
        for b in busy:
            b.kill()
        os.unlink(dump)
    exits = ", ".join(f"{n} x exit {c}" for c, n in sorted(codes.items(), key=lambda kv: str(kv[0])))
    stops = f"; seconds to the exit: median {statistics.median(waits):.2f}, max {max(waits):.2f}" if waits else ""
    print(f"{args.repeats} repeats: {exits}{stops}")
    return 0 if set(codes) == {130} else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
