"""What every part of the reproduction shares: the Section 4.1 grid step, argument checks, the branch
combinations and their names, the progress bar.

Branch combinations are ordered as ``itertools.product([True, False], repeat=n-2)`` (sections
i = n-2 .. 1, True = the positive side of the plane (O_0, O_{i+1}, O_{i+2}), gsj_core's convention of
Eq. 9) and written as strings such as ``"+-+"``.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np

from gsj_core import Chain

if TYPE_CHECKING:
    from tqdm.auto import tqdm

__all__ = ["PAPER_STEP", "DEFAULT_STEP", "positive", "progress_bar", "branch_combinations", "branch_name",
           "branch_code"]

#: the grid step of Section 4.1 (Delta l = Delta u = 0.001, Eq. 14-15)
PAPER_STEP = 0.001
#: the coarse step of the Figure 8 grid used by default
DEFAULT_STEP = 0.005


def positive(name: str, value) -> float:
    """``value`` as a positive finite float, or a ValueError naming ``name``.

    Parameters
    ----------
    name : str
        The argument's name, as the caller spells it (used in the error message).
    value : object
        Anything ``float()`` accepts.

    Returns
    -------
    float
        ``float(value)``, finite and > 0.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a positive number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: expected a positive finite number, got {value!r}")
    return v


def progress_bar(progress: bool, **kw) -> "tqdm":
    """A tqdm progress bar (disabled unless ``progress``), not left on screen when closed.

    Parameters
    ----------
    progress : bool
        Show the bar.
    **kw
        Passed to ``tqdm`` (``total``, ``desc``, ``unit``, ...).

    Returns
    -------
    tqdm.tqdm
        The bar; call ``update`` and ``close`` on it.
    """
    from tqdm.auto import tqdm
    return tqdm(disable=not progress, leave=False, dynamic_ncols=True, **kw)


def branch_combinations(chain: Chain) -> np.ndarray:
    """All 2^(n-2) branch combinations of Eq. (9), sections i = n-2 .. 1, True first.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm (n joints).

    Returns
    -------
    (K, n-2) bool array
        K = 2^(n-2) rows in ``itertools.product([True, False], repeat=n-2)`` order.
    """
    return np.array(list(itertools.product([True, False], repeat=chain.n_sections)), dtype=bool)


def branch_name(bits) -> str:
    """The name of one branch combination: '+' for True, '-' for False, sections i = n-2 .. 1.

    Parameters
    ----------
    bits : (n-2,) array_like of bool
        One row of :func:`branch_combinations`.

    Returns
    -------
    str
        For example ``'+-+'``.
    """
    return "".join("+" if b else "-" for b in np.asarray(bits, bool).ravel())


def branch_code(bits: np.ndarray) -> np.ndarray:
    """The index of each branch combination in :func:`branch_combinations` order (all True = 0).

    Parameters
    ----------
    bits : (..., k) bool array
        Branch combinations, sections i = n-2 .. 1.

    Returns
    -------
    (...) int64 array
        Their row numbers in :func:`branch_combinations`.
    """
    k = bits.shape[-1]
    weights = 1 << np.arange(k - 1, -1, -1)
    return ((~bits).astype(np.int64) * weights).sum(axis=-1)
