"""Where ``gsj_core.ik``'s configurations go: the draws of each target, which fail and why, and how fast
the joint-space iteration closes the pose from a closed-form start (issue 14's batched ``ik`` target).

    .venv/bin/python benchmarks/ik_draws.py [--n 5] [--targets 2000]

On bench_peers' targets (tool poses of random angles uniform in +-24 deg, seed 0), ``ik(roll=True,
seed=0)``'s draw loop is replayed draw by draw from the same public kernels (``ik_coords``' draws,
``kernels.angles_target`` / ``tool_errors``, ``ik_joint.close_pose_in``, ``kernels.solve_target``), and the
replay is checked against ``ik`` itself: the draws and the configurations built of every target must
equal ``IKSolution.attempts`` and ``evaluations`` (a target that reaches the Levenberg-Marquardt fallback
is not replayed and is reported as a mismatch). Prints the configurations built per target, their
split (draws that do not build, draws that build, the iteration's forward kinematics in draws that
converge and in those that do not, the verdicts), the draws by kind (reference curve, stretched arm,
uniform), and |err| after k steps of the iteration from each start, for starts that converge and those
that do not (percentiles of log10 |err|).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import gsj_core  # noqa: E402
from gsj_core.ik import FAST_ROUNDS, JOINT_ITERS, JOINT_TOL, KEEP, ROUND, ik_bounds  # noqa: E402
from gsj_core.ik_coords import build, coords_near, reference_curve, splitmix_uniform  # noqa: E402
from gsj_core.ik_joint import close_pose_in, distances_of_centres, tool_frame  # noqa: E402
from gsj_core.kernels import angles_target, chain_params, place_tip, solve_target, tool_errors  # noqa: E402


def replay(chain, pose, samples=400, tol=1e-9):
    """Each target's draws as ``ik_batch`` makes them: (records, per-target (draws, built), starts)."""
    n, params, bnd = chain.n, chain_params(chain), ik_bounds(chain)
    m = 2 * n - 5
    p, ref, dist = np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty(m)
    beta, gamma, rot = np.empty(n), np.empty(n), np.empty((3, 3))
    goal, buf, a6, vec = np.empty(12), np.empty((12, 2 * n)), np.empty((6, 6)), np.empty((3, 6))
    trial, held, ctr = np.empty((2, n)), np.empty(2 * n, bool), np.zeros(1, np.int64)
    op, ob, og, osec = np.empty((n + 1, 3)), np.empty(n), np.empty(n), np.empty(n - 2, bool)
    records, per, starts = [], [], []
    for b in range(pose.shape[0]):
        t = np.ascontiguousarray(pose[b].reshape(16))
        state = np.array([0], np.uint64)
        for k in range(12):
            splitmix_uniform(state)
            state[0] ^= t.view(np.uint64)[k]
        splitmix_uniform(state)
        place_tip(params, t, ref)                          # O_{n-1}, Eq. (4)
        chord = np.sqrt((ref[n - 1] ** 2).sum())
        tool_frame(t, goal)
        ctr[0] = 0
        a, found = 0, False
        while a < samples and not found and a < ROUND * FAST_ROUNDS:
            inside = 0
            for _ in range(ROUND):
                a += 1
                u, br = np.empty(m), np.empty(n - 2, bool)
                for k in range(n - 2):
                    br[k] = splitmix_uniform(state) < 0.5
                    lo = (bnd[4, k] - bnd[0, k]) / (bnd[1, k] - bnd[0, k]) if a <= samples // 2 else 0.0
                    u[2 * k] = lo + (1.0 - lo) * splitmix_uniform(state)
                    if 2 * k + 1 < m:
                        u[2 * k + 1] = splitmix_uniform(state)
                if a == 4:
                    u[:] = 1.0
                kind = "reference curve" if (a % 2 == 1 or a == 2) else ("stretched" if a == 4 else "uniform")
                if kind == "reference curve":
                    s0, s1 = chord * (0.5 + splitmix_uniform(state)), chord * (0.5 + splitmix_uniform(state))
                    reference_curve(params, t, s0, s1, ref)
                    ok = coords_near(params, bnd, t, ref, u, br, p, dist, ctr)
                else:
                    ok = build(params, bnd, t, u, br, p, dist, ctr)
                if ok:
                    roll = tool_errors(t, rot, *angles_target(params, p, beta, gamma, rot))[0]
                    ok = np.isfinite(roll)
                if not ok:
                    records.append((kind, False, False, 0, False))
                    continue
                starts.append((t.copy(), beta.copy(), gamma.copy()))
                c0 = ctr[0]
                e = close_pose_in(params, goal, False, beta, gamma, p, buf, a6, vec, trial, held, JOINT_ITERS,
                                  JOINT_TOL, ctr)
                steps, conv, good = ctr[0] - c0, e <= JOINT_TOL, False
                if conv:
                    distances_of_centres(p, dist, br)
                    ctr[0] += 1
                    _, _, within, rr, pe, ae = solve_target(params, t, dist, br, op, ob, og, rot, osec)
                    good = within and pe <= 0.1 * tol and ae <= 0.1 * tol and abs(rr) <= 0.1 * tol
                records.append((kind, True, conv, steps, good))
                if good:
                    found = True
                    break
                inside += 1
                if inside >= KEEP:
                    break
        per.append((a, ctr[0]))
    return records, np.array(per), starts


def errors_by_step(chain, starts, steps=9):
    """|err| after k = 0 .. steps-1 steps of close_pose_in from each start."""
    n, params = chain.n, chain_params(chain)
    p, goal, buf, a6, vec = np.empty((n + 1, 3)), np.empty(12), np.empty((12, 2 * n)), np.empty((6, 6)), np.empty((3, 6))
    trial, held, ctr = np.empty((2, n)), np.empty(2 * n, bool), np.zeros(1, np.int64)
    out = np.empty((len(starts), steps))
    for i, (t, b0, g0) in enumerate(starts):
        tool_frame(t, goal)
        for k in range(steps):
            out[i, k] = close_pose_in(params, goal, False, b0.copy(), g0.copy(), p, buf, a6, vec, trial, held, k, 0.0,
                                      ctr)
    return out


def targets(n: int, count: int):
    """bench_peers' targets: the arm (the paper's for n = 5, else uniform) and (count, 4, 4) tool poses of
    random angles uniform in +-24 deg (seed 0)."""
    chain = gsj_core.Chain.paper() if n == 5 else gsj_core.Chain.uniform(n)
    lim = np.deg2rad(24.0)
    beta, gamma = np.random.default_rng(0).uniform(-lim, lim, (2, count, n))
    return chain, gsj_core.forward(chain, beta, gamma)[:, -1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--targets", type=int, default=2000)
    args = ap.parse_args(argv)
    chain, pose = targets(args.n, args.targets)
    sol = gsj_core.ik(chain, pose, seed=0)
    records, per, starts = replay(chain, pose)
    bad = int(np.sum((per[:, 0] != sol.attempts) | (per[:, 1] != sol.evaluations)))
    print(f"n = {args.n}, {args.targets} targets; replay against ik: {bad} targets differ (draws or configurations)")
    ev = sol.evaluations
    print(f"configurations a target: mean {ev.mean():.2f}, median {np.median(ev):.0f}, percentiles 75 / 90 / 99: "
          f"{np.percentile(ev, 75):.0f} / {np.percentile(ev, 90):.0f} / {np.percentile(ev, 99):.0f}; "
          f"draws a target: mean {sol.attempts.mean():.2f}, solved by the first {np.mean(sol.attempts == 1):.1%} "
          f"(holding {ev[sol.attempts == 1].sum() / ev.sum():.1%} of the configurations)")
    fk_conv = sum(r[3] for r in records if r[2])
    fk_fail = sum(r[3] for r in records if r[1] and not r[2])
    split = {"draws that do not build": sum(not r[1] for r in records), "draws that build": sum(r[1] for r in records),
             "iteration, draws that converge": fk_conv, "iteration, draws that do not": fk_fail,
             "verdicts": sum(r[2] for r in records)}
    print("configurations a target, split: " + "; ".join(f"{k} {v / args.targets:.2f}" for k, v in split.items()))
    conv = [int(r[3]) for r in records if r[2]]
    fail = [int(r[3]) for r in records if r[1] and not r[2]]
    print(f"forward kinematics of the iteration a draw: {np.mean(conv):.2f} where it converges "
          f"({Counter(conv).most_common(4)}), {np.mean(fail) if fail else 0:.2f} where not "
          f"({Counter(fail).most_common(4)})")
    for kind in ("reference curve", "stretched", "uniform"):
        rs = [r for r in records if r[0] == kind]
        print(f"  {kind}: {len(rs)} draws, {sum(r[1] for r in rs)} build, {sum(r[2] for r in rs)} converge, "
              f"{sum(r[4] for r in rs)} succeed")
    err = np.log10(errors_by_step(chain, starts) + 1e-300)
    ok = np.array([r[2] for r in records if r[1]])
    print("log10 |err| after k steps, percentiles 10 / 50 / 90: converging starts | the others")
    for k in range(err.shape[1]):
        c, f = np.percentile(err[ok, k], [10, 50, 90]), np.percentile(err[~ok, k], [10, 50, 90]) if (~ok).any() else []
        print(f"  k = {k}: " + " / ".join(f"{v:.1f}" for v in c) + "  |  " + " / ".join(f"{v:.1f}" for v in f))
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
