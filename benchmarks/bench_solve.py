"""Closed-form IK (gsj_core.solve) against a numerical baseline (damped least squares), one core.

Targets: random in-limit joint angles (explicit seed) -> forward kinematics -> tip pose, so every
target is reachable within the limits (the sampled configuration is a witness). Methods, all on the
same targets and measured in the same run, interleaved repeat by repeat (timings are medians):

* ``closed form, witness distances``: ``solve`` given the distances and branches of the witness
  (``distances_from_joints``, not timed). The primary timing: what the closed form costs once the
  distances are known (in the project a policy supplies them).
* ``closed form, blind distances``: distances chosen without the witness by a fixed rule (branch True
  in every section; l_v at the midpoint of its Eq. (11) interval; l_O, and for section 1 l_v,2, at the
  midpoint of the admissible interval given the joints already placed: gsj_core.lO_interval /
  lv2_interval), then ``solve``. Timed: the rule and the solve. Shows what the closed form needs.
* ``DLS, batched``: gsj_core.numerical.dls_ik from its fixed seed, vectorized over the targets (the
  first --dls-targets of them).
* ``DLS, one target per call`` and ``closed form, one target per call``: a Python loop of single-target
  calls on the first --loop-targets targets (the cost of one IK call, e.g. in a control loop).

Success: closed form = feasible, within the joint limits, and the forward kinematics of the solved
angles meet tip position and approach to 1e-9. DLS = position and approach errors <= --dls-tol within
--dls-iters iterations (within the limits by construction: the iterates are clamped to the box).

Speed vs DLS: the DLS time per solve divided by the method's, in the same calling mode (batched rows
against the batched DLS, per-call rows against the per-call DLS).

Usage: .venv/bin/python benchmarks/bench_solve.py --n 5 12 --targets 100000 --json out/bench.json
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):     # one core, before numpy
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from gsj_core import (Chain, distance_bounds, distance_index, distances_from_joints, forward,  # noqa: E402
                      lO_interval, lv2_interval, solve, sphere_intersection)
from gsj_core.numerical import dls_ik  # noqa: E402

#: closed-form success tolerance on tip position and approach
CF_TOL = 1e-9


def make_targets(chain: Chain, count: int, seed: int):
    """Tip poses of ``count`` random in-limit configurations, with their (distances, branches)."""
    rng = np.random.default_rng([seed, chain.n])
    beta = rng.uniform(chain.beta_lo, chain.beta_hi, (count, chain.n))
    gamma = rng.uniform(chain.gamma_lo, chain.gamma_hi, (count, chain.n))
    frames = forward(chain, beta, gamma)
    distances, branches = distances_from_joints(chain, frames[..., :3, 3])
    return np.ascontiguousarray(frames[:, -1]), distances, branches


def blind_distances(chain: Chain, tip: np.ndarray, bounds):
    """The fixed blind rule of the module doc: distances (B, 2n-5), branches (B, n-2), and whether every
    admissible interval was non-empty. Batched; loops over the sections only."""
    n, count = chain.n, tip.shape[0]
    origin = np.zeros(3)
    joints = [None] * (n + 1)
    joints[n] = tip[:, :3, 3]
    joints[n - 1] = joints[n] - chain.lengths[n - 1] * tip[:, :3, 2]              # Eq. (4)
    distances = np.empty((count, chain.n_distances))
    branches = np.ones((count, chain.n_sections), dtype=bool)
    ok = np.ones(count, dtype=bool)
    for i in range(n - 2, 0, -1):
        iv, io = distance_index(chain, i)
        if i >= 2:
            l_v = np.full(count, 0.5 * (bounds.lv_min[i] + bounds.lv_max[i]))
            lo, hi, nonempty = lO_interval(chain, i, joints[i + 1], joints[i + 2], l_v, bounds)
            ok &= nonempty
            l_o = np.where(ok, 0.5 * (lo + hi), bounds.lO_min[i])
            hit = sphere_intersection(origin, l_o, joints[i + 1], chain.lengths[i], joints[i + 2], l_v)
            distances[:, iv], distances[:, io] = l_v, l_o
        else:
            lo, hi, nonempty = lv2_interval(chain, joints[2], joints[3], bounds)
            ok &= nonempty
            l_v = np.where(ok, 0.5 * (lo + hi), bounds.lv_min[1])
            hit = sphere_intersection(origin, chain.lengths[0], joints[2], chain.lengths[1], joints[3], l_v)
            distances[:, iv] = l_v
        ok &= hit.exists
        joints[i] = np.where(ok[:, None], hit.plus, 0.5 * joints[i + 1])       # finite placeholder on failure
    return distances, branches, ok


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown cpu"


def cf_success(sol) -> np.ndarray:
    return sol.feasible & sol.within_limits & (sol.position_error <= CF_TOL) & (sol.approach_error <= CF_TOL)


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def bench_n(n: int, args) -> list[dict]:
    chain = Chain.uniform(n)
    bounds = distance_bounds(chain)                                   # per-chain precomputation, not timed
    tip, dist, br = make_targets(chain, args.targets, args.seed)
    m = min(args.dls_targets, args.targets)
    loop = min(args.loop_targets, args.targets)
    dls_kw = dict(iters=args.dls_iters, damping=args.dls_damping, tol=args.dls_tol)
    tip_d = tip[:m]

    def cf_witness():
        return solve(chain, tip, dist, br)

    def cf_blind():
        d, b, _ = blind_distances(chain, tip, bounds)
        return solve(chain, tip, d, b)

    def dls_batched():
        return dls_ik(chain, tip_d, **dls_kw)

    def cf_loop():
        return [solve(chain, tip[k], dist[k], br[k]) for k in range(loop)]

    def dls_loop():
        return [dls_ik(chain, tip[k], **dls_kw) for k in range(loop)]

    methods = [("closed form, witness distances", "batched", args.targets, cf_witness),
               ("closed form, blind distances", "batched", args.targets, cf_blind),
               ("DLS, batched", "batched", m, dls_batched)]
    if loop > 0:
        methods += [("closed form, one target per call", "per call", loop, cf_loop),
                    ("DLS, one target per call", "per call", loop, dls_loop)]
    times = {name: [] for name, *_ in methods}
    results = {}
    for name, *_, fn in methods:                                      # warm-up, and the results
        _, results[name] = timed(fn)
    for _ in range(args.repeats):                                     # interleaved: load hits all alike
        for name, *_, fn in methods:
            dt, _ = timed(fn)
            times[name].append(dt)

    def success_of(name):
        res = results[name]
        if name.startswith("closed form"):
            if isinstance(res, list):
                return np.array([bool(cf_success(r)) for r in res])
            return cf_success(res)
        if isinstance(res, list):
            ok = np.array([bool(r.success) for r in res])
            beta = np.array([r.beta for r in res])
            gamma = np.array([r.gamma for r in res])
        else:
            ok, beta, gamma = res.success, res.beta, res.gamma
        return ok & chain.within_limits(beta, gamma, tol=0.0)

    rows = []
    for name, mode, count, _ in methods:
        med = float(np.median(times[name]))
        row = dict(n=n, method=name, mode=mode, targets=count, success=float(np.mean(success_of(name))),
                   seconds_median=med, seconds_all=times[name], solves_per_s=count / med,
                   us_per_solve=1e6 * med / count)
        res = results[name]
        if name == "closed form, blind distances":
            row["feasible"] = float(np.mean(res.feasible))
            row["within_limits"] = float(np.mean(res.within_limits))
        if name == "DLS, batched":
            row["dls_iterations_mean"] = float(res.iterations.mean())
            row["dls_iterations_median_converged"] = float(np.median(res.iterations[res.success])) \
                if res.success.any() else None
        rows.append(row)
    ref = {r["mode"]: r["us_per_solve"] for r in rows if r["method"].startswith("DLS")}
    for r in rows:
        r["speed_vs_dls"] = ref[r["mode"]] / r["us_per_solve"]
    return rows


def markdown(rows: list[dict]) -> str:
    out = ["| n | method | targets | success | solves/s | time per solve (us) | speed vs DLS |",
           "|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r['n']} | {r['method']} | {r['targets']:,} | {100 * r['success']:.2f}% | "
                   f"{r['solves_per_s']:,.0f} | {r['us_per_solve']:.2f} | {r['speed_vs_dls']:.1f}x |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", type=int, nargs="+", default=[5, 12], help="numbers of joints (default 5 12)")
    p.add_argument("--targets", type=int, default=100_000, help="random reachable targets (default 100000)")
    p.add_argument("--dls-targets", type=int, default=100_000,
                   help="the first this many targets for the batched DLS (default 100000: all)")
    p.add_argument("--loop-targets", type=int, default=200,
                   help="the first this many targets for the one-target-per-call rows (0: skip; default 200)")
    p.add_argument("--repeats", type=int, default=5, help="timed repeats per method; medians (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random targets (default 0)")
    p.add_argument("--dls-iters", type=int, default=300, help="DLS iteration cap K (default 300)")
    p.add_argument("--dls-damping", type=float, default=0.05, help="DLS damping lambda (default 0.05)")
    p.add_argument("--dls-tol", type=float, default=1e-6, help="DLS position and approach tolerance (1e-6)")
    p.add_argument("--json", type=Path, default=None, help="also write the rows and metadata to this file")
    args = p.parse_args(argv)
    for name in ("targets", "repeats", "dls_iters"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')}: expected a positive integer")
    for name in ("dls_targets", "loop_targets"):
        if getattr(args, name) < 0:
            p.error(f"--{name.replace('_', '-')}: expected a non-negative integer")
    if args.dls_targets == 0:
        p.error("--dls-targets: expected a positive integer (the speed ratios need the DLS)")
    if any(n < 3 for n in args.n):
        p.error("--n: expected integers >= 3")

    load_before = os.getloadavg()
    rows = []
    for n in args.n:
        rows += bench_n(n, args)
    load_after = os.getloadavg()
    command = ".venv/bin/python benchmarks/bench_solve.py " + " ".join(sys.argv[1:] if argv is None else argv)
    print(markdown(rows))
    print()
    print(f"command: {command}")
    print(f"numpy {np.__version__}, Python {platform.python_version()}, {cpu_name()} ({os.cpu_count()} cpus), "
          f"BLAS/OpenMP threads = 1, median of {args.repeats} repeats, target seed {args.seed}, "
          f"load average {load_before[0]:.2f} before / {load_after[0]:.2f} after")
    print(f"DLS: seed configuration = centre of the joint box (straight arm), damping {args.dls_damping}, "
          f"tol {args.dls_tol:g}, at most {args.dls_iters} iterations, max step 0.2 rad, clamped to the box")
    for r in rows:
        if r["method"] == "closed form, blind distances":
            print(f"n = {r['n']}: blind distances: feasible (spheres meet) {100 * r['feasible']:.2f}%, "
                  f"within limits {100 * r['within_limits']:.2f}%")
        if r["method"] == "DLS, batched":
            print(f"n = {r['n']}: DLS iterations mean {r['dls_iterations_mean']:.2f}, median of converged "
                  f"{r['dls_iterations_median_converged']}")
    for n in args.n:
        cf = next(r for r in rows if r["n"] == n and r["method"] == "closed form, witness distances")
        dl = next(r for r in rows if r["n"] == n and r["method"] == "DLS, one target per call") \
            if args.loop_targets else None
        cross = f"; against one DLS call per target {dl['us_per_solve'] / cf['us_per_solve']:,.0f}x" if dl else ""
        print(f"n = {n}: closed form {cf['solves_per_s']:,.0f} solves/s at {100 * cf['success']:.2f}% success, "
              f"{cf['speed_vs_dls']:.1f}x the batched DLS{cross}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        meta = dict(command=command, numpy=np.__version__, python=platform.python_version(),
                    machine=platform.machine(), cpu=cpu_name(), cpus=os.cpu_count(),
                    load_average=[load_before[0], load_after[0]], repeats=args.repeats,
                    seed=args.seed, cf_tol=CF_TOL, dls=dict(iters=args.dls_iters, damping=args.dls_damping,
                                                            tol=args.dls_tol, max_step=0.2, seed="box centre"),
                    time=time.strftime("%Y-%m-%d %H:%M:%S %z"))
        args.json.write_text(json.dumps(dict(meta=meta, rows=rows), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
