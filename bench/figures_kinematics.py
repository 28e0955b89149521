"""Kinematics figures: the parallel ankle, both feet, one 1 kHz tick.

ankle.both — for the left and the right ankle: closed-form IK q → θ, Newton FK
θ → q warm-started from the previous tick, and the Jacobian J_a, over a smooth
random walk of in-range ankle angles. Timed in C++ (poise._bench), since
a ~1 µs cost cannot be measured through Python calls. Target: ≤ 2 µs median.
"""
from __future__ import annotations

import numpy as np

import timing

SAMPLES, BATCH, SEED = 5000, 100, 0


def _test_geometry(core):
    """The geometry of tests/cpp/kinematics/parallel_ankle_test.cpp (fallback)."""
    def chain(A, c):
        A, c = np.array(A, float), np.array(c, float)
        e1 = np.array([-1.0, 0.0, 0.0])
        return core.AnkleChain(axis_point_shank=A, axis_dir_shank=[0.0, 1.0, 0.0], crank_zero_dir_shank=e1,
                               crank_radius=0.05, rod_length=float(np.linalg.norm(A + 0.05 * e1 - c)),
                               ball_point_foot=c)
    return core.AnkleGeometry(chain_a=chain((0.0, 0.035, 0.30), (-0.05, 0.035, 0.0)),
                              chain_b=chain((0.02, -0.035, 0.25), (-0.05, -0.035, 0.0)))


def _ankles():
    import poise._core as core
    try:
        from poise.robots import pa45
    except ImportError:
        pa45 = None
    robot = pa45() if pa45 is not None else None
    if robot is not None and hasattr(robot, "ankle_geometry"):
        return (core.ParallelAnkle(robot.ankle_geometry("left")),
                core.ParallelAnkle(robot.ankle_geometry("right")), "pa45")
    g = _test_geometry(core)
    return core.ParallelAnkle(g), core.ParallelAnkle(g), "test geometry"


def ankle_both() -> dict:
    import poise._core as core
    import poise._bench
    left, right, source = _ankles()
    samples = poise._bench.time_ankle_both(left, right, SAMPLES, BATCH, SEED)
    out = timing.summarize_us(samples)
    out.update({"geometry": source, "batch": BATCH, "target_median_us": 2.0})
    return out


FIGURES = {"ankle.both": ankle_both}
