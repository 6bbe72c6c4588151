import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
# --import-mode=importlib does not put tests/ on sys.path; the flat test_cli_* modules still import
# their helpers (_cli_helpers, test_cli_solve) by top-level name until they move under tests/agents.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
