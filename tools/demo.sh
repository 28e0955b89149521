#!/usr/bin/env bash
# Builds poise into .venv (tools/install.sh) and runs the main demo: builds the
# pa45 robot, sweeps its parallel-ankle workspace, cross-checks the kinematics
# against the simulated linkage and writes plots + summary to demo_out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
. .venv/bin/activate
poise demo --out demo_out "$@"
