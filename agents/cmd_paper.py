"""``gsj paper``: reproduce Section 4 of Lou et al. 2021 (Figures 8-13) and check the paper's claims.

Writes into ``--out DIR``:

* ``fig08_distances.png``  Figure 8: the distance combinations that pass Eq. (10)-(16) and the joint box
* ``fig09_lv4_sweep.png``  Figure 9: l_v4 swept, configurations (3D, radial profile) and joint angles
* ``fig10_path_x.png``, ``fig11_path_y.png``, ``fig12_path_z.png``  Figures 10-12: straight-line paths
* ``fig13_circle.png``     Figure 13: the circle path
* ``summary.json``         every measured number (see gsj_paper.reproduction.reproduce) and the claims
* ``claims.md``            the table of the paper's claims beside the measured values
* ``data.npz``             the arrays behind the pictures

The computations and drawings are in :mod:`gsj_paper`; this module parses and checks the arguments,
calls :func:`gsj_paper.reproduce` and :func:`gsj_paper.write_outputs`, and prints what it found.
"""

from __future__ import annotations

import os
import time

import numpy as np

import gsj_paper
from gsj_paper import DEFAULT_STEP, PAPER_STEP
from gsj_paper.outputs import write_summary

from .errors import UserError

#: the coarsest --step accepted
MAX_STEP = 0.05


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "paper", help="reproduce the paper's Section 4 (Figures 8-13) and check its claims",
        description="Recompute Section 4 of Lou et al. (2021) for the paper's arm, pose and distances: Figure 8 "
                    "(distance combinations satisfying Eq. 10-16 in the narrow space), Figure 9 (l_v4 sweep), "
                    "Figures 10-12 (x, y, z paths), Figure 13 (circle path); writes PNGs, summary.json, "
                    "claims.md and data.npz.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--step", type=float, default=None, metavar="S",
                   help=f"grid step of the Figure 8 distances (default {DEFAULT_STEP:g}, coarse)")
    g.add_argument("--paper-step", action="store_true",
                   help=f"use the paper's step {PAPER_STEP:g} for Figure 8 (about 2e9 candidates: tens of minutes)")
    p.add_argument("--path-step", type=float, default=0.001, metavar="S",
                   help="spacing of the straight-line paths (default 0.001)")
    p.add_argument("--max-travel", type=float, default=1.0, metavar="L",
                   help="how far the straight-line paths are followed each way (default 1.0)")
    p.add_argument("--circle-step", type=float, default=0.1, metavar="DEG",
                   help="spacing of the circle path in degrees (default 0.1)")
    p.add_argument("--dpi", type=int, default=90, help="resolution of the PNGs (default 90)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def _check_args(args):
    step = PAPER_STEP if args.paper_step else (DEFAULT_STEP if args.step is None else args.step)
    for name, value, hi in (("--step", step, MAX_STEP), ("--path-step", args.path_step, 0.1),
                            ("--max-travel", args.max_travel, 5.0), ("--circle-step", args.circle_step, 10.0)):
        if not np.isfinite(value) or value <= 0 or value > hi:
            raise UserError(f"{name}: expected a number in (0, {hi:g}], got {value:g}")
    if step < 1e-4:
        raise UserError(f"--step: {step:g} is finer than 1e-4; the candidates grow like step^-5 "
                        "(0.001 is already about 2e9)")
    if args.path_step > args.max_travel:
        raise UserError(f"--path-step: {args.path_step:g} is larger than --max-travel {args.max_travel:g}")
    if not 30 <= args.dpi <= 400:
        raise UserError(f"--dpi: expected 30..400, got {args.dpi}")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UserError(f"--out: {args.out} exists and is not a directory")
    return step


def run(args) -> int:
    step = _check_args(args)
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise UserError(f"--out: cannot create {args.out}: {exc.strerror}") from None
    t0 = time.perf_counter()
    rep = gsj_paper.reproduce(step=step, path_step=args.path_step, max_travel=args.max_travel,
                              circle_step_deg=args.circle_step, progress=not args.no_progress)
    rows = gsj_paper.claims(rep.summary)
    t_compute = time.perf_counter() - t0
    t1 = time.perf_counter()
    written = gsj_paper.write_outputs(rep, rows, args.out, args.dpi)
    rep.summary["timings_s"]["plots_and_files"] = time.perf_counter() - t1
    rep.summary["timings_s"]["total"] = time.perf_counter() - t0
    rep.summary["timings_s"]["compute"] = t_compute
    write_summary(rep.summary, rows, os.path.join(args.out, "summary.json"))
    f8 = rep.fig8
    print(f"Figure 8 (step {f8.step:g}): {f8.n_combinations} distance tuples ({f8.n_solutions} with branches) pass "
          f"Eq. (10)-(16) and the joint box; {f8.evaluated} candidates evaluated of "
          f"{f8.full_grid * f8.branches} grid points x branches, {f8.seconds:.1f} s ({f8.cpu_seconds:.1f} s CPU)")
    for nm in ("x", "y", "z", "circle"):
        b = rep.summary["paths"][nm]["best"]
        unit = " deg" if nm == "circle" else ""
        print(f"{nm:>6} path: within limits {b['+']['within_limits']:.3f}{unit} (+), "
              f"{b['-']['within_limits']:.3f}{unit} (-)")
    wrong = sum(r["verdict"] == "wrong" for r in rows)
    print(f"{len(rows)} claims checked, {wrong} wrong as printed (claims.md); wrote {len(written)} files to "
          f"{args.out} in {time.perf_counter() - t0:.1f} s")
    return 0
