"""agents.console.PybulletFilter: a child process that outlives the filter does not hold up its exit."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

SCRIPT = textwrap.dedent("""
    import os, subprocess, sys, time
    from agents.console import PybulletFilter
    with PybulletFilter():
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])   # holds fds 1 and 2
        os.write(1, b"pybullet build time: Jan 1 2025\\nkept line\\n")
        os.write(2, b"kept on stderr")
        t = time.perf_counter()
    took = time.perf_counter() - t
    child.kill()
    child.wait()
    print(f"exit took {took:.3f}")
""")


def test_a_child_holding_the_pipes_does_not_delay_the_exit():
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "kept line" and "pybullet" not in proc.stdout      # forwarded, banner dropped
    assert proc.stderr == "kept on stderr"
    took = float(lines[-1].split()[-1])
    assert took < 2.0, took                    # the pumps waited 5 s each for an end of file before
