"""The JSON metadata stored beside a trained model (``model.zip`` -> ``model.json``).

Kept apart from :mod:`agents.train` so that the policy planners read it without importing
stable-baselines3 or torch.
"""

from __future__ import annotations

import json
import os

from .errors import UserError

__all__ = ["metadata_path", "read_metadata"]


def metadata_path(model_path: str) -> str:
    """The metadata beside an SB3 zip.

    Parameters
    ----------
    model_path : str
        ``model.zip``.

    Returns
    -------
    str
        ``model.json``.
    """
    root, ext = os.path.splitext(model_path)
    return (root if ext == ".zip" else model_path) + ".json"


def read_metadata(model_path: str) -> dict | None:
    """The metadata beside a model file.

    Parameters
    ----------
    model_path : str

    Returns
    -------
    dict or None
        None when there is none (e.g. a zoo-trained zip).

    Raises
    ------
    UserError
        For an unreadable file or one that is not a JSON object.
    """
    path = metadata_path(model_path)
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as fh:
            meta = json.load(fh)
    except (OSError, ValueError) as exc:          # JSONDecodeError and UnicodeDecodeError are ValueErrors
        raise UserError(f"model metadata {path}: unreadable ({exc})") from None
    if not isinstance(meta, dict):
        raise UserError(f"model metadata {path}: expected a JSON object")
    return meta
