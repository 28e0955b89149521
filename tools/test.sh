#!/usr/bin/env bash
# Builds poise into .venv (tools/install.sh) with the C++ tests, then runs every
# test: ctest (C++), the protocol decoders fuzzed under ASan + UBSan, the
# documentation build (strict: a broken link or a missing page fails) and
# pytest (Python; installs Debian's chromium and xvfb first when missing, as root).
set -euo pipefail
cd "$(dirname "$0")/.."
# poise view is tested as it is seen (tests/python/test_view.py): its web viewer in headless Chromium, MuJoCo's
# viewer on an Xvfb screen. Both are Debian packages, installed here when missing and this runs as root;
# elsewhere those tests fail saying how to install them.
missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v Xvfb >/dev/null || missing+=(xvfb)
if [ ${#missing[@]} -gt 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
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
