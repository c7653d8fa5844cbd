#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh), lint (ruff) and run the whole test suite. Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
ruff check .
ruff format --check .
python -m pytest -q -p no:cacheprovider "$@" test/
