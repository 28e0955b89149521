#!/usr/bin/env bash
# Builds poise into .venv (tools/install.sh) with the C++ tests, then runs every
# test: ctest (C++) and pytest (Python).
set -euo pipefail
cd "$(dirname "$0")/.."
POISE_BUILD_TESTS=ON bash tools/install.sh
. .venv/bin/activate
ctest --test-dir build/venv --output-on-failure
cd tests/python && python -m pytest -q -p no:cacheprovider .
