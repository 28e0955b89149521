"""poise sim walk: a short walk on the robot's own estimator (C++ 1 kHz loop, the C++ MPC scheduler driven
between chunks), and the scheduler itself on a scripted tick."""
import json
import math

import numpy as np
import pytest
import yaml

from poise import _core
from poise.mpc import MpcScheduler, WalkCommand
from poise.robots import load_robot
from poise.sim import walk

FIELDS = ("fell", "duration_s", "realtime_factor", "speed_mps", "zmp_err_max_mm", "zmp_err_rms_mm", "com_std_mm",
          "spin_dimensionless_max", "spin_dimensionless_components_max", "angular_excursion_deg", "com_velocity_mps",
          "gait_period_s",
          "command_saturated", "reachable_command", "command_limits")


@pytest.fixture(scope="module")
def walk_02(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    result = walk.run_walk(0.2, 5.0, steady_after=1.5)
    written = walk.write_outputs(result, out)
    return result, out, written


def test_short_walk_does_not_fall_and_moves_forward(walk_02):
    result, _, _ = walk_02
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    assert s["duration_s"] == pytest.approx(5.0)
    a = _core.closed_loop_log_arrays(result.log)
    # the walk starts at 0.5 s: ~4.5 s at 0.2 m/s, minus the start from rest
    dx = a["com_true"][0, -1] - a["com_true"][0, 0]
    assert 0.6 < dx < 1.1
    assert s["speed_mps"] == pytest.approx(0.2, abs=0.05)
    assert s["steps"] >= 9
    assert abs(a["com_true"][1, -1]) < 0.1          # walked straight
    # the gait initiation aims at 0.2 m/s: the first step lands ahead of the stance foot
    first = np.flatnonzero(np.diff(a["gait"][1]) > 0)[0] + 1
    lead = a["foot_true"][0, first] - a["foot_true"][3, first]  # left swings first
    assert lead > 0.03, lead
    assert s["gait_period_s"] == pytest.approx(0.8, abs=0.05)
    assert s["qp_failures"] == 0
    # the EKF's own F/T detector saw every touchdown (at 0.2 m/s: exactly those), and
    # walking never trips its slip gate
    assert s["estimator_touchdowns"] >= s["steps"]
    assert s["estimator_slips"] == 0


def test_summary_has_every_field(walk_02):
    result, out, written = walk_02
    s = json.loads((out / "summary.json").read_text())
    for f in FIELDS:
        assert f in s, f
    for f in ("zmp_err_max_mm", "zmp_err_rms_mm", "com_std_mm", "angular_excursion_deg"):
        assert len(s[f]) == (3 if f == "angular_excursion_deg" else 2)
        assert all(np.isfinite(s[f]))
    assert set(s["com_velocity_mps"]) == {"x", "y", "z"}
    assert s["com_velocity_mps"]["x"][0] > 0.2 > s["com_velocity_mps"]["x"][1]
    assert s["spin_dimensionless_max"] > 0
    # the seed's spin: each component of L about the CM over m·H·V, V the body's speed (not the command's)
    a = _core.closed_loop_log_arrays(result.log)
    t0, t1 = s["steady_window_s"]
    win = (a["time"] >= t0) & (a["time"] <= t1)
    com = a["com_true"][:2, win]
    v_body = np.linalg.norm(com[:, -1] - com[:, 0]) / (a["time"][win][-1] - a["time"][win][0])
    desc = load_robot("pa45")
    mass = _core.MujocoRobot(_core.MujocoRobotOptions(xml=desc.mjcf())).total_mass
    scale = mass * desc.standing_height * v_body
    comps = s["spin_dimensionless_components_max"]
    assert len(comps) == 3 and max(comps) <= s["spin_dimensionless_max"] + 1e-12
    assert s["spin_dimensionless_max"] <= np.linalg.norm(comps) + 1e-12
    for i in range(3):
        assert comps[i] == pytest.approx(np.abs(a["angular_momentum_true"][i, win]).max() / scale)
    assert s["command_saturated"] is False          # 0.2 m/s is within reach
    assert s["reachable_command"] == {"speed_mps": 0.2, "lateral_mps": 0.0, "yaw_rate_radps": 0.0}
    assert s["command_limits"]["max_speed_mps"] == pytest.approx(0.5)
    split = s["zmp_err_angular_momentum_mm"]
    for part in ("angular_momentum", "rest"):
        for k in ("max", "rms"):
            assert len(split[part][k]) == 2 and all(np.isfinite(split[part][k]))
    # the swing leg's L̇ shifts the ZMP by centimetres even at 0.2 m/s (pa45: ±10 cm at 0.48 m/s)
    assert split["angular_momentum"]["rms"][0] > 5.0
    # the two parts add up to the error: |e| ≤ |L̇ part| + |rest| sample by sample, so for the RMS too
    for i in range(2):
        assert s["zmp_err_rms_mm"][i] <= split["angular_momentum"]["rms"][i] + split["rest"]["rms"][i] + 1e-9
    assert {"summary.json", "log.parquet", "walk.png", "torques.png"} <= set(written)
    assert s["mpc"]["solves"] > 300 and s["mpc"]["not_converged"] < s["mpc"]["solves"] // 10


def test_zmp_shift_from_angular_momentum_is_the_rate_over_the_weight():
    t = np.arange(0.0, 2.0, 1e-3)
    w, m = 2 * np.pi * 2.5, 45.0
    L = np.zeros((3, t.size))
    L[1] = 3.0 * np.sin(w * t)       # swing-leg-like pitch momentum [N·m·s]
    L[0] = -0.5 * np.sin(w * t)
    vz = 0.04 * np.sin(w * t)        # CoM bobbing: z̈ = 0.04 w cos(w t)
    p = walk.zmp_shift_from_angular_momentum(t, L, vz, m)
    mid = slice(100, -100)
    g_eff = 9.81 + 0.04 * w * np.cos(w * t)
    # the 10 ms smoothing attenuates 2.5 Hz by sinc(π f T) ≈ 0.996
    expect_x = -(3.0 * w * np.cos(w * t)) / (m * g_eff)
    expect_y = (-0.5 * w * np.cos(w * t)) / (m * g_eff)
    np.testing.assert_allclose(p[0, mid], expect_x[mid], atol=0.01 * np.abs(expect_x).max())
    np.testing.assert_allclose(p[1, mid], expect_y[mid], atol=0.01 * np.abs(expect_y).max())
    # largest where the CoM decelerates downward hardest (g + z̈ smallest): ≈ 0.114 m
    assert np.abs(p[0, mid]).max() == pytest.approx(3.0 * w / (m * (9.81 - 0.04 * w)), rel=0.01)


def test_arm_swing_cancels_part_of_the_legs_yaw_momentum():
    # the default (2 rad/m) against arms held, without and with momentum coordination
    # (before the soft walking posture, gains >= 1.5 rad/m with it fell within 15-25 s)
    assert walk.load_robot("pa45").walking_parameters().arm_swing == 2.0
    runs = {k: walk.run_walk(0.48, 6.0, arm_swing=k, momentum_coordination=False, steady_after=1.5)
            for k in (0.0, 2.0)}
    lz_rms = {}
    for k, r in runs.items():
        assert not r.summary["fell"], (k, r.summary["fall_reason"])
        a = _core.closed_loop_log_arrays(r.log)
        lz = a["angular_momentum_true"][2, a["time"] > 2.5]
        lz_rms[k] = float(np.sqrt((lz ** 2).mean()))
    assert runs[2.0].summary["arm_swing_rad_per_m"] == 2.0
    assert lz_rms[2.0] < 0.75 * lz_rms[0.0]
    exc = {k: r.summary["angular_excursion_per_cycle_deg"][2] for k, r in runs.items()}
    assert exc[2.0] < 0.8 * exc[0.0]
    with_mc = walk.run_walk(0.48, 6.0, steady_after=1.5).summary  # the default: swing, MC on
    assert not with_mc["fell"] and with_mc["arm_swing_rad_per_m"] == 2.0
    assert with_mc["angular_excursion_per_cycle_deg"][2] < 0.8 * exc[0.0]
    with pytest.raises(ValueError, match=r"arm_swing = 7.0: expected a gain within ±5 rad per leg length"):
        walk.arm_swing_posture(walk.load_robot("pa45"), 7.0)


def test_log_has_the_walking_columns(walk_02):
    from poise.sim.log import read_log

    _, out, _ = walk_02
    c = read_log(out / "log.parquet")
    for name in ("zmp_ref_x_m", "zmp_meas_y_m", "gait_phase", "gait_step", "plan_age_s", "spin_L_true_x_Nms",
                 "left_sole_ref_z_m", "right_sole_est_x_m", "left_sole_true_y_m"):
        assert name in c
    assert set(np.unique(c["gait_phase"])) >= {0, 1, 2, 3}
    assert c["plan_age_s"].max() < 0.0105          # a fresh plan every 10 ms


def test_sole_columns_agree_while_standing(walk_02):
    # before the start command (0.5 s) both feet are on the ground: the held
    # reference, the estimate and the truth of each sole agree to a few mm
    result, _, _ = walk_02
    a = _core.closed_loop_log_arrays(result.log)
    stand = a["time"] < 0.45
    for key in ("foot_ref", "foot_est"):
        assert np.abs(a[key][:, stand] - a["foot_true"][:, stand]).max() < 0.005, key
    assert np.abs(a["foot_true"][[2, 5]][:, stand]).max() < 0.003   # soles on the floor (z = 0)


def test_fast_walk_keeps_the_estimate_and_the_com_height(tmp_path):
    # 0.48 m/s (the Parallel Ankle Kinematics and Momentum Coordination paper's speed). Two estimator/reference faults made this
    # fall at 14.5 s: a swing foot's covariance kept its stance correlations
    # after its mean was re-anchored (the EKF's yaw drifted 0.3°/s and the
    # base jumped 0.15 m within one stance), and the CoM height was held in
    # the estimate's world frame, whose height drifts (the robot crouched).
    result = walk.run_walk(0.48, 12.0)
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    a = _core.closed_loop_log_arrays(result.log)
    late = a["time"] > 10.0
    assert np.degrees(a["orientation_error"][late]).max() < 1.5
    # the CoM-height reference follows the support feet (estimate): its height above the
    # lower sole reference stays at the standing one minus the walking crouch, within 2 cm
    stand_height = a["com_ref"][2, 0] - 0.5 * (a["foot_ref"][2, 0] + a["foot_ref"][5, 0])
    ground = np.minimum(a["foot_ref"][2], a["foot_ref"][5])
    walk_height = stand_height - walk.load_robot("pa45").walking_parameters().com_lowering
    assert np.abs((a["com_ref"][2] - ground)[late] - walk_height).max() < 0.02
    # and the robot does crouch (the posture reference goes with the CoM's): the true CoM
    # sits at least 25 of the 40 mm lower above the true soles than standing
    true_height = a["com_true"][2] - 0.5 * (a["foot_true"][2] + a["foot_true"][5])
    assert true_height[late].mean() < true_height[: 400].mean() - 0.025
    assert s["speed_mps"] == pytest.approx(0.48, abs=0.05)


def test_the_pitch_estimate_does_not_drift_while_walking():
    # Walking's kinematic errors (the trailing sole rises ~4 mm as it pivots on its toe before
    # lift-off, still in contact) move an accelerometer-bias estimate, and the pitch estimate with
    # it: at pa45's former prior (0.01 m/s^2) 0.3 deg in 20 s (0.76 in 60 s), which leans the
    # true CoM ahead of the estimated one and the CoP ahead of its reference. At 0.002 it stays
    # within a few hundredths of a degree.
    t, pitch_err_deg = _pitch_error_deg(walk.run_walk(0.48, 20.0))
    late = t > 18.0
    assert abs(pitch_err_deg[late].mean()) < 0.15, pitch_err_deg[late].mean()


def _pitch_error_deg(r):
    """(time [s], the estimated base pitch's error [deg]) of a walk that did not fall."""
    assert not r.summary["fell"]
    a = _core.closed_loop_log_arrays(r.log)
    qe, qt = a["base_quat_est"], a["base_quat_true"]  # (w, x, y, z) rows
    # world-frame error rotation q_est * conj(q_true); small angles: twice its vector part
    w1, v1 = qe[0], qe[1:]
    w2, v2 = qt[0], -qt[1:]
    vec = w1 * v2 + w2 * v1 + np.cross(v1.T, v2.T).T
    return a["time"], np.degrees(2.0 * vec[1] * np.sign(w1 * w2 - np.sum(v1 * v2, axis=0)))


def test_the_springs_robot_keeps_its_pitch_estimate_and_walks_within_1_5_times_its_rigid_twins_zmp_error(tmp_path):
    # pa45-flexible on the generic bias priors (0.01 rad/s, 0.05 m/s^2) drifted -1.55 deg in 20 s; its robot
    # file's sensors.imu (pa45's calibrated IMU) holds it. An IMU sampled at the last of the tick's five physics
    # steps aliased the springs' ringing into a constant -0.15 deg, which leaned the true CoM ahead of the
    # estimate: the ZMP error along x was 1.56 x the rigid twin's. Averaged over the tick, as a real IMU's
    # anti-aliasing filter does, the error is -0.03 deg and the ratios 1.0-1.3.
    flexible = walk.run_walk(0.48, 20.0, robot="pa45-flexible")
    t, err = _pitch_error_deg(flexible)
    early, late = err[(t > 5.0) & (t < 7.0)].mean(), err[t > 18.0].mean()
    assert abs(late) < 0.1 and abs(late - early) < 0.1, (early, late)
    # the twin: the same robot file without its actuators section (rigid torque drives), on the same defaults
    source = load_robot("pa45-flexible").path
    data = yaml.safe_load(source.read_text())
    del data["actuators"]
    for key in ("urdf", "mjcf"):
        data[key] = str((source.parent / data[key]).resolve())
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    rigid = walk.run_walk(0.48, 20.0, robot=tmp_path / "robot.yaml")
    assert not rigid.summary["fell"]
    for key in ("zmp_err_max_mm", "zmp_err_rms_mm"):
        ratio = np.array(flexible.summary[key]) / np.array(rigid.summary[key])
        assert np.all(ratio < 1.5), (key, flexible.summary[key], rigid.summary[key])


def test_no_ankle_motor_spike_at_the_touchdowns_of_a_fast_walk():
    # At touchdowns ProxQP sometimes stops with an infeasibility verdict and small residuals
    # while the x it returns breaks rows by far (a CoP row by 54, an ankle motor row at 208
    # against 60 N*m). Used and clipped, that put the stance ankle's motors at +60 / -42 N*m
    # for one tick at every touchdown of a 0.8 m/s walk; its rows are now checked (else the
    # defined fallback). Elsewhere the walk's crank commands stay within +-35 N*m.
    r = walk.run_walk(0.8, 8.0, max_step_length=0.46, command_acceleration=0.5)
    assert not r.summary["fell"]
    a = _core.closed_loop_log_arrays(r.log)
    cranks = [i for i, n in enumerate(r.actuator_names) if "ankle_crank" in n]
    assert len(cranks) == 4
    steady = a["time"] > 2.5
    assert np.abs(a["command"][cranks][:, steady]).max() < 45.0
    assert (a["wbc_status"][steady] == 1).mean() < 0.01  # fallback ticks stay rare


def test_scheduler_rejects_bad_configuration():
    mcfg = _core.LipmMpcConfig()
    wcfg = _core.WalkingReferenceConfig()
    box = _core.PlanMailbox(mcfg.horizon_steps)
    w = _core.WalkingReference(wcfg, box)
    with pytest.raises(ValueError, match="period"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w, period=0.5)
    with pytest.raises(ValueError, match="state_feedback"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w, state_feedback=2.0)
    with pytest.raises(ValueError, match="liftoff_feedback = -0.1"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w, liftoff_feedback=-0.1)
    mcfg.step_duration = 0.5
    with pytest.raises(ValueError, match="step_duration"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w)
    with pytest.raises(ValueError, match="horizon"):
        MpcScheduler(_core.LipmMpc(_core.LipmMpcConfig()), _core.PlanMailbox(5), w)
    bad_mpc = _core.LipmMpcConfig()
    bad_mpc.command_saturation = 0.9  # = planned_step_fraction: no reach left for a change of command
    with pytest.raises(ValueError, match="command_saturation = 0.9"):
        _core.LipmMpc(bad_mpc)
    with pytest.raises(ValueError, match="z_com"):
        bad = _core.WalkingReferenceConfig()
        bad.z_com = -1.0
        _core.WalkingReference(bad, box)


def _request(**kw):
    """A scripted MpcRequest (the tick's side of the scheduler)."""
    r = _core.MpcRequest()
    fields = dict(valid=True, t_state=1.0, stance_side=_core.FootSide.right, p_stance_world=np.array([0.02, -0.09]),
                  stance_yaw=0.0, time_remaining=0.3, c_ref_world=np.zeros(2), v_ref_world=np.zeros(2),
                  c_com_world=np.zeros(2), v_com_world=np.zeros(2))
    fields.update(kw)
    for k, v in fields.items():
        setattr(r, k, v)
    return r


class _Script:
    """The C++ scheduler on a scripted tick: its GaitSnapshot (phase, step index, request), the gait commands it
    returned, and per solve the MPC's start state and the command it saw [forward, lateral, yaw rate]."""

    def __init__(self, period=0.01, command=WalkCommand(), **config):
        self.mcfg = _core.LipmMpcConfig()
        self.box = _core.PlanMailbox(self.mcfg.horizon_steps)
        self.mpc = _core.LipmMpc(self.mcfg)
        cfg = _core.MpcSchedulerConfig()
        cfg.period = period
        for k, v in config.items():
            setattr(cfg, k, v)
        self.s = _core.MpcScheduler(cfg, self.mpc, _core.WalkingReferenceConfig(), self.box, command)
        self.gait = _core.GaitSnapshot()
        self.gait.phase = _core.GaitPhase.double_support
        self.gait.request = _request()
        self.starts, self.commands, self.stops, self.started = [], [], 0, []

    def step(self):
        solves = self.s.counters.solves
        posted, g = self.s.step(self.gait)
        if self.s.counters.solves != solves:
            p = self.s.plan
            self.starts.append((np.array(p.c_com), np.array(p.v_com)))
            a = self.s.applied
            self.commands.append([a.forward, a.lateral, a.yaw_rate])
        self._gait(g)
        return posted

    def start(self, side=None):
        g = self.s.start(self.gait, side)
        self._gait(g)
        return g

    def stop(self):
        self._gait(self.s.stop(self.gait))

    def _gait(self, g):
        if g.kind == _core.GaitCommandKind.stop:
            self.stops += 1
        elif g.kind == _core.GaitCommandKind.start:
            self.started.append(g.first_swing)
            self.v_start = np.array(g.v_start_heading)


def test_liftoff_feedback_blends_the_estimate_on_the_first_solve_of_a_single_support():
    sc = _Script(liftoff_feedback=0.3)
    sc.gait.request = _request(c_ref_world=np.array([0.0, 0.0]), v_ref_world=np.array([0.4, 0.0]),
                               c_com_world=np.array([0.01, -0.02]), v_com_world=np.array([0.3, 0.1]))
    phases = [_core.GaitPhase.double_support, _core.GaitPhase.single_support, _core.GaitPhase.single_support,
              _core.GaitPhase.double_support, _core.GaitPhase.single_support]
    for ph in phases:
        sc.gait.phase = ph
        assert sc.step()
    blended = [np.allclose(c, [0.003, -0.006]) and np.allclose(v, [0.37, 0.03]) for c, v in sc.starts]
    at_ref = [np.allclose(c, [0.0, 0.0]) and np.allclose(v, [0.4, 0.0]) for c, v in sc.starts]
    assert blended == [False, True, False, False, True]   # the first solve of each single support only
    assert at_ref == [True, False, True, True, False]
    assert sc.s.counters.liftoff_solves == 2


def test_no_plan_is_posted_while_standing():
    mcfg = _core.LipmMpcConfig()
    box = _core.PlanMailbox(mcfg.horizon_steps)
    w = _core.WalkingReference(_core.WalkingReferenceConfig(), box)
    s = MpcScheduler(_core.LipmMpc(mcfg), box, w)
    assert not w.mpc_request.valid
    assert s.step() is False
    assert box.posted == 0


def test_soft_walking_weights_take_the_swing_legs_momentum_off_the_cop():
    # With the standing torso and posture weights the stance hip sends the swing leg's reaction
    # to the ankle and the posture holds the stance leg against the CoM task: the CoP rides the
    # sole's inner edge (y) and the body spins with the legs. Softened while walking (the pa45
    # defaults, with a firmer CoM task) the torso and arms take part of that momentum.
    # Both on the deeper swing target the standing weights were tuned with (10 mm at 0.15 m/s): at the
    # shallow default they fall within 4 s.
    # And on the standing CoM gains (the stiff weights fall within 4 s on the walking ones).
    landing = {"swing_target_depth": 0.01, "touchdown_descent_speed": 0.15,
               "com_gain_scale_sagittal": (1.0, 1.0), "com_gain_scale_lateral": (1.0, 1.0)}
    soft = walk.run_walk(0.48, 6.0, sensor_noise=False, **landing).summary
    stiff = walk.run_walk(0.48, 6.0, sensor_noise=False, torso_weight_scale=1.0, posture_weight_scale=1.0,
                          waist_posture_weight_scale=1.0, com_weight_scale=1.0, **landing).summary
    assert not soft["fell"] and not stiff["fell"]
    assert soft["walking_weight_scales"] == pytest.approx({"com": 3.0, "torso": 1.0 / 30.0, "posture": 0.01,
                                                           "waist_posture": 0.01})
    assert stiff["walking_weight_scales"] == {"com": 1.0, "torso": 1.0, "posture": 1.0, "waist_posture": 1.0}
    assert soft["zmp_err_rms_mm"][1] < 0.6 * stiff["zmp_err_rms_mm"][1]
    assert soft["spin_dimensionless_max"] < 0.5 * stiff["spin_dimensionless_max"]
    assert soft["com_std_mm"][1] < 0.5 * stiff["com_std_mm"][1]


def test_soft_walking_com_gains_keep_the_cop_on_its_plan():
    # In single support the ZMP is the CoM's acceleration: a CoM wobble δc about the plan at the
    # step frequency costs (z/g)(2πf)² δc ≈ 20 mm of ZMP per mm at 0.48 m/s. The standing CoM gains
    # (kp 100, kd 20) answer the CoM's ~1 mm wobble with up to ±0.5 m/s², ±40 mm of CoP off the plan,
    # the same pattern every step; pa45's walking factors (25 / 4 along, 16 / 8 across the heading)
    # let the CoM wobble a little more and the CoP follow its plan.
    soft = walk.run_walk(0.48, 6.0, sensor_noise=False).summary
    stiff = walk.run_walk(0.48, 6.0, sensor_noise=False, com_gain_scale_sagittal=(1.0, 1.0),
                          com_gain_scale_lateral=(1.0, 1.0)).summary
    assert not soft["fell"] and not stiff["fell"]
    assert soft["walking_com_gain_scales"] == {"sagittal_kp_kd": [0.25, 0.2], "lateral_kp_kd": [0.16, 0.4]}
    assert soft["zmp_err_max_mm"][0] < 10.0 < 20.0 < stiff["zmp_err_max_mm"][0]   # measured 8.0 / 35.4
    assert soft["zmp_err_rms_mm"][0] < 0.5 * stiff["zmp_err_rms_mm"][0]    # 5.0 / 20.3
    assert soft["zmp_err_rms_mm"][1] < 0.5 * stiff["zmp_err_rms_mm"][1]    # 3.0 / 10.1
    assert max(soft["com_std_mm"]) < 2.0                                   # 1.11 / 1.27 (stiff 0.82 / 1.35)


def test_a_landing_just_before_its_touchdown_time_ends_the_single_support_on_schedule():
    # pa45's swing foot meets the floor ~10 ms before T (heel first). A contact within
    # on_schedule_window (30 ms) of T is the touchdown: the contact switches at the first tick above
    # 30 N and the double support absorbs the advance. Without the window the scheduler waits for T,
    # the WBC plans the landed foot as free, and the swing task presses it into the floor, which pulls
    # the measured ZMP toward it.
    def run(**kw):
        r = walk.run_walk(0.48, 6.0, sensor_noise=False, **kw)
        a = _core.closed_loop_log_arrays(r.log)
        t, ss, fz, contact = a["time"], a["gait"][0] == walk.SINGLE_SUPPORT, a["ft_wrench"][[2, 8]], a["contact"]
        steady = ss & (t > 2.0)
        swing_load = np.where(contact[0] < 0.5, fz[0], fz[1])[steady]
        return r.summary, swing_load, a
    on, load_on, a = run()
    off, load_off, _ = run(on_schedule_window=0.0)
    assert not on["fell"] and not off["fell"]
    assert on["swing_landing"]["on_schedule_window_s"] == 0.03 and on["swing_landing"]["touchdown_dwell_ticks"] == 1
    assert load_on.max() < 15.0                        # measured 8.7 N (the sole plate's inertia)
    assert (load_off > 30.0).sum() > 50                # 145 ticks, up to 74 N
    assert on["zmp_err_max_mm"][1] < 15.0 < off["zmp_err_max_mm"][1]   # 10.5 / 32.7
    # the schedule held: a lift-off every T_ss + T_ds
    steps = np.asarray(a["gait"][1])
    liftoffs = np.flatnonzero(np.diff((np.asarray(a["gait"][0]) == walk.SINGLE_SUPPORT).astype(int)) == 1) + 1
    liftoffs = liftoffs[np.asarray(a["time"])[liftoffs] > 1.5]
    assert liftoffs.size >= 8 and steps[-1] >= 10
    assert np.abs(np.diff(liftoffs) * 1e-3 - 0.4).max() < 1.5e-3


def test_zmp_compensation_wiggles_the_com_reference_in_closed_loop():
    # The compensation lets the CoM reference follow the band-passed double integral of
    # −L̇_y/(m h) (its shape: walking_reference_test): in closed loop at 0.48 m/s the two
    # references part by a few mm about their slow divergence (the plans differ), here 1.5 mm
    # RMS. It lowered the CoM std with the standing torso and posture weights; at the soft
    # walking defaults the torso and arms take the swing leg's momentum and it no longer helps
    # (docs, concepts/walking), so it stays off.
    plain = walk.run_walk(0.48, 6.0, sensor_noise=False)
    comp = walk.run_walk(0.48, 6.0, sensor_noise=False, zmp_compensation=1.0)
    assert not plain.summary["fell"] and not comp.summary["fell"]
    assert comp.summary["mpc"]["zmp_compensation"] == 1.0 and plain.summary["mpc"]["zmp_compensation"] == 0.0
    a, b = (_core.closed_loop_log_arrays(r.log) for r in (plain, comp))
    t = a["time"]
    steady = (t > 3.0) & (t < 5.4)
    wiggle = b["com_ref"][0, steady] - a["com_ref"][0, steady]
    wiggle -= np.polyval(np.polyfit(t[steady], wiggle, 1), t[steady])
    assert 0.5e-3 < float(np.sqrt(np.mean(wiggle ** 2))) < 20e-3
    with pytest.raises(ValueError, match="angular_momentum_compensation = 1.5"):
        walk.run_walk(0.48, 1.0, zmp_compensation=1.5)


def test_every_command_is_saturated_and_rate_limited_on_every_path():
    sc = _Script(period=0.01, command=WalkCommand(0.8, -0.1, 0.0))
    s = sc.s
    lim = s.limits
    a_f, a_l = lim.max_forward_acceleration, lim.max_lateral_acceleration
    commands = sc.commands
    # the start from standing: the gait initiation aims at one step of acceleration from rest
    sc.gait.phase = _core.GaitPhase.standing
    sc.start()
    assert sc.started == [_core.FootSide.right]  # walking to the right: the right foot swings first
    assert list(sc.v_start) == pytest.approx([a_f * 0.4, -min(0.1, a_l * 0.4)])
    sc.gait.phase = _core.GaitPhase.double_support
    for _ in range(300):
        sc.step()
    # then it ramps at the derived rates: forward a_f (0.8 is beyond reach: to 0.5), lateral a_l to −0.1
    assert commands[0] == pytest.approx([a_f * 0.41, -a_l * 0.41, 0.0])
    assert commands[9] == pytest.approx([a_f * 0.5, -0.1, 0.0])   # lateral reached its −0.1
    fwd = np.array([c[0] for c in commands])
    assert np.diff(fwd).max() <= a_f * 0.01 + 1e-12
    assert commands[-1] == pytest.approx([lim.max_forward_speed, -0.1, 0.0])
    assert s.counters.command_saturated and s.counters.saturated_solves == 300
    r = s.reachable
    assert (r.forward, r.lateral, r.yaw_rate) == (lim.max_forward_speed, -0.1, 0.0)
    s.set_command(WalkCommand(0.8, -0.1, 0.2))
    assert s.reachable.forward < lim.max_forward_speed   # turning narrows the reach
    s.set_command(WalkCommand(0.8, -0.1, 0.0))
    # a reversal mid-walk ramps through zero at a_f (a step change asks the first steps for all of it)
    s.set_command(WalkCommand(-2.0, 0.0, 0.0))
    sc.step()
    assert commands[-1][0] == pytest.approx(commands[-2][0] - a_f * 0.01)
    for _ in range(300):
        sc.step()
    assert commands[-1] == pytest.approx([-lim.max_forward_speed, 0.0, 0.0])
    # start() while walking does not restart the ramp from rest
    g = sc.start()
    assert list(g.v_start_heading) == [0.0, 0.0]
    sc.step()
    assert commands[-1] == pytest.approx([-lim.max_forward_speed, 0.0, 0.0])
    # a non-finite command is zero (stand still), reached at the rate limit
    s.set_command(WalkCommand(float("nan"), 0.0, 0.0))
    sc.step()
    assert commands[-1][0] == pytest.approx(-lim.max_forward_speed + a_f * 0.01)
    assert s.counters.invalid_commands == 1
    # command_acceleration lowers the rate (never raises it)
    assert _Script(command_acceleration=0.1).s.limits.max_forward_acceleration == 0.1
    assert _Script(command_acceleration=50.0).s.limits.max_forward_acceleration == a_f
    with pytest.raises(ValueError, match="command_acceleration = -1"):
        _Script(command_acceleration=-1.0)
    # one rule with the C++ configuration (MpcSchedulerConfig's field list): None and 0 are the derived rate,
    # the range is the field's
    w = _core.WalkingReference(_core.WalkingReferenceConfig(), sc.box)
    assert MpcScheduler(sc.mpc, sc.box, w, command_acceleration=0.0).limits.max_forward_acceleration == a_f
    with pytest.raises(ValueError, match=r"MpcSchedulerConfig\.command_acceleration = 101: expected in \(0, 100\]"):
        MpcScheduler(sc.mpc, sc.box, w, command_acceleration=101.0)
    with pytest.raises(ValueError, match=r"MpcSchedulerConfig\.stop_steps = 21: expected an integer in \[0, 20\]"):
        MpcScheduler(sc.mpc, sc.box, w, stop_steps=21)


def test_a_failed_solve_slows_the_command_until_the_mpc_solves_again():
    sc = _Script(command=WalkCommand(0.5, 0.0, 0.0))
    s = sc.s
    s.limiter.reset(WalkCommand(0.5, 0.0, 0.0))
    sc.step()
    assert sc.commands[-1][0] == 0.5
    # a DCM far beyond every reachable footstep: the QP is infeasible
    sc.gait.request = _request(v_ref_world=np.array([5.0, 0.0]))
    sc.step()
    sc.step()
    assert s.counters.not_converged == 2
    assert sc.commands[-1][0] == pytest.approx(0.5 - s.limits.max_forward_acceleration * 0.01)  # slowing down
    sc.gait.request = _request()
    sc.step()
    sc.step()
    assert s.counters.not_converged == 2       # solved again: the command ramps back up
    assert sc.commands[-1][0] == pytest.approx(sc.commands[-2][0] + s.limits.max_forward_acceleration * 0.01)


def test_stop_ramps_to_rest_before_the_gait_stops():
    sc = _Script(command=WalkCommand(0.48, 0.0, 0.0))
    s = sc.s
    s.limiter.reset(WalkCommand(0.48, 0.0, 0.0))
    sc.gait.phase = _core.GaitPhase.single_support
    sc.gait.step_index = 7
    sc.step()
    sc.stop()
    assert s.stop_pending and sc.stops == 0
    n = 0
    while sc.commands[-1][0] > 0.0:
        sc.step()
        n += 1
        sc.gait.step_index = 7 + n // 40    # a step every 0.4 s
        assert sc.stops == 0 or sc.commands[-1][0] == 0.0
    assert n == math.ceil(0.48 / (s.limits.max_forward_acceleration * 0.01))   # the ramp at a_f
    sc.step()
    assert sc.stops == 1 and not s.stop_pending   # at rest, and stop_steps (2) steps have passed
    sc.step()
    assert sc.stops == 1                          # asked once
    # at rest already with stop_steps = 0: the gait's stop at once; standing: at once too
    now = _Script(command=WalkCommand(0.0, 0.0, 0.0), stop_steps=0)
    now.gait.phase = _core.GaitPhase.single_support
    now.stop()
    assert now.stops == 1
    sc.gait.phase = _core.GaitPhase.standing
    sc.stop()
    assert sc.stops == 2 and not s.stop_pending
    # stop_steps: the minimum number of steps after stop(), even at rest
    s2 = _Script(command=WalkCommand(0.0, 0.0, 0.0), stop_steps=2)
    s2.stop()
    s2.step()
    assert s2.stops == 0
    s2.gait.step_index += 2
    s2.step()
    assert s2.stops == 1
    with pytest.raises(ValueError, match="stop_steps = -1"):
        _Script(stop_steps=-1)


def test_walk_stops_from_048_mps_and_stands():
    # From 0.48 m/s the stop primitive alone (stop_steps = 0) needs the ZMP far ahead of the
    # front foot to bring the CoM to rest between the feet: pa45 fell in 3 of 4 such stops.
    result = walk.run_walk(0.48, 11.0, stop_at=6.0)
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    a = _core.closed_loop_log_arrays(result.log)
    assert a["gait"][0][-1] == 0                                    # standing at the end
    assert np.abs(a["com_velocity_true"][:2, -500:]).max() < 0.05   # and at rest


def test_an_advance_hook_runs_each_mpc_period_of_the_same_walk():
    chunks = []

    def advance(sim, seconds):
        chunks.append(seconds)
        sim.advance(seconds)

    plain = walk.run_walk(0.3, 1.2, sensor_noise=False)
    hooked = walk.run_walk(0.3, 1.2, sensor_noise=False, advance=advance)
    assert len(chunks) == round(1.2 / 0.01) and all(c == 0.01 for c in chunks)   # one call per MPC period
    a, b = (_core.closed_loop_log_arrays(r.log) for r in (plain, hooked))
    np.testing.assert_array_equal(a["com_true"], b["com_true"])                   # the same walk
