#!/usr/bin/env bash
# The main job on a fresh clone: sets up .venv (scripts/setup.sh) and runs `gsj demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/gsj demo "$@"
