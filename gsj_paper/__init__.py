"""Section 4 of Lou et al., Appl. Sci. 2021, 11, 1277, recomputed: the data and drawings of Figures 8-13
and the paper's claims beside the measured values (``gsj paper``; docs/paper.md).

The arm is ``Chain.paper()`` (n = 5, l_i = 1, alpha_i = 9 deg, +/-25 deg box, envelope delta = 0.2),
the target the Section 4.1 pose (``gsj_core.paper.tip_pose``) and the narrow space the cylinder of
radius 0.55 of ``gsj_core.paper.narrow_space`` (the paper does not say where its cylinder is).
Depends on gsj_core only (matplotlib is imported by the ``draw`` functions, tqdm by the progress bar).

Module map
----------
One module per part of Section 4; a figure's drawing (``draw``) sits beside its computation, and the
machinery a figure needs sits in a module of its own next to it.

=================  =============================================================================
``common``         the grid steps, argument checks, branch combinations and their names
``space``          Eq. (12)-(16), the link/boundary test: ``Cylinder``, ``point_clearance``,
                   ``axis_clearance`` (exact), ``axis_clearance_sampled`` (Eq. 15 as printed),
                   ``link_axis_clearances``
``narrowing``      Figure 7's determination, section by section (Eq. 10, 7, 12-16, joint box)
``fig08``          Figure 8: ``figure8``, ``Fig8Result``, ``draw``
``section41``      Section 4.1, one pose, every branch: ``section41_check``, ``Section41Result``
``eq11``           Eq. (11)'s lower bounds beside the printed ones: ``eq11_check``
``fig09``          Figure 9, the l_v4 sweep: ``figure9``, ``Fig9Result``, ``draw``
``paths``          following a path by continuity: ``track_branch``, ``follow_path``, ``PathLeg``,
                   ``PathResult``
``fig10_13``       Figures 10-13: ``straight_path``, ``circle_path``, ``draw``
``eq8``            Eq. (8)-(9) as printed: ``eq8_denominator``, ``paper_labels``,
                   ``paper_formula_error``, ``denominator_crossings``
``enclosing``      Eq. (16) without the placement: ``enclosing_cylinder``,
                   ``smallest_enclosing_circle``
``drawing``        drawing pieces shared by Figures 9-13
``reproduction``   everything at once, JSON-ready: ``reproduce``, ``Reproduction``
``claims``         the table of claims: ``claims``, ``claims_markdown``
``outputs``        the files of ``gsj paper``: ``write_outputs``, ``OUTPUTS``
=================  =============================================================================

Imports run one way (A <- B: B imports A): common <- space <- narrowing <- fig08; common <- eq8 <-
section41, fig09, paths <- fig10_13; drawing <- fig09, fig10_13; all of them <- reproduction <- outputs;
claims reads a summary dict only.

Branch combinations are ordered as ``itertools.product([True, False], repeat=n-2)`` (sections
i = n-2 .. 1, True = the positive side of the plane (O_0, O_{i+1}, O_{i+2}), gsj_core's convention)
and written as strings such as ``"+-+"``.
"""

from __future__ import annotations

from .claims import VERDICTS, claims, claims_markdown
from .common import DEFAULT_STEP, PAPER_STEP, branch_code, branch_combinations, branch_name
from .enclosing import enclosing_cylinder, smallest_enclosing_circle
from .eq8 import denominator_crossings, eq8_denominator, paper_formula_error, paper_labels
from .eq11 import PAPER_EQ11_LOWER, eq11_check
from .fig08 import Fig8Result, figure8
from .fig09 import FIG9_LAST, Fig9Result, figure9
from .fig10_13 import circle_path, straight_path
from .narrowing import distance_grid
from .outputs import OUTPUTS, write_outputs
from .paths import PathLeg, PathResult, follow_path, track_branch
from .reproduction import Reproduction, reproduce
from .section41 import Section41Result, section41_check
from .space import Cylinder, axis_clearance, axis_clearance_sampled, link_axis_clearances, point_clearance

__all__ = [
    "Cylinder", "point_clearance", "axis_clearance", "axis_clearance_sampled", "link_axis_clearances",
    "branch_combinations", "branch_name", "branch_code", "distance_grid", "Fig8Result", "figure8",
    "Section41Result", "section41_check", "Fig9Result", "figure9", "track_branch", "PathLeg", "PathResult",
    "follow_path", "straight_path", "circle_path", "eq8_denominator", "paper_labels", "paper_formula_error",
    "denominator_crossings", "enclosing_cylinder", "smallest_enclosing_circle", "eq11_check", "Reproduction",
    "reproduce", "claims", "claims_markdown", "VERDICTS", "OUTPUTS", "write_outputs", "PAPER_EQ11_LOWER",
    "PAPER_STEP", "DEFAULT_STEP", "FIG9_LAST",
]
