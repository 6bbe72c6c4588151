"""What an arm is, in numbers and as text: n, reach, the joint table and the Eq. (11) bounds of the free
distances (the output of ``gsj arm --arm FILE``)."""

from __future__ import annotations

import numpy as np

from .chain import Chain
from .distances import distance_bounds

__all__ = ["arm_summary", "format_arm_summary", "arm_label", "arm_record", "arm_title"]


def arm_summary(chain: Chain) -> dict:
    """The arm's numbers as plain Python values (JSON-serialisable).

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    dict
        ``n``, ``dof`` (2n), ``n_distances`` (2n - 5), ``n_sections`` (n - 2), ``reach`` (sum of the link
        lengths), ``link_radius``, per joint ``lengths``, ``twists_deg``, ``beta_limits_deg`` and
        ``gamma_limits_deg`` (``[lo, hi]`` pairs), ``max_bend_deg`` (the largest bend the box allows,
        ``cos theta = cos beta cos gamma``), and ``bounds``: distance name -> ``[lower, upper]`` of Eq. (11)
        in the paper's order (``gsj_core.distance_bounds``).
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    bounds = distance_bounds(chain)
    deg = np.rad2deg
    return {
        "n": chain.n,
        "dof": 2 * chain.n,
        "n_distances": chain.n_distances,
        "n_sections": chain.n_sections,
        "reach": chain.reach,
        "link_radius": chain.link_radius,
        "lengths": chain.lengths.tolist(),
        "twists_deg": deg(chain.twists).tolist(),
        "beta_limits_deg": np.stack([deg(chain.beta_lo), deg(chain.beta_hi)], axis=1).tolist(),
        "gamma_limits_deg": np.stack([deg(chain.gamma_lo), deg(chain.gamma_hi)], axis=1).tolist(),
        "max_bend_deg": deg(chain.max_bend).tolist(),
        "bounds": {k: [float(a), float(b)] for k, a, b in zip(bounds.names, bounds.lower, bounds.upper)},
    }


def _g(x: float) -> str:
    return f"{x:.6g}"


def _span(values, unit: str = "") -> str:
    """One value when all are equal, else ``lo-hi`` (4 significant digits)."""
    lo, hi = float(np.min(values)), float(np.max(values))
    return f"{lo:.4g}{unit}" if lo == hi else f"{lo:.4g}-{hi:.4g}{unit}"


def arm_label(chain: Chain) -> str:
    """A one-line description of an arm, for table titles and messages.

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    str
        ``"n = 8, links 1, twist 9 deg, limits 25 deg, radius 0.2"``: one value per quantity when every
        joint has it, else its range ``lo-hi`` over the joints; the limits are the largest magnitude of
        ``beta_lo``, ``beta_hi``, ``gamma_lo``, ``gamma_hi`` of each joint (a symmetric box is one number).
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    lim = np.rad2deg(np.max(np.abs(np.stack([chain.beta_lo, chain.beta_hi, chain.gamma_lo, chain.gamma_hi])),
                            axis=0))
    return (f"n = {chain.n}, links {_span(chain.lengths)}, twist {_span(np.rad2deg(chain.twists), ' deg')}, "
            f"limits {_span(lim, ' deg')}, radius {chain.link_radius:.4g}")


def _pair(p) -> str:
    return f"[{_g(p[0])}, {_g(p[1])}]"


def format_arm_summary(chain: Chain, source: str | None = None) -> str:
    """The text ``gsj arm --arm FILE`` prints: a header, one row per joint, the Eq. (11) bounds.

    Parameters
    ----------
    chain : Chain
    source : str, optional
        Where the arm came from (the file name), shown in the first line.

    Returns
    -------
    str
        Lines ending in a newline; numbers to 6 significant digits.
    """
    s = arm_summary(chain)
    head = f"arm {source}" if source else "arm"
    lines = [f"{head}: n = {s['n']} universal joints ({s['dof']} DOF), {s['n_distances']} free distances, "
             f"{s['n_sections']} sections",
             f"reach {_g(s['reach'])} (sum of the link lengths), link radius {_g(s['link_radius'])}",
             "",
             f"{'joint':>5}  {'length':>9}  {'twist':>12}  {'beta limits':>18}  {'gamma limits':>18}  "
             f"{'max bend':>12}",
             ]
    for i in range(s["n"]):
        lines.append(f"{i + 1:>5}  {_g(s['lengths'][i]):>9}  {_g(s['twists_deg'][i]) + ' deg':>12}  "
                     f"{_pair(s['beta_limits_deg'][i]) + ' deg':>18}  {_pair(s['gamma_limits_deg'][i]) + ' deg':>18}  "
                     f"{_g(s['max_bend_deg'][i]) + ' deg':>12}")
    lines += ["", "Eq. (11) bounds of the free distances, in the paper's order (l_O lower bounds from section 3 on:",
              "minima over the joint box, found numerically):"]
    width = max(len(k) for k in s["bounds"])
    for name, (lo, hi) in s["bounds"].items():
        lines.append(f"  {name:<{width}}  {_g(lo):>8} .. {_g(hi)}")
    return "\n".join(lines) + "\n"


def arm_record(chain: Chain, arm_file: str | None = None) -> dict:
    """The arm as the evaluation records and ``gsj solve --json`` hold it.

    Parameters
    ----------
    chain : Chain
    arm_file : str, optional
        The arm file it came from.

    Returns
    -------
    dict
        ``n``, ``label`` (:func:`arm_label`), ``file`` (None: not from a file) and ``spec``
        (``Chain.to_dict()``: ``Chain.from_dict`` rebuilds the arm exactly).
    """
    return {"n": int(chain.n), "label": arm_label(chain), "file": arm_file, "spec": chain.to_dict()}


def arm_title(record: dict) -> str:
    """An :func:`arm_record` as a table title's words: its label, then its file, or "the paper's arm" for
    the paper's arm given without a file.

    Parameters
    ----------
    record : dict
        From :func:`arm_record`.

    Returns
    -------
    str
    """
    if record["file"]:
        return f"{record['label']} ({record['file']})"
    paper = Chain.from_dict(record["spec"]).same_as(Chain.paper())
    return record["label"] + (" (the paper's arm)" if paper else "")
