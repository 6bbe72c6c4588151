"""The files of ``gsj paper``: every figure drawn (matplotlib, Agg), ``summary.json`` (strict JSON),
``claims.md`` and ``data.npz`` written into one directory (:func:`write_outputs`, :data:`OUTPUTS`), each atomically
(:mod:`gsj_core.atomic`)."""

from __future__ import annotations

import json
import os

import numpy as np

from gsj_core.atomic import atomic_path, write_text_atomic

from . import fig08, fig09, fig10_13
from .claims import claims_markdown
from .reproduction import Reproduction
from .space import Cylinder

__all__ = ["OUTPUTS", "PATH_FIGURES", "write_outputs", "write_summary"]

#: files written by :func:`write_outputs`, in order
OUTPUTS = ("fig08_distances.png", "fig09_lv4_sweep.png", "fig10_path_x.png", "fig11_path_y.png",
           "fig12_path_z.png", "fig13_circle.png", "summary.json", "claims.md", "data.npz")
#: (path name, file, the paper's figure number) of Figures 10-13
PATH_FIGURES = (("x", "fig10_path_x.png", 10), ("y", "fig11_path_y.png", 11), ("z", "fig12_path_z.png", 12),
                ("circle", "fig13_circle.png", 13))


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def _clean(o):
    """NaN/inf -> None so that the file is strict JSON."""
    if isinstance(o, float):
        return o if np.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def write_summary(summary: dict, rows: list[dict], path: str) -> None:
    """``summary`` with the claims under ``'claims'`` as strict JSON (NaN and inf written as null).

    Parameters
    ----------
    summary : dict
        ``Reproduction.summary``.
    rows : list of dict
        :func:`gsj_paper.claims.claims` of it.
    path : str
        The file written.
    """
    doc = dict(summary)
    doc["claims"] = rows
    doc = _clean(json.loads(json.dumps(doc, default=_json_default)))
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1, allow_nan=False)


def _arrays(rep: Reproduction) -> dict:
    """The arrays behind the pictures (the contents of data.npz)."""
    arrays = {"fig8_sample": rep.fig8.sample, "fig9_values": rep.fig9.values, "fig9_beta": rep.fig9.beta,
              "fig9_gamma": rep.fig9.gamma, "fig9_joints": rep.fig9.joints,
              "fig9_within_limits": rep.fig9.within_limits, "branches": rep.fig9.branches}
    for d, (nm, h) in enumerate(zip(rep.fig8.names, rep.fig8.histograms)):
        arrays[f"fig8_grid_{nm}"] = rep.fig8.grids[d]
        arrays[f"fig8_hist_{nm}"] = h
    for nm, p in rep.paths.items():
        for sg, legs in p.legs.items():
            leg = legs[p.shown]
            key = f"path_{nm}_{'plus' if sg == '+' else 'minus'}"
            arrays[key + "_s"], arrays[key + "_beta"], arrays[key + "_gamma"] = leg.s, leg.beta, leg.gamma
            arrays[key + "_joints"], arrays[key + "_within"] = leg.joints, leg.ok_limits
    return arrays


def write_outputs(rep: Reproduction, rows: list[dict], out: str, dpi: int) -> list[str]:
    """Draw every figure and write every file of :data:`OUTPUTS` into ``out``.

    Parameters
    ----------
    rep : Reproduction
        From :func:`gsj_paper.reproduction.reproduce`.
    rows : list of dict
        :func:`gsj_paper.claims.claims` of ``rep.summary``.
    out : str
        An existing directory.
    dpi : int
        The resolution of the PNGs.

    Returns
    -------
    list of str
        The paths written, in :data:`OUTPUTS` order.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paths = []

    def save(fig, name):
        path = os.path.join(out, name)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi)
        plt.close(fig)
        paths.append(path)

    space = Cylinder.paper()
    arm = rep.summary["arm"]
    save(fig08.draw(rep.fig8, rep.fig8_printed, rep.summary), "fig08_distances.png")
    save(fig09.draw(rep.fig9, space, rep.summary), "fig09_lv4_sweep.png")
    for nm, fname, fig_no in PATH_FIGURES:
        save(fig10_13.draw(rep.paths[nm], space, fig_no, arm["limit_deg"], arm["delta"]), fname)
    write_summary(rep.summary, rows, os.path.join(out, "summary.json"))
    paths.append(os.path.join(out, "summary.json"))
    write_text_atomic(os.path.join(out, "claims.md"), claims_markdown(rows))
    paths.append(os.path.join(out, "claims.md"))
    with atomic_path(os.path.join(out, "data.npz")) as tmp:
        np.savez_compressed(tmp, **_arrays(rep))
    paths.append(os.path.join(out, "data.npz"))
    return paths
