"""Shared test set-up: a headless matplotlib and, under CI, derandomized hypothesis (same examples every run)."""

import os

from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
