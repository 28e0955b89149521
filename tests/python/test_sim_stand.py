"""`poise sim stand`: the C++ controller standing the closed-chain pa45 on its own estimator."""
import json

import numpy as np
import pytest

from poise import _core, cli
from poise.robots import pa45
from poise.sim import read_log, read_log_metadata, stand
from poise.sim.log import STAGES


def test_stand_cli_writes_the_contracted_summary(tmp_path):
    assert cli.main(["sim", "stand", "--duration", "1.5", "--push", "40,0,0.5,0.1", "--out", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("fell", "duration_s", "realtime_factor", "tick_us", "qp_failures", "estimator_velocity_rmse_mps",
                "estimator_orientation_rmse_deg", "com_drift_mm"):
        assert key in s, key
    assert s["fell"] is False
    assert s["duration_s"] == pytest.approx(1.5)
    assert s["qp_failures"] == 0
    assert s["estimator_velocity_rmse_mps"] < 0.03
    assert s["estimator_orientation_rmse_deg"] < 0.5
    assert s["com_drift_mm"] < 5.0
    assert set(s["tick_us"]) == {"median", "p99"}
    # a 4 N·s push leaves the capture point well inside the feet, the energy bounded
    assert s["min_capture_point_margin_m"] > 0.02
    assert s["max_energy_J"] < 0 and s["fall_predicted_by_energy"] is False
    for png in ("stand.png", "wrench.png", "push.png"):
        assert (tmp_path / png).stat().st_size > 10_000, png
    # the push's verdicts: neither indicator predicts a fall from a 4 N·s push
    assert not s["pushes"][0]["energy_predicts_fall"] and not s["pushes"][0]["capture_point_predicts_fall"]
    assert not (tmp_path / "log.csv").exists()
    check_parquet_log(tmp_path, s, 1500)


def check_parquet_log(out, s, ticks):
    """Every column, one row per tick, values consistent with summary.json."""
    log = read_log(out / "log.parquet")
    names = pa45().actuated_joints()
    expected = {"t_s", "tick", "orientation_error_rad", "capture_point_margin_m", "energy_J", "tick_us",
                "qp_iterations", "qp_failures", "wbc_limit_violation", "wbc_status", "controller_status", "contact_left",
                "contact_right"}
    for prefix, unit in (("base_pos_true", "m"), ("base_pos_est", "m"), ("base_vel_true", "mps"),
                         ("base_vel_est", "mps"), ("com_true", "m"), ("com_est", "m"), ("com_ref", "m"),
                         ("com_vel_true", "mps"), ("com_vel_est", "mps"), ("com_vel_ref", "mps"), ("zmp", "m"),
                         ("push", "N")):
        expected |= {f"{prefix}_{a}_{unit}" for a in "xyz"}
    expected |= {f"base_quat_{w}_{c}" for w in ("true", "est") for c in "wxyz"}
    expected |= {f"{src}_{side}_{c}" for src in ("wbc", "ft") for side in ("left", "right")
                 for c in ("fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm")}
    expected |= {"capture_point_x_m", "capture_point_y_m"} | {f"cmd_{n}_Nm" for n in names}
    expected |= {f"l_dot_ref_{a}_Nm" for a in "xyz"} | {f"tau_{p}_{a}_Nm" for p in ("ankle", "hip") for a in "xy"}
    expected |= {"hip_strategy", "push_recovery_level"} | {f"stage_{k}_us" for k in STAGES}
    expected |= {"foot_tilt_edge", "foot_tilt_left_rad", "foot_tilt_right_rad"}
    expected |= {"recovery_step_active", "recovery_step_phase", "recovery_step_swing_side", "recovery_steps"}
    expected |= {f"recovery_step_{q}_{a}_m" for q in ("target", "virtual_zmp") for a in "xy"}
    expected |= {f"torso_err_{a}_rad" for a in "xyz"} | {f"torso_rate_ref_{a}_radps" for a in "xyz"}
    expected |= {f"tau_{n.replace('_crank_a', '_roll').replace('_crank_b', '_pitch')}_Nm" for n in names}
    assert set(log) == expected, set(log) ^ expected
    assert all(v.shape == (ticks,) for v in log.values())
    meta = read_log_metadata(out / "log.parquet")
    assert set(meta["columns"]) == expected and meta["columns"]["ft_left_fz_N"]["unit"] == "N"
    assert meta["summary"]["fell"] == s["fell"]
    # recomputed from the log = the summary
    dv = np.column_stack([log[f"base_vel_est_{a}_mps"] - log[f"base_vel_true_{a}_mps"] for a in "xyz"])
    assert np.sqrt(np.mean(np.sum(dv**2, axis=1))) == pytest.approx(s["estimator_velocity_rmse_mps"], rel=1e-9)
    assert np.degrees(np.sqrt(np.mean(log["orientation_error_rad"] ** 2))) == pytest.approx(
        s["estimator_orientation_rmse_deg"], rel=1e-9)
    assert log["capture_point_margin_m"].min() == pytest.approx(s["min_capture_point_margin_m"], rel=1e-12)
    assert log["energy_J"].max() == pytest.approx(s["max_energy_J"], rel=1e-12)
    assert log["qp_failures"][-1] == s["qp_failures"]
    assert np.median(log["tick_us"]) == pytest.approx(s["tick_us"]["median"], rel=0.01)
    # the stages add up to the tick (the remainder: clock reads and the torque loop)
    stages = sum(log[f"stage_{k}_us"] for k in ("estimator", "dynamics", "momentum", "wbc", "indicators"))
    assert np.all(stages <= log["tick_us"] + 1e-9) and np.median(log["tick_us"] - stages) < 5.0
    wbc_parts = sum(log[f"stage_wbc_{k}_us"] for k in ("assemble", "qp_update", "qp_solve"))
    assert np.all(wbc_parts <= log["stage_wbc_us"] + 1e-9) and np.all(log["stage_sim_step_us"] > 0)
    assert set(s["tick_breakdown_us"]) == set(STAGES)
    # (the C++ median is the upper middle sample)
    assert s["tick_breakdown_us"]["sim_step"] == np.percentile(log["stage_sim_step_us"], 50, method="higher")
    np.testing.assert_allclose(np.diff(log["t_s"]), 1e-3, atol=1e-12)
    # standing: the F/T cells carry the robot (above the sensors), the pushes are logged
    fz = log["ft_left_fz_N"] + log["ft_right_fz_N"]
    assert np.median(fz) == pytest.approx(pa45().mass * 9.81, rel=0.05)
    for p in s["pushes"]:
        on = (log["t_s"] >= p["start_s"]) & (log["t_s"] < p["start_s"] + p["duration_s"])
        np.testing.assert_allclose(log["push_x_N"][on], p["force_N"][0])
        assert np.all(log["push_x_N"][~on] == 0)
    assert np.all(log["contact_left"] == 1) and np.all(log["wbc_status"] == 0)


def test_a_push_far_beyond_the_ankle_strategy_is_a_fall():
    result = stand.run_stand(3.0, [stand.parse_push("400,0,0.3,0.1")], sensor_noise=False)
    assert result.summary["fell"] is True
    assert result.summary["duration_s"] < 3.0
    assert result.summary["fall_predicted_by_energy"] is True
    assert result.summary["min_capture_point_margin_m"] < 0


@pytest.mark.parametrize("bad, field", [("1,2,3", "4 numbers"), ("a,0,1,0.1", "must be a number"), ("10,0,1,0", "duration > 0")])
def test_push_parsing_names_the_problem(bad, field):
    with pytest.raises(ValueError, match=field):
        stand.parse_push(bad)


def test_standing_keeps_both_feet_in_contact_through_a_sideways_push():
    """A 12 N·s push to the left unloads the right foot below the F/T detector's
    liftoff threshold. Holding double support in the WBC rides it out; letting
    the detector turn the unloaded foot into a swing foot (the previous logic)
    puts the robot on one leg, and it falls."""
    push = stand.parse_push("0,120,1.0,0.1")
    held = stand.run_stand(4.1, [push], sensor_noise=False)
    assert held.summary["fell"] is False
    desc = pa45()
    cfg = desc.balance_controller_config()
    cfg.hold_double_support = False
    switched = stand.run_stand(4.1, [push], sensor_noise=False, config=cfg)
    assert switched.summary["fell"] is True


def _internal_lateral_force(result):
    """Largest half-difference of the two feet's WBC lateral forces [N]: the
    squeeze (or spread) of the feet that moves nothing but loads the hip rolls."""
    w = _core.closed_loop_log_arrays(result.log)["wbc_wrench"]
    return float(np.max(np.abs(w[1] - w[7])) / 2)


def test_a_15_Ns_forward_push_does_not_squeeze_the_rolled_feet():
    """Pushed forward at 15 N·s, the soles roll a few degrees onto their edges.
    With the contact constraints posed in the soles' tilted frames, a lateral
    squeeze of the feet reads as extra normal force that widens the CoP and
    friction bounds: the WBC squeezed at the friction limit (hip rolls at their
    torque limit), rolled the feet further, slid them inward and fell. In the
    level ground's frame (the default) there is nothing to gain from a squeeze."""
    push = stand.parse_push("150,0,1.0,0.1")
    level = stand.run_stand(4.1, [push])
    assert level.summary["fell"] is False
    assert level.summary["qp_failures"] == 0
    assert _internal_lateral_force(level) < 20.0
    cfg = pa45().balance_controller_config()
    wbc = cfg.wbc
    wbc.level_ground_contacts = False
    cfg.wbc = wbc
    tilted = stand.run_stand(4.1, [push], config=cfg)
    # the squeeze itself; whether it then falls within the 3 s is chaotic (in
    # a fresh process it does, with 19 QP fallbacks; after other tests not always)
    assert _internal_lateral_force(tilted) > 100.0


def test_the_unloaded_foot_does_not_slide_under_a_20_Ns_sideways_push():
    """Pushed left at 20 N·s, the right foot is held at the QP's minimum load
    (5 N; the F/T cell reads 1–3 N). With friction planned on all of those 5 N
    the foot slid 16 cm inward under the body and the robot fell; the friction
    margin (the pyramid counts f_z above 5 N) plans no tangential force there."""
    push = stand.parse_push("0,200,1.0,0.1")

    def right_foot_slide(result, until_s=2.0):
        a = _core.closed_loop_log_arrays(result.log)
        n = int(np.searchsorted(a["time"], until_s))
        y = a["foot_true"][4, :n]  # right sole, world y
        return float(np.max(np.abs(y - y[0])))

    held = stand.run_stand(4.1, [push])
    assert held.summary["fell"] is False
    assert right_foot_slide(held) < 0.01
    cfg = pa45().balance_controller_config()
    wbc = cfg.wbc
    wbc.friction_force_margin = 0.0
    cfg.wbc = wbc
    assert right_foot_slide(stand.run_stand(4.1, [push], config=cfg)) > 0.05


def test_push_recovery_lets_the_upper_body_go_only_beyond_the_ankles():
    """A 12 N·s forward push stays within the ankles' reach: the recovery mode never engages.
    At 20.75 N·s the capture point reaches the toe: the mode softens the torso, posture and
    angular-momentum tasks and firms the CoM task within 20 ms, the upper body pitches forward (the hip strategy)
    and pa45 stays up; with the mode off the same push is a fall. After the push the mode
    holds 1 s, then blends back over 1 s."""
    def run(impulse, enabled, duration=4.1):
        cfg = pa45().balance_controller_config()
        cfg.push_recovery.enabled = enabled
        r = stand.run_stand(duration, [stand.parse_push(f"{impulse / 0.1},0,1.0,0.1")], config=cfg)
        return r.summary, _core.closed_loop_log_arrays(r.log)

    s, a = run(12.0, True)
    assert not s["fell"] and a["push_recovery"].max() == 0.0
    s, a = run(20.75, True)
    assert not s["fell"]
    t, level = a["time"], a["push_recovery"]
    engaged = t[np.flatnonzero(level > 0.0)]
    assert 1.0 < engaged[0] < 1.1                  # measured 1.076 s
    assert t[np.flatnonzero(level >= 1.0)[0]] - engaged[0] < 0.025
    assert engaged[-1] < 4.0 and level[-1] == 0.0  # released (measured at 3.11 s)
    off, _ = run(20.75, False)
    assert off["fell"]
    assert pa45().balance_controller_config().push_recovery.enabled  # pa45's default


def test_the_knee_guard_lets_the_knees_straighten_for_the_hip_strategy():
    """pa45's knee guard is λ 0.993 (flexion ≥ 13.6°): under a 20 N·s forward push the trunk
    pitches forward while the hips move back, which straightens the knees. At the WbcConfig default
    0.97 (flexion ≥ 28°, 2° from pa45's stance) the knees stop on the guard and the trunk at ~26°
    within the half second after the push."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(pa45().mjcf())
    knee = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")]

    def run(knee_lambda=None):
        cfg = pa45().balance_controller_config()
        if knee_lambda is not None:
            w = cfg.wbc
            w.knee_lambda = knee_lambda
            cfg.wbc = w
        # the hip strategy's half second after the push (seeds 1–3 give the same to 0.1°; what
        # follows near the survival boundary depends on round-off)
        r = stand.run_stand(1.5, [stand.parse_push("200,0,1.0,0.1")], config=cfg)
        a = _core.closed_loop_log_arrays(r.log)
        w, x, y, z = a["base_quat_true"][:, 1000:1500]
        pitch = np.degrees(np.arcsin(np.clip(2 * (w * y - z * x), -1, 1)))
        after_push = (a["qpos_frame_tick"] >= 1000) & (a["qpos_frame_tick"] < 1500)
        return r.summary["fell"], np.degrees(a["qpos_frames"][knee][after_push].min()), pitch.max()

    assert pa45().wbc_config().knee_lambda == pytest.approx(0.993)
    fell, knee_min, pitch_max = run()
    assert not fell and knee_min < -12.0 and pitch_max > 31.0   # measured −16.6°, 32.8°
    _, knee_min, pitch_max = run(0.97)
    assert knee_min > -3.0 and pitch_max < 28.5                 # measured −2.0°, 26.0°
