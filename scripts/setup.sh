#!/usr/bin/env bash
# Create .venv (once) and install gsj with its pinned dependencies (constraints.txt), with the dev and
# ray extras (the tests run the Ray paths on a local Ray).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
stamp=.venv/.gsj-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ] || [ constraints.txt -nt "$stamp" ]; then
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -c constraints.txt -e ".[dev,ray,peers]"
  touch "$stamp"
fi
