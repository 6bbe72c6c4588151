"""One process against ``--workers N`` and ``--ray local``: wall-clock time of a whole evaluation, and the answers.

Each repeat runs the modes interleaved on the same suite and methods, as ``gsj evaluate`` does (the
process pool's start, and Ray's start and stop, are inside the timed span):

- ``one``: :func:`agents.evaluate.run_suite` in this process;
- ``workers``: ``run_suite_parallel(workers=N)``, this process solving beside N - 1 started ones (started
  by ``--start-method``, default what ``gsj evaluate`` would use here: agents.parallel.default_start_method,
  decided before this script's CPU-sampling thread runs);
- ``ray``: ``run_suite_parallel(ray="local", workers=RAY_WORKERS)``, this process beside the actors;
- ``workers-alone`` / ``ray-alone``: the same with ``here=False`` (only the started workers / actors solve);
- ``ray-bare``: Ray alone, no target: ``agents.parallel.ray_connect("local")`` as ``--ray local`` starts it,
  one empty task per CPU, ``ray.shutdown()``. The floor under ``ray``: with one process taking T seconds and
  Ray's bare cost B, ``--ray local`` on two cores can be at most T / (T / 2 + B) times faster (printed);
- ``cli-one`` / ``cli-workers`` / ``cli-ray``: the whole command, ``python -m agents.cli evaluate ... --json``
  (``--workers N`` / ``--ray --workers K``) in a subprocess, what a user waits for (start-up, imports and
  exit included); their answers are checked against each other's JSON (decision times aside).

Prints the median per mode, every run, the speed-ups against one process, the CPU seconds (in all, and
those of the processes the run started) and the load average around every run (the machine is shared:
read the figures with it), and checks that every mode gave the same per-target answers (success, reason, queries, distances, branches; decision times aside).
The CPU seconds are this process' (exact) and its descendants' (the pool's workers, Ray's processes and
actors; read from /proc every 0.5 s, so a process' last half second can be missed): they tell the work
apart from the waiting (with free cores, N solvers take about CPU / N).

Usage: .venv/bin/python benchmarks/bench_scale.py [--suite heldout-hard] [--methods oracle,policy-search]
       [--limit N] [--workers 2] [--ray-workers K] [--repeats 3] [--seed 0]
       [--modes one workers ray workers-alone ray-alone ray-bare] [--start-method fork|spawn|forkserver]
       (with a Ray mode in the same call the local workers are spawned: a process that ran Ray does not fork
       safely; run --modes one workers alone to measure forked ones)
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from agents.cli_args import build_planners  # noqa: E402
from agents.evaluate import load_suite, run_suite  # noqa: E402
from agents.parallel import default_start_method, run_suite_parallel  # noqa: E402


def answers(runs) -> list:
    """Everything of a run but the decision times."""
    out = []
    for r in runs:
        for k, x in r.results.items():
            out.append((r.index, r.name, r.seed, k, x.success, x.reason, x.queries, x.distances.tobytes(),
                        x.branches.tobytes()))
    return out


MODES = ("one", "workers", "ray", "workers-alone", "ray-alone", "ray-bare", "cli-one", "cli-workers", "cli-ray")


def _ray_bare(workers) -> None:
    """Mode ray-bare: start a local Ray as ``--ray local`` does, run one empty task per CPU, stop it."""
    import ray

    from agents.parallel import ray_connect

    if not ray_connect("local", workers):
        raise RuntimeError("ray-bare: this process was connected to Ray already")
    try:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        ray.get([ray.remote(num_cpus=1)(_empty).remote() for _ in range(cpus)])
    finally:
        ray.shutdown()


def _empty() -> int:
    return 0
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_TIMES = ("solve_ms", "solve_ms_median", "solve_ms_max")


def _cli(mode: str, args, path: str) -> list:
    """``gsj evaluate`` in a subprocess (mode cli-one / cli-workers / cli-ray); its JSON records without times."""
    import json
    import subprocess

    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--suite", args.suite, "--methods", args.methods,
           "--seed", str(args.seed), "--no-progress", "--json", path]
    cmd += ["--limit", str(args.limit)] if args.limit else []
    if mode == "cli-workers":
        cmd += ["--workers", str(args.workers)]
    elif mode == "cli-ray":
        cmd += ["--ray"] + (["--workers", str(args.ray_workers)] if args.ray_workers else [])
    proc = subprocess.run(cmd, cwd=_ROOT, capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()[-500:]}")
    with open(path) as fh:
        records = json.load(fh)
    for r in records:
        for k in _TIMES:
            r.pop(k, None)
        for t in r["targets"]:
            t.pop("solve_ms", None)
    return records
_TICK = os.sysconf("SC_CLK_TCK")


def _proc_table() -> dict:
    """pid -> (ppid, start time, CPU seconds) of every process (Linux /proc)."""
    out = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat") as fh:
                text = fh.read()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2:].split()
        out[int(name)] = (int(fields[1]), int(fields[19]), (int(fields[11]) + int(fields[12])) / _TICK)
    return out


class DescendantsCPU:
    """The CPU seconds of this process' descendants while it runs (a thread reading /proc every
    ``every`` seconds; a process' last CPU before it ends can be missed, at most ``every`` seconds of it)."""

    def __init__(self, every: float = 0.5):
        self.every, self.seen = every, {}
        self._halt = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _sample(self) -> None:
        table, me = _proc_table(), os.getpid()
        for pid, (ppid, start, cpu) in table.items():
            p, hops = ppid, 0
            while p not in (0, 1, me) and p in table and hops < 64:
                p, hops = table[p][0], hops + 1
            if p == me:
                self.seen[(pid, start)] = max(cpu, self.seen.get((pid, start), 0.0))

    def _run(self) -> None:
        while not self._halt.wait(self.every):
            self._sample()

    def __enter__(self):
        self._sample()
        self.base = dict(self.seen)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._halt.set()
        self._thread.join()
        self._sample()
        self.total = sum(v - self.base.get(k, 0.0) for k, v in self.seen.items())


def _own_cpu() -> float:
    """CPU seconds of this process (all its threads)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="heldout-hard")
    ap.add_argument("--methods", default="oracle,policy-search")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2, help="--workers N: the solving processes in all")
    ap.add_argument("--ray-workers", type=int, default=None,
                    help="the Ray actors (default: the local Ray's CPUs, this machine's)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--modes", nargs="+", default=["one", "workers", "ray"], choices=MODES)
    ap.add_argument("--start-method", default=None, choices=("fork", "spawn", "forkserver"),
                    help="how the local workers start (default: gsj evaluate's choice on this machine; spawn "
                         "when this call also runs Ray)")
    args = ap.parse_args(argv)
    local = {"workers", "workers-alone"} & set(args.modes)
    with_ray = bool({"ray", "ray-alone", "ray-bare"} & set(args.modes))
    if args.start_method == "fork" and local and with_ray:
        ap.error("--start-method fork: not with a Ray mode in the same call (a forked worker of a process that "
                 "ran Ray can die: gRPC); run the Ray modes in a call of their own")
    if args.start_method is None:
        args.start_method = default_start_method()
        if args.start_method == "fork" and local and with_ray:
            args.start_method = "spawn"
            print("local workers spawned, not forked: this call also runs Ray, and a process that ran Ray "
                  "does not fork safely (--modes one workers in a call of its own forks them)", flush=True)
    suite = load_suite(args.suite, limit=args.limit)
    planners = build_planners(args.methods)
    times = {m: [] for m in args.modes}
    cpus = {m: [] for m in args.modes}
    kid_cpus = {m: [] for m in args.modes}
    loads = {m: [] for m in args.modes}
    ref = cli_ref = None
    tmp = tempfile.mkdtemp(prefix="bench_scale_")
    for rep in range(args.repeats):
        for mode in args.modes:
            fresh = load_suite(args.suite, limit=args.limit)          # no world built by an earlier run
            load0 = os.getloadavg()[0]
            c0 = _own_cpu()
            with DescendantsCPU() as kids:
                t0 = time.perf_counter()
                if mode == "one":
                    runs = run_suite(fresh.worlds, planners, seed=args.seed, progress=False, keep_worlds=False)
                elif mode.startswith("cli-"):
                    runs = _cli(mode, args, os.path.join(tmp, f"{mode}.json"))
                elif mode == "ray-bare":
                    _ray_bare(args.ray_workers)
                    runs = None
                else:
                    ray = mode.startswith("ray")
                    runs = run_suite_parallel(fresh, args.methods, seed=args.seed,
                                              workers=args.ray_workers if ray else args.workers,
                                              ray="local" if ray else None, progress=False, keep_worlds=False,
                                              here=not mode.endswith("-alone"), start_method=args.start_method)
                times[mode].append(time.perf_counter() - t0)
            cpus[mode].append(_own_cpu() - c0 + kids.total)
            kid_cpus[mode].append(kids.total)
            loads[mode].append((load0, os.getloadavg()[0]))
            if mode == "ray-bare":
                print(f"repeat {rep} {mode:8s} {times[mode][-1]:7.1f} s  cpu {cpus[mode][-1]:6.1f} s "
                      f"(started processes {kid_cpus[mode][-1]:5.1f})  load {load0:.2f} -> "
                      f"{os.getloadavg()[0]:.2f}  (no target)", flush=True)
                continue
            if mode.startswith("cli-"):
                cli_ref = runs if cli_ref is None else cli_ref
                same = runs == cli_ref
                print(f"repeat {rep} {mode:8s} {times[mode][-1]:7.1f} s  cpu {cpus[mode][-1]:6.1f} s "
                      f"(started processes {kid_cpus[mode][-1]:5.1f})  load {load0:.2f} -> "
                      f"{os.getloadavg()[0]:.2f}  JSON {'identical' if same else 'DIFFERS'}", flush=True)
                if not same:
                    print("the JSON records differ from the first command's", file=sys.stderr)
                    return 1
                continue
            got = answers(runs)
            ref = got if ref is None else ref
            same = got == ref
            print(f"repeat {rep} {mode:8s} {times[mode][-1]:7.1f} s  cpu {cpus[mode][-1]:6.1f} s "
                  f"(started processes {kid_cpus[mode][-1]:5.1f})  load {load0:.2f} -> {os.getloadavg()[0]:.2f}  "
                  f"answers {'identical' if same else 'DIFFER'}", flush=True)
            if not same:
                print("the answers differ from the first run's", file=sys.stderr)
                return 1
    print(f"\n{suite.name}: {len(suite.worlds)} targets, methods {args.methods}, --workers {args.workers} (started by {args.start_method}), "
          f"Ray actors {args.ray_workers or 'default (one per CPU but one, beside this process)'}, {args.repeats} repeats, {os.cpu_count()} CPUs, "
          f"load average now {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("| mode | median s | runs s | speed-up vs one (cli-: vs gsj evaluate) | CPU s (median) | of which started "
          "processes | load average (before -> after) |")
    print("| --- | ---: | --- | ---: | ---: | ---: | --- |")
    bases = {k: statistics.median(times[k]) if k in times else float("nan") for k in ("one", "cli-one")}
    for mode in args.modes:
        med = statistics.median(times[mode])
        base = bases["cli-one" if mode.startswith("cli-") else "one"]
        lo = ", ".join(f"{a:.1f}->{b:.1f}" for a, b in loads[mode])
        label = {"workers": f"--workers {args.workers}", "ray": "--ray local",
                 "workers-alone": f"--workers {args.workers} (workers alone)", "ray-alone": "--ray local (actors alone)",
                 "cli-one": "gsj evaluate", "cli-workers": f"gsj evaluate --workers {args.workers}",
                 "cli-ray": "gsj evaluate --ray", "ray-bare": "Ray alone (start, empty tasks, stop)"}
        print(f"| {label.get(mode, mode)} | {med:.1f} | "
              f"{', '.join(f'{t:.1f}' for t in times[mode])} | {'-' if mode == 'ray-bare' else f'{base / med:.2f}x'} | "
              f"{statistics.median(cpus[mode]):.1f} | {statistics.median(kid_cpus[mode]):.1f} | {lo} |")
    if "ray-bare" in times and "one" in times:
        t, b = bases["one"], statistics.median(times["ray-bare"])
        print(f"--ray local on 2 cores: a speed-up of {t / (t / 2 + b):.2f}x at most here (one process {t:.1f} s, "
              f"Ray alone {b:.1f} s): >= 1.5x needs one process >= {6 * b:.0f} s")
    if ref is not None:
        print("success rates: " + ", ".join(
            f"{k} {np.mean([x[4] for x in ref if x[3] == k]):.3f}" for k in [p.name for p in planners]))
    if cli_ref is not None:
        print("gsj evaluate success rates: " + ", ".join(f"{r['method']} {r['success_rate']:.3f}" for r in cli_ref))
    return 0


if __name__ == "__main__":
    sys.exit(main())
