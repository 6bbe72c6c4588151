"""The paper's claims beside the values measured here, read from a :func:`gsj_paper.reproduction.reproduce`
summary: :func:`claims` (rows {'claim', 'paper', 'measured', 'verdict'}) and :func:`claims_markdown`.

Verdicts: 'holds', 'wrong', 'partly', 'unstated'. Each group of rows (Eq. 11, Section 4.1, Eq. 16,
Figure 8, Figure 9, Eq. 8, the paths) is one function below; :func:`claims` lists them in order.
"""

from __future__ import annotations

__all__ = ["VERDICTS", "claims", "claims_markdown"]

#: the verdicts a claim can get
VERDICTS = ("holds", "wrong", "partly", "unstated")


def _fmt(v, nd=4):
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


def _row(claim: str, paper: str, measured: str, verdict: str) -> dict:
    return {"claim": claim, "paper": paper, "measured": measured, "verdict": verdict}


def _within_rows(summary: dict) -> tuple[list, list]:
    rows_p = summary["section_4_1"]["projected_pose"]
    return [r for r in rows_p if r["within_limits"]], [r for r in rows_p if not r["within_limits"]]


def _eq11(summary: dict) -> list:
    e11 = summary["eq11"]
    rows = []
    for k, nm in enumerate(e11["names"]):
        pr, cm, sm = e11["printed_lower"][k], e11["computed_lower"][k], e11["sampled_min"][k]
        ok = pr is not None and abs(pr - cm) < 5e-4
        rows.append(_row(f"Eq. (11) lower bound of {nm}", _fmt(pr),
                         f"{cm:.4f} (joint limits; smallest of {e11['samples']} samples {sm:.4f})",
                         "holds" if ok else "wrong"))
    return rows


def _section41(summary: dict) -> list:
    s41 = summary["section_4_1"]
    pos = max(r["position_error"] for r in s41["printed_pose"])
    app = max(r["approach_error"] for r in s41["printed_pose"])
    rolls = s41["roll_error_deg_within"]
    inside, outside = _within_rows(summary)
    n_rows = len(s41["projected_pose"])
    return [
        _row("Section 4.1: the distances solve the given pose (position, approach)", "solved",
             f"position error {pos:.1e}, approach error {app:.1e} against the printed a5 "
             f"(|a5| = {summary['pose']['printed_a5_norm']:.7f})", "holds"),
        _row("Section 4.1: the given pose (n5, s5 as well) is reached", "implied",
             f"roll about a5 off by {min(rolls):.1f} to {max(rolls):.1f} deg on the {len(rolls)} within-limit "
             "branches: only 5 of 6 DOF are met", "wrong"),
        _row(f"Section 4.1: the pose lies in a narrow space bounded by a cylinder of radius "
             f"{summary['space']['radius']:g}",
             "placement not given", "axis placed from O_0 through p5, extended 0.5 both ways "
             "(gsj_core.paper.narrow_space); every clearance below depends on that choice", "unstated"),
        _row(f"Section 4.1 / Discussion: the joint angles are within +/-{summary['arm']['limit_deg']:g} deg", "all",
             f"{len(inside)} of {n_rows} branch combinations (largest angle "
             f"{min(r['max_angle_deg'] for r in inside):.1f}-{max(r['max_angle_deg'] for r in inside):.1f} deg); "
             + ", ".join(f"{r['branch']}: {r['max_angle_deg']:.1f} deg" for r in outside), "partly"),
    ]


def _eq16(summary: dict) -> list:
    e16 = summary["eq16"]
    f8p = summary["figure8_printed_eq16"]
    cyl = e16["thinnest_cylinder_per_branch"]
    inside, _ = _within_rows(summary)
    inside_r = [cyl[r["branch"]]["radius"] for r in inside]
    return [_row(
        f"Eq. (16): a link is collision-free if d_min > 2 delta (= {e16['printed_threshold']:g})", "d_min > 2 delta",
        f"the paper's own distances give d_min {e16['min_clearance_within']:.3f}-"
        f"{e16['max_clearance_within']:.3f} (> delta, < 2 delta) in this cylinder; link 5, fixed by the pose, "
        f"{e16['last_link_clearance']:.3f}; with 2 delta Figure 8 is empty ({f8p['n_combinations']} "
        f"combinations). Thinnest cylinder around one configuration: radius {min(inside_r):.3f}-"
        f"{max(inside_r):.3f} ({e16['radius']:g} minus that: {e16['radius'] - max(inside_r):.3f}-"
        f"{e16['radius'] - min(inside_r):.3f}); around all {len(inside)}: "
        f"{e16['thinnest_cylinder_all_within']['radius']:.3f}; around the Figure 9 sweep of one branch: "
        + ", ".join(f"{v:.3f}" for v in e16["thinnest_cylinder_figure9"].values()) +
        f" (so no placement of a {e16['radius']:g} cylinder gives them d_min > 2 delta). d_min > delta is the "
        "envelope test",
        "wrong")]


def _figure8(summary: dict) -> list:
    f8 = summary["figure8"]
    e11 = summary["eq11"]
    rng = ", ".join(f"{nm} {lo:.3f}-{hi:.3f}" for nm, lo, hi in zip(f8["names"], f8["lower"], f8["upper"])
                    if lo is not None)
    return [_row("Figure 8: the admissible ranges shrink a lot and lie close to the upper bounds",
                 "close to upper bounds",
                 f"step {f8['step']:g}: {f8['n_combinations']} distance tuples "
                 f"({f8['n_solutions']} with branches) of {f8['full_grid']}; ranges {rng} (Eq. 11 from joint "
                 f"limits: l_v >= {e11['computed_lower'][0]:.4f}): a large shrink only against the printed "
                 f"{_fmt(e11['printed_lower'][0])}", "partly")]


def _lO3(summary: dict) -> list:
    s41_lo = summary["section_4_1"]["lO3_interval_at_lv4"]
    return [_row(f"Section 4.1: l_O3 = {summary['distances'][1]} is a valid value", "valid",
                 f"valid, but only {summary['distances'][1] - s41_lo[0]:.5f} above the smallest l_O3 "
                 f"({s41_lo[0]:.5f}) for which section 3's spheres meet at l_v4 = {summary['distances'][0]}",
                 "holds")]


def _figure9(summary: dict) -> list:
    f9 = summary["figure9"]
    v0, v1 = f9["values"][0], f9["values"][1]
    free = [f"{nm}: l_v4 {r[0]:.4f}-{r[1]:.4f}" for nm, r in f9["collision_free_range"].items()
            if nm in f9["whole_sweep_within_limits"] and r is not None]
    unsolv = ", ".join(f"{v:.4f}" for v in f9["unsolvable_values"])
    edge = f"; l_v4 = {unsolv} has no solution at all (section 3 misses beyond {f9['solvability_edges'][0]:.5f})" \
        if f9["unsolvable_values"] else ""
    allp = f9["paper_sign_choices"]["+" * len(next(iter(f9["paper_sign_choices"])))]
    rolls = [f9["roll_deg_range"][nm] for nm in f9["whole_sweep_within_limits"]]
    return [
        _row(f"Figure 9 / Discussion: along l_v4 = {v0:.4f}..{v1:.4f} all joint angles are within limits", "all",
             f"{len(f9['whole_sweep_within_limits'])} of {summary['section_4_1']['branches']} branch combinations ("
             + ", ".join(f9["whole_sweep_within_limits"]) + ")" + edge + "; collision-free (d_min > delta) only "
             "for " + "; ".join(free), "partly"),
        _row("Figure 9, if drawn with a fixed sign of Eq. (9) (all '+'): continuous and within limits",
             "continuous (\"changes in law\"), within limits",
             f"within the limits at {allp['within_limits']} of {f9['solvable_values']} solvable values, "
             f"but it is not one configuration: it switches {len(allp['jumps'])} times ("
             + ", ".join(f"between l_v4 {a:.4f} and {b:.4f}, joints move {d:.2f}" for a, b, d in allp["jumps"])
             + ") where the Eq. (8) denominator changes sign", "partly"),
        _row("Discussion: the end-effector poses of the Figure 9 configurations remain unchanged", "unchanged",
             f"position and approach met to {f9['tip_error']:.1e} (forward kinematics), but the "
             "roll about a5 moves: " + "; ".join(f"{nm} {lo:+.1f} to {hi:+.1f} deg" for nm, (lo, hi)
                                                in zip(f9["whole_sweep_within_limits"], rolls)), "partly"),
        _row("Figure 9: link 5 does not move", "unchanged",
             f"O_4, O_5 move by at most {f9['last_link_motion']:.1e}", "holds"),
    ]


def _eq8(summary: dict) -> list:
    crossing_rows = [c for v in summary["eq8_crossings"].values() for c in v if c["within_limits"]]
    if not crossing_rows:
        return []
    c = min(crossing_rows, key=lambda c: abs(c["s"]))
    where = next(nm for nm, v in summary["eq8_crossings"].items() if c in v)
    return [_row(
        "Eq. (10): D = p_{i+2,x} p_{i+1,y} - p_{i+2,y} p_{i+1,x} = 0 means links i+1, i+2 parallel",
        "links parallel",
        f"D = 0 wherever O_0, O_{{i+1}}, O_{{i+2}} share a vertical plane: on the {where} path "
        f"(start {c['start']}, section {c['section']}) at s = {c['s']:+.4f} within limits with a "
        f"{c['bend_deg']:.1f} deg bend; Eq. (8) as printed is "
        + ("undefined there" if not c["paper_formula_defined"] else f"off by {c['paper_formula_error']:.1e} there") +
        f" ({sum(len(v) for v in summary['eq8_crossings'].values())} sign changes on the followed paths; "
        f"on the path samples it is off by up to {summary['eq8_paths']['paper_formula_max_error']:.1e}, "
        f"gsj_core.solve by {summary['eq8_paths']['solve_max_error']:.1e})", "wrong")]


def _paths(summary: dict) -> list:
    rows = []
    for nm in ("x", "y", "z", "circle"):
        p = summary["paths"][nm]
        unit = " deg" if p["unit"] == "deg" else ""
        b = p["best"]
        others = [iv for iv in p["solvable_intervals"] if not iv[0] <= 0 <= iv[1]]
        extra = ("; also solvable, not connected to the start: " + ", ".join(f"{a:+.3f}..{b_:+.3f}{unit}"
                                                                           for a, b_ in others)) if others else ""
        rows.append(_row(f"Figure {dict(x=10, y=11, z=12, circle=13)[nm]}: the {nm} path is solved with "
                         f"the distances held", "solved (extent not stated)",
                         f"within limits for {b['+']['within_limits']:.3f}{unit} in + "
                         f"(solvable {b['+']['solvable']:.3f}), {b['-']['within_limits']:.3f}{unit} in - "
                         f"(solvable {b['-']['solvable']:.3f})" + extra, "unstated"))
    swaps = sum(leg["paper_label_swaps"] for p in summary["paths"].values() for legs in p["legs"].values()
                for leg in legs.values())
    rows.append(_row("Section 4.2: the solution changes continuously along the paths", "continuous",
                     f"holds when the configuration is followed by continuity; the Eq. (9) sign of a "
                     f"followed configuration changes {swaps} times over all paths and start branches (where D "
                     f"changes sign), so a fixed +/- choice jumps", "partly"))
    return rows


#: the groups of claims, in the order of the table
_GROUPS = (_eq11, _section41, _eq16, _figure8, _lO3, _figure9, _eq8, _paths)


def claims(summary: dict) -> list[dict]:
    """The paper's claims beside the values measured here.

    Parameters
    ----------
    summary : dict
        A :func:`gsj_paper.reproduction.reproduce` summary (``Reproduction.summary``).

    Returns
    -------
    list of dict
        Rows {'claim', 'paper', 'measured', 'verdict'}, the verdict one of :data:`VERDICTS`.
    """
    return [row for group in _GROUPS for row in group(summary)]


def claims_markdown(rows: list[dict]) -> str:
    """The claims as a markdown table.

    Parameters
    ----------
    rows : list of dict
        From :func:`claims`.

    Returns
    -------
    str
        The table, one line per claim, ending in a newline.
    """
    out = ["| claim | paper | measured here | verdict |", "|---|---|---|---|"]
    cell = lambda v: str(v).replace("|", "\\|")                                     # noqa: E731
    for r in rows:
        out.append(f"| {cell(r['claim'])} | {cell(r['paper'])} | {cell(r['measured'])} | {cell(r['verdict'])} |")
    return "\n".join(out) + "\n"
