#!/usr/bin/env bash
# Builds poise into .venv (tools/install.sh) with the C++ tests, then runs every
# test: ctest (C++), the protocol decoders fuzzed under ASan + UBSan, the
# documentation build (strict: a broken link or a missing page fails) and
# pytest (Python; installs Debian's chromium first when missing, as root).
set -euo pipefail
cd "$(dirname "$0")/.."
# poise view's web viewer is tested in headless Chromium (tests/python/test_view.py): Debian's package, installed
# here when it is missing and this runs as root; elsewhere that test fails saying how to install it.
if ! command -v chromium >/dev/null && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
POISE_BUILD_TESTS=ON bash tools/install.sh
. .venv/bin/activate
# The docs: reference pages generated from the installed package, then the site
# in strict mode (a few seconds; first, so a broken link fails fast).
python docs/gen_reference.py
# (not --quiet: it hides the warnings that --strict counts, and a broken link would pass)
NO_MKDOCS_2_WARNING=1 mkdocs build --strict -d build/site
ctest --test-dir build/venv --output-on-failure
# A second, small build: only the drivers libraries and the decoder fuzz
# harnesses (tests/fuzz), with -fsanitize=address,undefined; no Pinocchio, so
# it adds 25 s on an idle 2-core machine (≈ 1.5 min when the cores are busy):
# 33 compile steps, then 6 harnesses × ~125k inputs.
cmake -S . -B build/sanitize -G Ninja -DPOISE_SANITIZE_DRIVERS=ON -DPOISE_FUZZ_RUNS=100000
cmake --build build/sanitize
ctest --test-dir build/sanitize --output-on-failure
cd tests/python && python -m pytest -q -p no:cacheprovider .
