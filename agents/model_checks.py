"""The checks a learned model's metadata must pass, shared by the reach model (:func:`agents.model.check_model`)
and the path model (:func:`agents.pathmodel.check_path_model`): the arm it was trained for and its
observation probe. A leaf: it imports neither of them."""

from __future__ import annotations

import numpy as np

from gsj_core import Chain

from .errors import ModelMismatch

__all__ = ["PROBE_TOL", "check_model_chain", "check_model_probe"]

#: largest difference between a model's stored observation probe and today's (the probe is rounded to 1e-4)
PROBE_TOL = 2e-4


def check_model_chain(meta: dict, chain: Chain, what: str) -> None:
    """Refuse a model whose metadata names another arm than ``chain`` (n, lengths, twists, joint limits,
    link radius); a model without a ``chain`` entry passes.

    Parameters
    ----------
    meta : dict
        The model's metadata (``model.json``).
    chain : gsj_core.Chain
    what : str
        What has ``chain``, for the message ("this problem", "this path").

    Raises
    ------
    ModelMismatch
        Naming what differs.
    """
    where = meta.get("path", "the model")
    mc = meta.get("chain")
    if not mc:
        return
    if int(mc.get("n", -1)) != chain.n:
        raise ModelMismatch(f"{where} was trained for an arm of n = {mc.get('n')} joints, {what} has n = {chain.n}")
    for key in ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi"):
        want = np.asarray(mc.get(key, []), float)
        have = np.asarray(getattr(chain, key), float)
        if want.shape != have.shape or not np.allclose(want, have, rtol=1e-6, atol=1e-9):
            raise ModelMismatch(f"{where} was trained for another arm ({key} {np.round(want, 4).tolist()} "
                                f"vs {np.round(have, 4).tolist()})")
    if abs(float(mc.get("link_radius", chain.link_radius)) - chain.link_radius) > 1e-9:
        raise ModelMismatch(f"{where} was trained for link radius {mc['link_radius']}, the arm has {chain.link_radius}")


def check_model_probe(policy, probe_now, state: str) -> None:
    """Refuse a model whose stored observation probe differs from today's by more than :data:`PROBE_TOL`
    (checked once per loaded model; a model without a probe passes).

    Parameters
    ----------
    policy : agents.model.NumpyPolicy
        Its ``meta`` and ``probe_checked`` are read (the latter set once the probe matched).
    probe_now : callable
        () -> list of float, today's probe (called only when the check runs).
    state : str
        The probe's state, for the message ("the paper's world", "the paper's first path").

    Raises
    ------
    ModelMismatch
    """
    probe = policy.meta.get("obs_probe")
    if probe is None or policy.probe_checked:
        return
    now = probe_now()
    if len(now) != len(probe) or np.max(np.abs(np.asarray(now) - np.asarray(probe))) > PROBE_TOL:
        raise ModelMismatch(f"{policy.meta.get('path', 'the model')} was trained on another observation (its probe "
                            f"state, {state}, is observed differently by this gsj_env): retrain it (docs/training.md)")
    policy.probe_checked = True
