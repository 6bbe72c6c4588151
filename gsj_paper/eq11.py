"""Eq. (11): the lower bounds of the distances, from the joint limits beside the printed ones
(:func:`eq11_check`, :data:`PAPER_EQ11_LOWER`)."""

from __future__ import annotations

import numpy as np

from gsj_core import Chain, distance_bounds, joint_centres

__all__ = ["PAPER_EQ11_LOWER", "eq11_check"]

#: the lower bounds of Eq. (11) as printed in Section 4 (l_v4, l_O3, l_v3, l_O2, l_v2)
PAPER_EQ11_LOWER = (0.6282, 2.6431, 0.6282, 1.9086, 0.6282)


def eq11_check(chain: Chain, samples: int = 200_000, seed: int = 0) -> dict:
    """Eq. (11)'s lower bounds computed from the joint limits (``gsj_core.distance_bounds``) beside the
    printed ones, with an independent check: the smallest |O_{i+2} - O_i| and |O_i| seen over joint
    vectors drawn from the box (and its corners), which can only be >= the true minimum.

    Parameters
    ----------
    chain : gsj_core.Chain
        The arm (the printed bounds are given for n = 5 only).
    samples : int, optional
        Joint vectors drawn uniformly from the box; ``samples // 10`` corners are added.
    seed : int, optional
        Seed of the draw.

    Returns
    -------
    dict
        names, computed_lower, upper, printed_lower (None entries when n != 5), sampled_min, samples,
        max_bend_deg.
    """
    b = distance_bounds(chain)
    rng = np.random.default_rng(seed)
    lo = np.concatenate([chain.beta_lo, chain.gamma_lo])
    hi = np.concatenate([chain.beta_hi, chain.gamma_hi])
    x = lo + (hi - lo) * rng.random((samples, 2 * chain.n))
    corners = np.where(rng.random((samples // 10, 2 * chain.n)) < 0.5, lo, hi)   # the box's corners matter
    x = np.concatenate([x, corners])
    j = joint_centres(chain, x[:, : chain.n], x[:, chain.n:])
    sampled = []
    for i in range(chain.n - 2, 0, -1):
        sampled.append(float(np.linalg.norm(j[:, i + 2] - j[:, i], axis=-1).min()))
        if i > 1:
            sampled.append(float(np.linalg.norm(j[:, i], axis=-1).min()))
    printed = list(PAPER_EQ11_LOWER) if chain.n == 5 else [None] * chain.n_distances
    return {"names": list(b.names), "computed_lower": b.lower.tolist(), "upper": b.upper.tolist(),
            "printed_lower": printed, "sampled_min": sampled, "samples": int(len(x)),
            "max_bend_deg": float(np.degrees(chain.max_bend.max()))}
