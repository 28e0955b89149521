"""Position drives (actuators.drive: position) and flexible transmissions (actuators.transmission: flexible): the
robot file's servo section, the servo gains it derives,
the admittance's torque tracking (Foot Tilting §II-D, §IV Fig. 6) and pa45-position standing, pushed and
walking with the torque WBC through the admittance."""
import json

import mujoco
import numpy as np
import pytest

from poise import _core
from poise.cli import main
from poise.robots import RobotFileError, load_robot
from poise.robots.transmission import MAX_OMEGA_DT, stable_step
from poise.sim.stand import make_robot, run_stand
from poise.sim.torque_tracking import run_torque_tracking
from poise.sim.walk import run_walk

from test_robot_file import _copy_pa45, _error


def _position(servo):
    def edit(data):
        data["actuators"] = {"drive": "position", **({"servo": servo} if servo is not None else {})}
    return edit


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.update(actuators={"drive": "hydraulic"}), ["actuators.drive", "'hydraulic'", "torque or position"]),
    (_position(None), ["actuators.servo", "bandwidth"]),
    (_position({"bandwidth": -2.0}), ["actuators.servo.bandwidth", "-2.0", "> 0"]),
    (_position({"bandwidth": 20.0, "kp": {"left_knee": 0.0}}), ["actuators.servo.kp.left_knee", "> 0"]),
    (_position({"bandwidth": 20.0, "kd": {"no_such_motor": 3.0}}), ["actuators.servo.kd.no_such_motor",
                                                                    "not an actuator"]),
    (lambda d: d.update(actuators={"servo": {"bandwidth": 20.0}}), ["actuators.servo", "drive: torque"]),
])
def test_a_bad_servo_section_names_the_field(tmp_path, edit, words):
    msg = _error(tmp_path, edit)
    for w in words:
        assert w in msg, msg


def test_servo_gains_come_from_the_bandwidth_on_each_joints_inertia_or_from_the_file(tmp_path):
    r = load_robot("pa45-position")
    assert r.drive == _core.ActuatorDrive.position and load_robot("pa45").drive == _core.ActuatorDrive.torque
    names = r.actuator_order()
    kp, kd = r.servo_gains()
    m = mujoco.MjModel.from_xml_string(r.mjcf())
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stance"))
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    w = 2 * np.pi * 20.0
    for name in ("left_knee", "right_ankle_crank_b"):
        dof = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]
        i = names.index(name)
        assert kp[i] == pytest.approx(M[dof, dof] * w * w) and kd[i] == pytest.approx(2 * M[dof, dof] * w)
    path = _copy_pa45(tmp_path, _position({"bandwidth": 20.0, "kp": {"left_knee": 1234.0}, "kd": 7.0}))
    kp2, kd2 = load_robot(path).servo_gains()
    assert kp2[names.index("left_knee")] == 1234.0 and kp2[names.index("right_knee")] == pytest.approx(
        kp[names.index("right_knee")])
    assert np.all(kd2 == 7.0)
    cfg = load_robot(path).balance_controller_config()
    assert cfg.drive == _core.ActuatorDrive.position and cfg.servo_kp[names.index("left_knee")] == 1234.0
    with pytest.raises(RobotFileError, match="drive: torque"):
        load_robot("pa45").servo_gains()


@pytest.mark.parametrize("feedforward", [True, False])
def test_the_admittance_tracks_the_seeds_torque_sinusoid(feedforward, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"admittance: {{feedforward: {str(feedforward).lower()}}}\n")
    r = run_torque_tracking("pa45-position", [1.0], 15.0, periods=4, sensor_noise=False, config=cfg)
    row = r["rows"][0]
    assert not row["fell"]
    # issue 24's goal at 1 Hz: amplitude ratio 0.8–1.2 and a lag under 30°, both feet, against the sole F/T
    for side in ("left", "right"):
        assert 0.8 < row[f"{side}_measured"]["amplitude_ratio"] < 1.2
        assert abs(row[f"{side}_measured"]["phase_lag_deg"]) < 30.0
        assert 0.8 < row[f"{side}_applied"]["amplitude_ratio"] < 1.2  # the servo's own torque, from MuJoCo
    series = np.array(row["_series"]["ref"][0])
    assert series.max() - series.min() > 20.0  # the sinusoid did reach the reference


def test_torque_tracking_refuses_a_torque_drive_robot(tmp_path, capsys):
    with pytest.raises(ValueError, match="drive: position"):
        run_torque_tracking("pa45", [1.0])
    assert main(["sim", "torque-tracking", "--robot", "pa45", "--out", str(tmp_path)]) == 2
    assert "drive: position" in capsys.readouterr().err
    assert main(["sim", "torque-tracking", "--frequency", "1,x", "--out", str(tmp_path)]) == 2


def test_torque_tracking_cli_writes_its_figure(tmp_path):
    assert main(["sim", "torque-tracking", "--frequency", "1.5", "--periods", "3", "--no-noise",
                 "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "tracking.json").read_text())
    assert data["robot"] == "pa45-position" and data["rows"][0]["frequency_hz"] == 1.5
    assert "_series" not in data["rows"][0] and (tmp_path / "tracking.png").stat().st_size > 10_000


def test_pa45_position_stands_a_half_bound_push_and_walks_through_the_admittance():
    r = load_robot("pa45-position")
    impulse = 0.5 * r.ankle_only_bound()["forward"]
    s = run_stand(5.0, [_core.Push(np.array([impulse / 0.1, 0.0, 0.0]), 2.0, 0.1)], robot=r).summary
    assert not s["fell"], s["fall_reason"]
    assert s["damping_ticks"] == 0 and s["qp_failures"] == 0
    w = run_walk(0.3, 10.0, robot=r).summary
    assert not w["fell"], w["fall_reason"]
    assert w["speed_mps"] == pytest.approx(0.3, abs=0.06)


# ---- the kinematic controller (controller.embedded_motion) -----------------------------------------------------

def test_pa45_position_stands_a_half_bound_push_and_walks_with_the_embedded_motion_controller():
    r = load_robot("pa45-position")
    impulse = 0.5 * r.ankle_only_bound()["forward"]
    s = run_stand(5.0, [_core.Push(np.array([impulse / 0.1, 0.0, 0.0]), 2.0, 0.1)], robot=r,
                  embedded_motion=True).summary
    assert s["whole_body_controller"] == "embedded_motion"
    assert not s["fell"], s["fall_reason"]
    assert s["damping_ticks"] == 0
    assert s["com_drift_mm"] < 10.0
    w = run_walk(0.3, 10.0, robot=r, embedded_motion=True).summary
    assert not w["fell"], w["fall_reason"]
    assert w["whole_body_controller"] == "embedded_motion"
    assert w["speed_mps"] == pytest.approx(0.3, abs=0.06)


def test_the_embedded_motion_controller_needs_position_drives(tmp_path, capsys):
    with pytest.raises(ValueError, match="drive: position"):
        run_stand(1.0, robot="pa45", embedded_motion=True)
    assert main(["sim", "stand", "--embedded-motion", "--duration", "1", "--out", str(tmp_path)]) == 2
    assert "drive: position" in capsys.readouterr().err
    # the robot file's controller section selects it too, and a bad gain names its key
    cfg = tmp_path / "c.yaml"
    cfg.write_text("embedded_motion:\n  enabled: true\n  zmp_gain_scale: 5.0\n")
    assert main(["sim", "stand", "--robot", "pa45-position", "--config", str(cfg), "--duration", "1",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "embedded_motion.zmp_gain_scale" in err and "5" in err, err


def test_an_arm_waves_while_the_embedded_motion_controller_walks(tmp_path, capsys):
    r = load_robot("pa45-position")
    wave = {"joints": ["left_shoulder_roll", "left_elbow"], "offset": np.array([1.2, -1.0]),
            "amplitude": np.array([0.3, 0.4]), "frequency": 1.0}
    w = run_walk(0.3, 6.0, robot=r, embedded_motion=True, posture_wave=wave)
    assert not w.summary["fell"], w.summary["fall_reason"]
    # the arm reached the wave: the elbow swings about −1 rad by about ±0.4 rad after the ramp
    m = mujoco.MjModel.from_xml_string(r.mjcf())
    adr = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_elbow")]
    frames = _core.closed_loop_log_arrays(w.log)["qpos_frames"]  # (nq, frames), 30 fps
    late = frames[adr, frames.shape[1] // 2:]
    assert -1.5 < late.min() < -1.2 and -0.8 < late.max() < -0.5, (late.min(), late.max())
    # the CLI's form, and its errors naming the option or the joint
    assert main(["sim", "walk", "--robot", "pa45-position", "--embedded-motion", "--speed", "0.3", "--duration", "1",
                 "--wave", "left_elbow=-1.0", "--out", str(tmp_path)]) == 2
    assert "JOINT=OFFSET,AMPLITUDE" in capsys.readouterr().err
    assert main(["sim", "stand", "--robot", "pa45-position", "--duration", "1", "--wave", "left_wing=0.1,0.1",
                 "--out", str(tmp_path)]) == 2
    assert "left_wing" in capsys.readouterr().err


# ---- flexible transmissions (actuators.transmission: flexible) -----------------------------------------------

def _flexible(flexible):
    def edit(data):
        data["actuators"] = {"transmission": "flexible", "flexible": flexible}
    return edit


def test_a_flexible_transmission_puts_a_rotor_and_a_spring_between_each_motor_and_its_link():
    r = load_robot("pa45-flexible")
    rigid = mujoco.MjModel.from_xml_string(load_robot("pa45").mjcf())
    m = mujoco.MjModel.from_xml_string(r.mjcf())
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")
    rid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee_rotor")
    aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "left_knee")
    assert m.nu == rigid.nu and m.ntendon == rigid.ntendon + m.nu
    assert m.actuator_trnid[aid][0] == rid  # the motor drives the rotor
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "enc_pos_left_knee_rotor")
    assert sid >= 0 and m.sensor_objid[sid] == rid  # the encoder is on the motor side
    rigid_knee = mujoco.mj_name2id(rigid, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")
    assert m.dof_armature[m.jnt_dofadr[rid]] == rigid.dof_armature[rigid.jnt_dofadr[rigid_knee]]
    assert m.dof_armature[m.jnt_dofadr[jid]] == 0.0
    assert np.allclose(m.jnt_axis[rid], m.jnt_axis[jid])
    # the spring: a deflection δ of the rotor gives −k δ on it and +k δ on its link
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stance"))
    assert d.qpos[m.jnt_qposadr[rid]] == pytest.approx(d.qpos[m.jnt_qposadr[jid]])
    d.qpos[m.jnt_qposadr[rid]] += 0.01
    mujoco.mj_forward(m, d)
    assert d.qfrc_passive[m.jnt_dofadr[jid]] == pytest.approx(100.0) and d.qfrc_passive[m.jnt_dofadr[rid]] == \
        pytest.approx(-100.0)  # 10 kN·m/rad × 0.01 rad
    # the light links (cranks) on their springs need physics steps shorter than the tick
    n = int(m.numeric_data[m.numeric_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, "poise_substeps")]])
    assert n > 1 and m.opt.timestep == pytest.approx(rigid.opt.timestep / n)
    robot = _core.MujocoRobot(_core.MujocoRobotOptions(xml=r.mjcf()))
    assert robot.substeps == n and robot.timestep == pytest.approx(rigid.opt.timestep)
    assert r.sim_timestep == pytest.approx(rigid.opt.timestep)
    # the control model keeps the rotor inertia (below the spring's mode the rotor moves with its link)
    assert r.armature() == load_robot("pa45").armature()


@pytest.mark.parametrize("inertia, stiffness, damping", [(0.04, 32000.0, 370.0), (0.02, 10000.0, 20.0),
                                                         (0.01, 0.0, 40.0), (0.04, 1e5, 0.0)])
def test_the_physics_step_keeps_each_explicit_mode_stable(inertia, stiffness, damping):
    # semi-implicit Euler (MuJoCo's Euler for the springs, their dampers and the servo's PD) on
    # I ẍ + c ẋ + s x = 0: bounded at the chosen step, divergent past (ω dt)² + 2 (c / I) dt = 4
    dt = stable_step(inertia, stiffness, damping)
    assert (stiffness / inertia) * dt ** 2 + 2.0 * damping / inertia * dt == pytest.approx(MAX_OMEGA_DT ** 2)

    def final_amplitude(h):  # from x = 1 rad, ẋ = 1 rad / h
        x, v = 1.0, 1.0 / h
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(5000):
                v = v + h * (-stiffness * x - damping * v) / inertia
                x = x + h * v
        return abs(x) + abs(v) * h

    assert final_amplitude(dt) <= 10.0
    a, b = stiffness / inertia, 2.0 * damping / inertia  # the Jury limit a h² + b h = 4, and 10 % past it
    limit = (-b + np.sqrt(b * b + 16.0 * a)) / (2.0 * a) if a > 0 else 4.0 / b
    beyond = final_amplitude(1.1 * limit)
    assert not np.isfinite(beyond) or beyond > 1e6


def test_a_position_servo_on_a_spring_shortens_the_physics_step():
    # the servo's damping on the light rotor is integrated explicitly too: pa45-harmonic (20 Hz servos on the
    # same springs as pa45-flexible's torque motors) needs shorter steps
    n = {name: _core.MujocoRobot(_core.MujocoRobotOptions(xml=load_robot(name).mjcf())).substeps
         for name in ("pa45-flexible", "pa45-harmonic")}
    assert n["pa45-harmonic"] > n["pa45-flexible"] > 1, n


def test_backlash_is_a_dead_band_of_the_spring(tmp_path):
    path = _copy_pa45(tmp_path, _flexible({"stiffness": 10000.0, "damping": 20.0, "backlash": 0.004}))
    m = mujoco.MjModel.from_xml_string(load_robot(path).mjcf())
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    rid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee_rotor")
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")
    for deflection, torque in ((0.0015, 0.0), (0.003, 10000.0 * 0.001)):
        d.qpos[m.jnt_qposadr[rid]] = d.qpos[m.jnt_qposadr[jid]] + deflection
        mujoco.mj_forward(m, d)
        assert d.qfrc_passive[m.jnt_dofadr[jid]] == pytest.approx(torque, abs=1e-9)


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.update(actuators={"transmission": "springy"}), ["actuators.transmission", "rigid or flexible"]),
    (_flexible({"damping": 20.0}), ["actuators.flexible.stiffness"]),
    (_flexible({"stiffness": -1.0, "damping": 20.0}), ["actuators.flexible.stiffness", "> 0"]),
    (_flexible({"stiffness": {"left_knee": 1e4}, "damping": 20.0}), ["actuators.flexible.stiffness",
                                                                     "no value for actuator"]),
    (_flexible({"stiffness": 1e9, "damping": 20.0}), ["actuators.flexible.stiffness", "physics steps"]),
    (_flexible({"stiffness": 1e4, "damping": 2000.0}), ["actuators.flexible.damping", "physics steps"]),
    (lambda d: d.update(actuators={"flexible": {"stiffness": 1e4}}), ["actuators.flexible", "transmission: rigid"]),
])
def test_a_bad_flexible_section_names_the_field(tmp_path, edit, words):
    path = _copy_pa45(tmp_path, edit)
    with pytest.raises(RobotFileError) as exc:
        load_robot(path).mjcf()
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_with_several_physics_steps_per_tick_the_imu_and_the_ft_report_the_ticks_mean():
    # a sample of the last physics step alone aliases the springs' and contacts' sub-millisecond ringing into
    # the 1 kHz frame (pa45-flexible's pitch estimate sat 0.15 deg off with it, its ZMP error 1.5 x the rigid
    # twin's along x): the sensors report their mean over the tick, as an anti-aliasing filter would
    robot, opts = make_robot(load_robot("pa45-flexible"), sensor_noise=False)
    n = robot.substeps
    assert n > 1
    rng = np.random.default_rng(3)
    qvel = rng.normal(0.0, 0.5, robot.nv)
    robot.set_state(robot.qpos(), qvel)
    m = mujoco.MjModel.from_xml_string(opts.xml)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = robot.qpos(), qvel
    mujoco.mj_forward(m, d)
    robot.step()  # nothing commanded: zero torque, as in the replica
    names = ["imu_gyro", "imu_accel", "left_ft_force", "left_ft_torque", "right_ft_force", "right_ft_torque"]
    adr = {s: m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, s)] for s in names}
    per_step = {s: [] for s in names}
    for _ in range(n):
        mujoco.mj_step2(m, d)
        mujoco.mj_step1(m, d)
        for s in names:
            per_step[s].append(d.sensordata[adr[s]: adr[s] + 3].copy())
    assert np.allclose(robot.qpos(), d.qpos)
    f = robot.read_sensors()
    read = {"imu_gyro": f.imu_gyro, "imu_accel": f.imu_accel, "left_ft_force": -f.foot_force[0],
            "left_ft_torque": -f.foot_torque[0], "right_ft_force": -f.foot_force[1],
            "right_ft_torque": -f.foot_torque[1]}
    for s in names:
        samples = np.array(per_step[s])
        assert np.allclose(read[s], samples.mean(axis=0), rtol=1e-9, atol=1e-9), s
    # the test can tell: the gyro moved within the tick
    assert np.abs(np.array(per_step["imu_gyro"])[-1] - f.imu_gyro).max() > 1e-4


def test_pa45_flexible_stands_and_walks():
    s = run_stand(3.0, robot="pa45-flexible").summary
    assert not s["fell"], s["fall_reason"]
    w = run_walk(0.3, 6.0, robot="pa45-flexible").summary
    assert not w["fell"], w["fall_reason"]


def test_position_servos_behind_springs_walk_on_the_torque_wbc():
    # pa45-harmonic: 20 Hz servos on the rotors of 10 kN*m/rad springs. The admittance's servo inverse adds the
    # spring's further deflection (tau_d - tau_now) / k; without it each tick only blended tau_d with the torque
    # of the moment (a hip at k_p = 2.2 k), and the walk fell at 3.97-4.43 s (seeds 1-4)
    w = run_walk(0.3, 10.0, robot="pa45-harmonic").summary
    assert not w["fell"], w["fall_reason"]


def test_the_controller_takes_the_springs_deflection_off_the_encoders():
    r = load_robot("pa45-flexible")
    cfg = r.balance_controller_config()
    assert np.allclose(cfg.transmission_stiffness, 10_000.0)  # the robot file's actuators.flexible.stiffness
    assert len(load_robot("pa45").balance_controller_config().transmission_stiffness) == 0
    # without it the link angles are the motors': the CoP wanders off the plan
    rigid_view = r.balance_controller_config()
    rigid_view.transmission_stiffness = np.zeros(len(rigid_view.actuator_names))
    on = run_walk(0.48, 8.0, robot=r, seed=1).summary
    off = run_walk(0.48, 8.0, robot=r, seed=1, config=rigid_view).summary
    assert not on["fell"] and not off["fell"]
    assert on["zmp_err_max_mm"][1] < 0.5 * off["zmp_err_max_mm"][1], (on["zmp_err_max_mm"], off["zmp_err_max_mm"])
    bad = r.balance_controller_config()
    bad.transmission_rate_cutoff = -1.0
    with pytest.raises(ValueError, match="transmission_rate_cutoff"):
        bad.validate()
    bad = r.balance_controller_config()
    bad.transmission_stiffness = np.ones(3)
    with pytest.raises(ValueError, match="transmission_stiffness has 3 values"):
        bad.validate()


def test_the_links_rates_are_the_encoders_less_the_deflections_rate():
    # the deflection changes with the stance leg's torques through each step: the encoders' (rotors') rates
    # alone are not the links' (measured over 60 s at 0.48 m/s, seeds 1-4: lateral ZMP error RMS 4.6 -> 4.0 mm)
    r = load_robot("pa45-flexible")
    assert r.balance_controller_config().transmission_rate_cutoff == 20.0
    encoders = r.balance_controller_config()
    encoders.transmission_rate_cutoff = 0.0
    on = run_walk(0.48, 8.0, robot=r, seed=1).summary
    off = run_walk(0.48, 8.0, robot=r, seed=1, config=encoders).summary
    assert not on["fell"] and not off["fell"]
    assert on["zmp_err_rms_mm"][1] < 0.9 * off["zmp_err_rms_mm"][1], (on["zmp_err_rms_mm"], off["zmp_err_rms_mm"])


# ---- the average ZMP model (MAHRU-R §IV-B), identified standing -----------------------------------------------

def test_the_average_zmp_model_of_the_rigid_robot_is_the_lipms():
    from poise.sim.zmp_model import identify_zmp_model
    r = identify_zmp_model("pa45", [0.4, 1.0], 0.01, "x", periods=2, sensor_noise=False)
    assert not any(row["fell"] for row in r["rows"])
    # eq. 18: the in-phase ZMP grows as 1 + ω²/ω_c² of the excitation
    assert r["rows"][1]["in_phase"] > 2.5 * r["rows"][0]["in_phase"]
    assert r["a"] == pytest.approx(1.0, abs=0.15)
    assert r["b_s2"] == pytest.approx(r["lipm"]["b_s2"], rel=0.2)


def test_zmp_model_cli_checks_its_arguments(tmp_path, capsys):
    assert main(["sim", "zmp-model", "--frequency", "1.0", "--out", str(tmp_path)]) == 2
    assert "at least two" in capsys.readouterr().err
    assert main(["sim", "zmp-model", "--amplitude", "0.5", "--out", str(tmp_path)]) == 2


def test_the_feedforward_zmp_compensator_moves_the_com_reference_by_its_model(tmp_path, capsys):
    off = run_walk(0.48, 4.0, robot="pa45-flexible", sensor_noise=False)
    on = run_walk(0.48, 4.0, robot="pa45-flexible", sensor_noise=False, zmp_model=(1.068, 0.0759, 1.028, 0.0821))
    assert not off.summary["fell"] and not on.summary["fell"]
    a = _core.closed_loop_log_arrays(off.log)
    b = _core.closed_loop_log_arrays(on.log)
    d = np.abs(np.asarray(b["com_ref"]) - np.asarray(a["com_ref"]))
    # the CoM reference differs by the effective pendulum's offset (millimetres), not more
    assert 0.5e-3 < d.max() < 0.03, d.max()
    # the robot file's walking.zmp_model and the CLI's --zmp-model; a bad one names the option
    assert main(["sim", "walk", "--robot", "pa45-flexible", "--speed", "0.3", "--duration", "1",
                 "--zmp-model", "1.0,0.08", "--out", str(tmp_path)]) == 2
    assert "--zmp-model" in capsys.readouterr().err
