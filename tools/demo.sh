#!/usr/bin/env bash
# Builds poise into .venv (tools/install.sh) and runs the main demos:
#  1. builds the pa45 robot, sweeps its parallel-ankle workspace, cross-checks
#     the kinematics against the simulated linkage → demo_out/
#  2. the C++ controller standing the closed-chain pa45 in MuJoCo, pushed
#     forward then sideways → demo_out/stand/ (summary.json, log.parquet,
#     qpos_frames.parquet, stand.png, wrench.png, stand.mp4)
#  3. pa45 walking at 0.48 m/s (the Parallel Ankle Kinematics and Momentum Coordination paper's speed) for 20 s, pushed forward
#     (4 N·s) at 10 s → demo_out/walk/ (summary.json, log.parquet,
#     qpos_frames.parquet, walk.png, torques.png, walk.mp4)
# Extra arguments go to `poise demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install.sh
. .venv/bin/activate
poise demo --out demo_out "$@"
# 6 N·s forward at t = 2 s, 4 N·s to the right at t = 4 s (the robot recovers
# without stepping; `poise bench push` gives the limits). --video needs a
# headless GL backend (EGL, or OSMesa); without one the run still writes
# everything else and says so.
video=--video
if ! MUJOCO_GL=${MUJOCO_GL:-egl} python -c "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)" 2>/dev/null \
   && ! MUJOCO_GL=osmesa python -c "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)" 2>/dev/null; then
  echo "demo: no headless GL backend (EGL / OSMesa): skipping the mp4" >&2
  video=
fi
poise sim stand --duration 6 --push 60,0,2,0.1 --push 0,-40,4,0.1 $video --out demo_out/stand
poise sim walk --speed 0.48 --duration 20 --push 40,0,10,0.1 $video --out demo_out/walk
echo "demo: wrote demo_out/ (ankle workspace), demo_out/stand/ (pushed standing run) and demo_out/walk/ (pushed walk at 0.48 m/s)"
