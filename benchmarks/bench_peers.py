"""gsj_core.ik and gsj_core.solve against the numerical IK libraries, on the same targets, one core.

    .venv/bin/python benchmarks/bench_peers.py [--n 5 12] [--targets 1000 200] [--ikpy-targets 50] [--json out/peers.json]

Targets: the tool poses of random joint angles uniform in +-24 deg (inside the +-25 deg box), seed
``--seed``, so each is reachable within the limits. The arm is written as a URDF (benchmarks/urdf_arm.py)
and each peer's forward kinematics is checked against ``gsj_core.forward`` before anything is timed.

Rows (one target per call unless "batched"; the per-call rows are interleaved target by target, so a
drift of the machine's speed hits them alike):

* ``gsj_core.ik`` (6-D, roll closed) and ``gsj_core.ik roll=False`` (5-D), the library's own choice
  of distances and branches;
* ``gsj_core.solve`` given the witness distances and branches of the sampled configuration (5-D);
* Robotics Toolbox ``ETS.ik_LM`` (C++; tol 5e-15 on E = e^T e / 2 as in issue 14, default restarts, joint limits on);
* Pinocchio CLIK: the loop of its documentation (log6 error in the tool frame, damped pseudo-inverse,
  step 1, clamped to the box, from the neutral configuration; up to 200 iterations, |err| <= 1e-10);
* ikpy ``inverse_kinematics_frame`` (orientation "all"; on the first ``--ikpy-targets`` only: slow).

The batched rows give solves/s by the wall clock and by the process's CPU time (``time.process_time``,
which a shared machine's other jobs disturb least). Success is checked here, not taken from the solver: the angles' forward kinematics (gsj_core.forward),
within the box (1e-9 slack); 6-D: position and rotation matrix to 1e-9; 5-D: position and approach
to 1e-9; a third column gives 6-D to 1e-6 (the peers' own tolerances stop short of 1e-9). The peers that are not installed are listed and skipped (``pip install -e ".[peers]"``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):   # one core
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402

from gsj_core import Chain, distances_from_joints, forward, ik, solve  # noqa: E402
from urdf_arm import joint_order, urdf_text  # noqa: E402

TOL = 1e-9
LIM = np.deg2rad(24.0)


def targets(chain: Chain, count: int, seed: int):
    rng = np.random.default_rng(seed)
    beta, gamma = rng.uniform(-LIM, LIM, (2, count, chain.n))
    F = forward(chain, beta, gamma)
    d, br = distances_from_joints(chain, F[..., :3, 3])
    return F[:, -1], d, br


def to_q(beta, gamma):
    """gsj (beta, gamma) -> the URDF's joint vector b1, g1, b2, g2, ..."""
    return np.stack([beta, gamma], axis=-1).reshape(beta.shape[:-1] + (-1,))


def from_q(q):
    q = np.asarray(q, float).reshape(-1, 2)
    return q[:, 0], q[:, 1]


def verdict(chain: Chain, T, beta, gamma):
    """(6-D success, 5-D success, 6-D success to 1e-6) of angles for the target T, by gsj_core.forward."""
    beta, gamma = np.asarray(beta, float), np.asarray(gamma, float)
    if not (np.all(np.isfinite(beta)) and np.all(np.isfinite(gamma))) or not chain.within_limits(beta, gamma):
        return False, False, False
    F = forward(chain, beta, gamma)[-1]
    pos = np.linalg.norm(F[:3, 3] - T[:3, 3])
    five = pos <= TOL and np.linalg.norm(F[:3, 2] - T[:3, 2]) <= TOL
    rot = np.abs(F[:3, :3] - T[:3, :3]).max()
    return bool(pos <= TOL and rot <= TOL), bool(five), bool(pos <= 1e-6 and rot <= 1e-6)


# ----------------------------------------------------------------------------------------------- peers
def peer_rtb(chain: Chain, path: str):
    import warnings

    import roboticstoolbox as rtb

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        robot = rtb.Robot.URDF(path)
    ets = robot.ets()
    order = [str(j.name) for j in robot.links if j.isjoint]
    if len(order) != 2 * chain.n:
        raise RuntimeError(f"RTB read {len(order)} joints")

    def fk(q):
        return np.asarray(ets.fkine(q).A)

    def solve_one(T):
        sol = ets.ik_LM(T, tol=5e-15)
        return from_q(sol.q)

    return "Robotics Toolbox ETS.ik_LM", fk, solve_one


def peer_pinocchio(chain: Chain, path: str):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    fid = model.getFrameId("tool", pin.FrameType.BODY)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    if model.nq != 2 * chain.n:
        raise RuntimeError(f"pinocchio read nq = {model.nq}")

    def fk(q):
        pin.framesForwardKinematics(model, data, np.asarray(q, float))
        return data.oMf[fid].homogeneous.copy()

    def solve_one(T):
        target = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
        q = pin.neutral(model)
        for _ in range(200):
            pin.framesForwardKinematics(model, data, q)
            iMd = data.oMf[fid].actInv(target)
            err = pin.log(iMd).vector
            if np.linalg.norm(err) <= 1e-10:
                break
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            J = -pin.Jlog6(iMd.inverse()) @ J
            v = -J.T @ np.linalg.solve(J @ J.T + 1e-12 * np.eye(6), err)
            q = np.clip(pin.integrate(model, q, v), lo, hi)
        return from_q(q)

    return "Pinocchio CLIK", fk, solve_one


def peer_ikpy(chain: Chain, path: str):
    import warnings

    from ikpy.chain import Chain as IkpyChain

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ch = IkpyChain.from_urdf_file(path, base_elements=["base"])
    active = [k for k, link in enumerate(ch.links) if link.joint_type == "revolute"]
    ch.active_links_mask = np.array([k in active for k in range(len(ch.links))])
    if len(active) != 2 * chain.n:
        raise RuntimeError(f"ikpy read {len(active)} revolute joints")

    def full(q):
        x = np.zeros(len(ch.links))
        x[active] = q
        return x

    def fk(q):
        return np.asarray(ch.forward_kinematics(full(q)))

    def solve_one(T):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x = ch.inverse_kinematics_frame(T, orientation_mode="all")
        return from_q(np.asarray(x)[active])

    return "ikpy inverse_kinematics_frame", fk, solve_one


PEERS = {"rtb": (peer_rtb, "roboticstoolbox"), "pinocchio": (peer_pinocchio, "pinocchio"),
         "ikpy": (peer_ikpy, "ikpy")}


def load_peers(chain: Chain, path: str, wanted):
    found, missing = {}, []
    rng = np.random.default_rng(99)
    for key in wanted:
        make, module = PEERS[key]
        try:
            __import__(module)
        except ImportError:
            missing.append(f"{key} (no module {module})")
            continue
        name, fk, solve_one = make(chain, path)
        worst = 0.0
        for _ in range(20):                  # the URDF read by the peer against gsj_core.forward
            b, g = rng.uniform(-LIM, LIM, (2, chain.n))
            worst = max(worst, float(np.abs(fk(to_q(b, g)) - forward(chain, b, g)[-1]).max()))
        if worst > 1e-12:
            raise SystemExit(f"{name}: its forward kinematics of the URDF differs from gsj_core.forward by {worst:.3g}")
        found[key] = (name, solve_one, worst)
    return found, missing


# ----------------------------------------------------------------------------------------------- timing
def first_call_cost() -> dict:
    """Import and first ik call in fresh processes: numba cache loaded (warm) and compiled (cold)."""
    code = ("import time; t0 = time.perf_counter(); import gsj_core, gsj_core.paper, numpy as np; t1 = time.perf_counter(); "
            "c = gsj_core.Chain.paper(); s = gsj_core.solve(c, gsj_core.paper.tip_pose(), gsj_core.paper.DISTANCES, "
            "[True] * 3); t2 = time.perf_counter(); gsj_core.ik(c, gsj_core.paper.tip_pose(), seed=0); "
            "t3 = time.perf_counter(); print(t1 - t0, t2 - t1, t3 - t2)")
    out = {}
    with tempfile.TemporaryDirectory() as cold:
        for label, env in (("cold (compile)", {"NUMBA_CACHE_DIR": cold}), ("warm (cache load)", {"NUMBA_CACHE_DIR": cold})):
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                 env={**os.environ, **env}, cwd=str(ROOT))
            imp, first_solve, first_ik = (float(v) for v in res.stdout.split())
            out[label] = {"import_s": imp, "first_solve_s": first_solve, "first_ik_s": first_ik}
    return out


def run(n: int, count: int, ikpy_count: int, seed: int, wanted) -> dict:
    chain = Chain.paper() if n == 5 else Chain.uniform(n)
    T, d, br = targets(chain, count, seed)
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        fh.write(urdf_text(chain))
        path = fh.name
    peers, missing = load_peers(chain, path, wanted)
    ik(chain, T[:2], seed=0)                                        # compiled / cache loaded
    ik(chain, T[:2], seed=0, roll=False)
    solve(chain, T[:2], d[:2], br[:2])
    rows = {}

    def add(key, name, objective, times, six, five, loose, count_):
        rows[key] = {"method": name, "objective": objective, "targets": count_,
                     "success_6d": float(np.mean(six)), "success_5d": float(np.mean(five)),
                     "success_6d_1e-6": float(np.mean(loose)),
                     "median_us": float(np.median(times) * 1e6), "mean_us": float(np.mean(times) * 1e6)}

    per = {"ik": [], "ik5": [], "solve": [], **{k: [] for k in peers}}
    res = {k: [] for k in per}
    for k in range(count):
        t = T[k]
        t0 = time.perf_counter(); s = ik(chain, t, seed=0); t1 = time.perf_counter()
        per["ik"].append(t1 - t0); res["ik"].append(verdict(chain, t, s.beta, s.gamma) + (bool(s.success),))
        t0 = time.perf_counter(); s = ik(chain, t, seed=0, roll=False); t1 = time.perf_counter()
        per["ik5"].append(t1 - t0); res["ik5"].append(verdict(chain, t, s.beta, s.gamma) + (bool(s.success),))
        t0 = time.perf_counter(); s = solve(chain, t, d[k], br[k]); t1 = time.perf_counter()
        per["solve"].append(t1 - t0); res["solve"].append(verdict(chain, t, s.beta, s.gamma) + (bool(s.within_limits),))
        for key, (name, solve_one, _) in peers.items():
            if key == "ikpy" and k >= ikpy_count:
                continue
            t0 = time.perf_counter(); b, g = solve_one(t); t1 = time.perf_counter()
            per[key].append(t1 - t0); res[key].append(verdict(chain, t, b, g))
    for key, name, obj in (("ik", "gsj_core.ik", "6-D"), ("ik5", "gsj_core.ik roll=False", "5-D"),
                           ("solve", "gsj_core.solve, witness distances", "5-D")):
        r = np.array(res[key])
        add(key, name, obj, per[key], r[:, 0], r[:, 1], r[:, 2], count)
        rows[key]["reported_success"] = float(r[:, 3].mean())
    for key, (name, _, worst) in peers.items():
        r = np.array(res[key])
        add(key, name, "6-D", per[key], r[:, 0], r[:, 1], r[:, 2], len(r))
        rows[key]["urdf_check"] = worst
    # batched rows: one call for all targets, median of 3
    for key, name, fn in (("ik_batch", "gsj_core.ik, all targets in one call", lambda: ik(chain, T, seed=0)),
                          ("ik5_batch", "gsj_core.ik roll=False, one call", lambda: ik(chain, T, seed=0, roll=False)),
                          ("solve_batch", "gsj_core.solve, one call", lambda: solve(chain, T, d, br))):
        times, cpu, out = [], [], None
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            out = fn()
            times.append(time.perf_counter() - t0); cpu.append(time.process_time() - c0)
        if key == "solve_batch":
            big = 100 * count                            # the per-call overhead out of the way
            Tb, db, bb = np.repeat(T, 100, 0), np.repeat(d, 100, 0), np.repeat(br, 100, 0)
            tb, cb = [], []
            for _ in range(3):
                t0, c0 = time.perf_counter(), time.process_time()
                solve(chain, Tb, db, bb)
                tb.append(time.perf_counter() - t0); cb.append(time.process_time() - c0)
            rows["solve_batch_big"] = {"method": f"gsj_core.solve, {big:,} targets in one call", "objective": "5-D",
                                       "targets": big, "per_second": big / float(np.median(tb)),
                                       "per_second_cpu": big / float(np.median(cb)),
                                       "mean_us": float(np.median(tb)) / big * 1e6}
        succ = out.success if hasattr(out, "success") else out.within_limits
        rows[key] = {"method": name, "objective": "6-D" if key == "ik_batch" else "5-D", "targets": count,
                     "success_reported": float(np.mean(succ)), "per_second": count / float(np.median(times)),
                     "per_second_cpu": count / float(np.median(cpu)),
                     "mean_us": float(np.median(times)) / count * 1e6}
    os.unlink(path)
    return {"n": n, "rows": rows, "peers_found": [peers[k][0] for k in peers], "peers_missing": missing}


def table(result: dict) -> str:
    lines = [f"n = {result['n']}: peers found: {', '.join(result['peers_found']) or 'none'}; "
             f"missing: {', '.join(result['peers_missing']) or 'none'}",
             "| method | objective | targets | success 6-D | success 5-D | 6-D to 1e-6 | median us / target | mean us / target |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for row in result["rows"].values():
        if "per_second" in row:
            continue
        lines.append(f"| {row['method']} | {row['objective']} | {row['targets']} | {100 * row['success_6d']:.1f}% | "
                     f"{100 * row['success_5d']:.1f}% | {100 * row['success_6d_1e-6']:.1f}% | {row['median_us']:.1f} | "
                     f"{row['mean_us']:.1f} |")
    lines += ["", "| batched | objective | targets | success (reported) | solves / s | solves / s (CPU time) | "
              "mean us / target |", "|---|---|---:|---:|---:|---:|---:|"]
    for row in result["rows"].values():
        if "per_second" not in row:
            continue
        succ = f"{100 * row['success_reported']:.1f}%" if "success_reported" in row else "-"
        lines.append(f"| {row['method']} | {row['objective']} | {row['targets']} | {succ} | {row['per_second']:,.0f} | "
                     f"{row['per_second_cpu']:,.0f} | {row['mean_us']:.2f} |")
    r = result["rows"]
    if "rtb" in r:
        lines.append("")
        lines.append(f"ratios to RTB's median (same run): ik {r['ik']['median_us'] / r['rtb']['median_us']:.2f}x, "
                     f"solve {r['solve']['median_us'] / r['rtb']['median_us']:.2f}x")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[5, 12])
    ap.add_argument("--targets", type=int, nargs="+", default=[1000, 200],
                    help="targets per arm, one value per --n (the last repeats)")
    ap.add_argument("--ikpy-targets", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--peers", nargs="*", default=list(PEERS), choices=list(PEERS))
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    print(f"load average before: {os.getloadavg()}")
    out = {"first_call": first_call_cost(), "results": []}
    for label, v in out["first_call"].items():
        print(f"first call, {label}: import {v['import_s']:.2f} s, first solve {v['first_solve_s']:.2f} s, "
              f"first ik {v['first_ik_s']:.2f} s")
    for k, n in enumerate(args.n):
        count = args.targets[min(k, len(args.targets) - 1)]
        res = run(n, count, args.ikpy_targets, args.seed, args.peers)
        out["results"].append(res)
        print()
        print(table(res))
    print(f"\nload average after: {os.getloadavg()}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
