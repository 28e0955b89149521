"""pytest setup shared by the Python tests."""
import os

# Headless rendering (the demo's snapshots); must be set before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")
