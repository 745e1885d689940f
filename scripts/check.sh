#!/usr/bin/env bash
# The test command's checks after set-up: lint, format, types, then the test suite (last, so its summary closes the output).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/python -m mypy sb3_rsm envs
.venv/bin/python -m pytest -q -n 2
