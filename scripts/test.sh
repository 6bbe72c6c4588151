#!/usr/bin/env bash
# The test suite on a fresh clone: sets up .venv (scripts/setup.sh) and runs pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m pytest "$@"
