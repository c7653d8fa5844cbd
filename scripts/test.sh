#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh) and run the whole test suite, lint included (test/test_lint.py runs
# ruff check and ruff format --check). Extra arguments go to pytest, e.g. -m "core and not slow".
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
python -m pytest -q -p no:cacheprovider "$@" test/
