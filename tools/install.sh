#!/usr/bin/env bash
# Creates .venv (if missing), installs the build and test requirements from
# PyPI, and builds + installs poise from this checkout into it. The CMake build
# tree is kept in build/venv so the C++ tests can be run with ctest afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -r requirements-dev.txt
# No build isolation: build against the very pin/proxsuite the package runs with.
python -m pip install -q --no-build-isolation \
  --config-settings=build-dir=build/venv \
  --config-settings=cmake.define.POISE_BUILD_TESTS="${POISE_BUILD_TESTS:-OFF}" .
