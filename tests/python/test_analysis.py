"""poise.analysis.ankle_workspace: the sweep and the actuator-space torque limits."""
import numpy as np
import pytest

import poise
from poise.analysis import ankle_workspace as aw


@pytest.fixture(scope="module")
def pa45():
    return poise.robots.pa45_model.generate()


def test_sweep_covers_the_whole_ankle_range_inside_the_actuator_range(pa45):
    s = aw.sweep(pa45, "left", 9, 7)
    summary = s.summary()
    assert summary["ik_solved_fraction"] == 1.0
    assert summary["in_actuator_range_fraction"] == 1.0
    assert summary["fk_roundtrip_err_max_rad"] < 1e-9
    lo, hi = np.degrees(pa45.params.crank_range)
    for key in ("crank_a_range_deg", "crank_b_range_deg"):
        assert lo <= summary[key][0] < summary[key][1] <= hi


def test_torque_polygon_vertices_saturate_both_motors(pa45):
    ankle = poise.ParallelAnkle(pa45.ankle_geometry("left"))
    q = np.radians([25.0, -30.0])
    J = ankle.jacobian(ankle.inverse(q), q)
    tau_max = 60.0
    for vertex in aw.torque_polygon(J, tau_max):
        tau_theta = J.T @ vertex
        assert np.abs(tau_theta) == pytest.approx([tau_max, tau_max])
    t_roll, t_pitch = aw.axis_torque_capacity(J, tau_max)
    # a pure-axis torque at capacity saturates exactly one motor, never exceeds the other
    for tau_q in (np.array([t_roll, 0.0]), np.array([0.0, t_pitch])):
        assert np.abs(J.T @ tau_q).max() == pytest.approx(tau_max)


def test_calibrated_actuator_offset_reproduces_the_seeds_constant_1_68_deg(pa45):
    for side in ("left", "right"):
        off = aw.actuator_offset_along_pitch(pa45, side)
        calibrated = np.degrees(off["calibrated"])
        assert np.degrees(off["datum"]) == pytest.approx(1.69, abs=0.01)
        assert calibrated.min() > 1.55 and calibrated.max() < 1.75
        assert np.ptp(calibrated) < 0.1            # "constant" over the whole pitch range
        # the pitch-dependent (lever-geometry) part alone is small: the offset is a datum effect
        assert np.abs(np.degrees(off["geometric"])).max() < 0.2
