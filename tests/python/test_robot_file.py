"""Robot files (poise.robots.robot_file / robot): loading, validation errors, derived defaults, built-in robots."""
import pathlib
import shutil

import numpy as np
import pytest
import yaml

import poise
from poise.robots import RobotFileError, load_robot, pa45_model
from poise.robots.robot_file import DATA

PA45 = DATA / "pa45"


def _copy_pa45(tmp_path, edit) -> pathlib.Path:
    """pa45's robot folder copied to tmp_path with `edit(data)` applied to its robot.yaml."""
    folder = tmp_path / "robot"
    shutil.copytree(PA45, folder)
    data = yaml.safe_load((folder / "robot.yaml").read_text())
    edit(data)
    (folder / "robot.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    return folder / "robot.yaml"


def _error(tmp_path, edit) -> str:
    path = _copy_pa45(tmp_path, edit)
    with pytest.raises(RobotFileError) as exc:
        r = load_robot(path)
        r.balance_controller_config()
        r.walking_parameters()
    return str(exc.value)


def test_pa45_is_a_robot_file_like_any_other():
    r = poise.robots.pa45()
    assert r is load_robot("pa45") and r.path == (PA45 / "robot.yaml").resolve()
    assert r.name == "pa45" and r.ankle_kinds == {"left": "parallel", "right": "parallel"}
    q = r.quantities
    assert q.mass == pytest.approx(45.0) and q.com_height == pytest.approx(0.85, abs=1e-6)
    assert q.leg_length == pytest.approx(0.72, abs=1e-6) and q.step_width == pytest.approx(0.18)
    assert r.standing_height == pytest.approx(1.6, abs=1e-3)


def test_built_in_model_files_are_the_generators():
    """The committed files of pa45 and its variants are what `python -m poise.robots.pa45_model` writes."""
    for name, files in pa45_model.model_files().items():
        for fname, text in files.items():
            assert (DATA / name / fname).read_text() == text, f"{name}/{fname}: regenerate with " \
                                                             f"python -m poise.robots.pa45_model"


def test_pa45_robot_file_geometry_matches_the_generator():
    r, desc = poise.robots.pa45(), pa45_model.generate()
    for side in ("left", "right"):
        a, b = r.ankle_geometry(side), desc.ankle_geometry(side)
        for c in ("chain_a", "chain_b"):
            ca, cb = getattr(a, c), getattr(b, c)
            for k in ("axis_point_shank", "axis_dir_shank", "crank_zero_dir_shank", "ball_point_foot"):
                np.testing.assert_array_equal(getattr(ca, k), getattr(cb, k))
            assert (ca.crank_radius, ca.rod_length) == (cb.crank_radius, cb.rod_length)
        assert (a.roll_min, a.roll_max, a.pitch_min, a.pitch_max, a.crank_min, a.crank_max) == \
               (b.roll_min, b.roll_max, b.pitch_min, b.pitch_max, b.crank_min, b.crank_max)
    ref = desc.armature()
    for j, v in r.armature().items():
        assert v == pytest.approx(ref[j], rel=1e-8), j


def test_pa45_controller_config_keeps_its_tuning():
    """The robot file's controller: section reproduces pa45's tuned configuration."""
    from poise.config import to_data

    new, old = to_data(poise.robots.pa45().balance_controller_config()), \
        to_data(pa45_model.generate().balance_controller_config())
    # the recovery step's defaults derive from the walking parameters (test_recovery_step); the generator has none
    new.pop("recovery_step"), old.pop("recovery_step")
    knees_new, knees_old = new["wbc"].pop("knees"), old["wbc"].pop("knees")
    for a, b in zip(knees_new, knees_old):  # measured on the URDF, written to 10 digits
        assert a["knee_joint"] == b["knee_joint"]
        for k in ("thigh_length", "shank_length", "flexion_at_zero"):
            assert a[k] == pytest.approx(b[k], abs=1e-9)
    assert new == old


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.pop("torso"), ["torso: missing"]),
    (lambda d: d.update(tosro="torso"), ["tosro: unknown field", "did you mean torso"]),
    (lambda d: d["legs"]["left"].update(knee="left_kne"), ["legs.left.knee = 'left_kne'", "a joint of pa45.urdf",
                                                           "did you mean left_knee"]),
    (lambda d: d["legs"]["right"]["ankle"].update(kind="spherical"), ["legs.right.ankle.kind = 'spherical'",
                                                                     "parallel or serial"]),
    (lambda d: d["legs"]["left"]["sole"].update(toe=-0.1), ["legs.left.sole.toe = -0.1", "> 0"]),
    (lambda d: d["legs"]["left"]["sole"].update(frame="left_soul"), ["legs.left.sole.frame = 'left_soul'",
                                                                      "a link of pa45.urdf"]),
    (lambda d: d["upper_body"]["joints"].remove("left_elbow"), ["'left_elbow' is neither controlled", "locked"]),
    (lambda d: d.update(locked={"left_knee": 0.1}), ["locked.left_knee", "a joint the controller does not use"]),
    (lambda d: d.update(stance={"joints": {"left_knee": 9.0}}), ["stance.joints.left_knee = 9.0", "URDF's limits"]),
    (lambda d: d.update(urdf="missing.urdf"), ["urdf = 'missing.urdf'", "not found"]),
    (lambda d: d["controller"]["wbc"].update(kp_comm=3.0), ["controller.wbc.kp_comm: unknown key",
                                                            "did you mean 'kp_com'"]),
    (lambda d: d["controller"]["wbc"].update(friction=-1.0), ["controller:", "friction"]),
    (lambda d: d["walking"].update(single_suport=0.3), ["walking.single_suport: unknown field",
                                                        "did you mean walking.single_support"]),
    (lambda d: d["walking"].update(arm_swing="big"), ["walking.arm_swing = 'big'", "a finite number"]),
    (lambda d: d["legs"]["left"]["ankle"]["geometry"]["chain_a"].update(crank_radius=0),
     ["legs.left.ankle.geometry.chain_a.crank_radius = 0", "> 0"]),
    (lambda d: d["sensors"]["imu"].update(gyro_bias_std=-0.01), ["sensors.imu.gyro_bias_std = -0.01", "> 0"]),
    (lambda d: d["sensors"]["imu"].update(accel_bias=0.01), ["sensors.imu.accel_bias: unknown field",
                                                            "did you mean accel_bias_std"]),
])
def test_a_bad_robot_file_names_the_file_the_field_the_value_and_what_was_expected(tmp_path, edit, words):
    msg = _error(tmp_path, edit)
    assert "robot.yaml" in msg
    for w in words:
        assert w in msg, msg


def test_a_serial_ankle_refuses_linkage_fields(tmp_path):
    def edit(d):
        d["legs"]["left"]["ankle"]["kind"] = "serial"
    msg = _error(tmp_path, edit)
    assert "legs.left.ankle.motors" in msg and "a serial ankle's joints are its actuators" in msg


def test_the_imus_bias_spreads_are_the_estimators_priors(tmp_path):
    assert poise.robots.pa45().spec.imu_bias_std == {"gyro_bias_std": 0.002, "accel_bias_std": 0.002}
    r = load_robot(_copy_pa45(tmp_path, lambda d: d["sensors"].update(imu={"accel_bias_std": 0.03})))
    e = r.balance_controller_config().ekf
    from poise import _core
    generic = _core.BalanceControllerConfig().ekf
    assert e.init_accel_bias_std == 0.03 and e.init_gyro_bias_std == generic.init_gyro_bias_std  # the other: generic


def test_unknown_robot_lists_the_built_in_ones():
    with pytest.raises(RobotFileError, match="built-in robot.*pa45"):
        load_robot("no_such_robot")


def test_locked_joints_become_fixed_in_the_control_model(tmp_path):
    def edit(d):
        d["upper_body"]["joints"].remove("left_elbow")
        d["upper_body"]["joints"].remove("right_elbow")
        d["locked"] = {"left_elbow": -0.5, "right_elbow": -0.5}
    r = load_robot(_copy_pa45(tmp_path, edit))
    names = list(r.control_model().joint_names)
    assert "left_elbow" not in names and len(names) == len(poise.robots.pa45().control_model().joint_names) - 2
    # the forearm hangs at the locked angle: the CoM moves forward with the elbows bent (−0.5 rad about +y)
    assert r.quantities.com_forward > poise.robots.pa45().quantities.com_forward + 1e-3


def test_defaults_are_derived_from_the_robot(tmp_path):
    """An empty controller: / walking: section gets poise's defaults, scaled by the robot's ω, leg and weight."""
    from poise.robots import defaults as dflt

    def edit(d):
        d["controller"], d["walking"] = {}, {}
    r = load_robot(_copy_pa45(tmp_path, edit))
    q = r.quantities
    c = r.balance_controller_config()
    assert c.wbc.kp_com == pytest.approx(dflt.COM_GAINS[0] * q.omega ** 2)
    assert c.wbc.kd_com == pytest.approx(dflt.COM_GAINS[1] * q.omega)
    assert c.wbc.max_normal_force == pytest.approx(dflt.MAX_NORMAL_FORCE * q.mass * q.gravity)
    w = r.walking_parameters()
    period = w.single_support + w.double_support
    assert period == pytest.approx(dflt.STEP_PERIOD * np.sqrt(q.leg_length / q.gravity))
    assert w.max_step_length == pytest.approx(dflt.MAX_STEP_LENGTH * q.leg_length)
    assert w.step_width == pytest.approx(q.step_width)
