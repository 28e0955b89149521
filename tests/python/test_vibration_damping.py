"""The ankles' vibration damping (VibrationDampingConfig) on a position-servo robot with the kinematic
controller: it halves the pelvis's sway rate in single support, leaves the standing posture where it was, and
is refused where it cannot act."""
import numpy as np
import pytest

from poise._core import closed_loop_log_arrays
from poise.cli import main
from poise.sim.stand import run_stand
from poise.sim.walk import run_walk

GAINS = (0.245, 0.579)  # poise sim flexible-mode's suggestion for pa45-position (ζ' = 1)


def test_it_halves_the_single_support_sway_rate_while_walking():
    off = run_walk(0.3, 6.0, robot="pa45-position", embedded_motion=True).summary
    on = run_walk(0.3, 6.0, robot="pa45-position", embedded_motion=True, vibration_damping=GAINS).summary
    assert not off["fell"] and not on["fell"]
    r_off, r_on = off["single_support_base_rate_rms_deg_s"], on["single_support_base_rate_rms_deg_s"]
    assert r_on[1] < 0.5 * r_off[1] and r_on[0] < 0.75 * r_off[0]
    assert abs(on["speed_mps"] - off["speed_mps"]) < 0.03


def test_it_leaves_the_standing_posture_where_it_was(tmp_path):
    # a rate is zero at rest: the settled joints are the same with and without it, but for the estimator's
    # gyro-bias error times the gain (measured 0.3 mrad at 3 s, 0.2 at 8 s). Both with the torso law's K_i
    # the damping sets (0), so that only the damping differs.
    same_law = tmp_path / "ki.yaml"
    same_law.write_text("torso_attitude:\n  ki: 0.0\n")
    off = run_stand(3.0, robot="pa45-position", sensor_noise=False, embedded_motion=True, config=same_law)
    on = run_stand(3.0, robot="pa45-position", sensor_noise=False, embedded_motion=True, vibration_damping=GAINS,
                   config=same_law)
    q_off, q_on = (np.asarray(closed_loop_log_arrays(r.log)["qpos_frames"])[7:, -1] for r in (off, on))
    assert np.abs(q_on - q_off).max() < 5e-4  # [rad] every joint (and the ankles' closing rods) at the end


def test_it_is_refused_without_the_kinematic_controller_or_out_of_range(capsys):
    with pytest.raises(ValueError, match="vibration_damping.enabled.*embedded_motion.enabled"):
        run_stand(0.1, robot="pa45-position", vibration_damping=GAINS)
    with pytest.raises(ValueError, match="vibration_damping.gain_pitch"):
        run_stand(0.1, robot="pa45-position", embedded_motion=True, vibration_damping=(0.2, 3.0))
    assert main(["sim", "stand", "--robot", "pa45-position", "--embedded-motion", "--vibration-damping", "0.2",
                 "--duration", "0.1", "--out", "/tmp/unused"]) == 2
    assert "expected ROLL,PITCH" in capsys.readouterr().err
