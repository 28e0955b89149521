"""poise.MujocoRobot: the C++-stepped MuJoCo robot through the Python API
(shapes, options, the tick cycle, a short open-loop run). The physics and the
conventions are tested in C++ (tests/cpp/sim/mujoco_robot_test.cpp)."""
import numpy as np
import pytest

import poise
from poise import robots


@pytest.fixture(scope="module")
def desc():
    return robots.pa45()


@pytest.fixture()
def robot(desc):
    return poise.MujocoRobot(poise.MujocoRobotOptions(xml=desc.mjcf()))


def hold_command(robot, kp=800.0, kd=20.0):
    cmd = poise.ActuatorCommand(robot.num_actuators)
    cmd.kp = np.full(robot.num_actuators, kp)
    cmd.kd = np.full(robot.num_actuators, kd)
    return cmd  # position 0 = the nominal stance


def test_description_matches_the_mjcf(robot, desc):
    assert robot.num_actuators == 21
    assert robot.actuator_names == desc.actuated_joints()
    assert robot.ctrl_upper.shape == (21,)
    assert robot.timestep == pytest.approx(1e-3)
    assert robot.total_mass == pytest.approx(desc.mass)
    assert robot.qpos().shape == (robot.nq,)
    assert robot.qvel().shape == (robot.nv,)
    assert robot.base_position()[2] == pytest.approx(desc.root_height)
    np.testing.assert_allclose(robot.base_quaternion(), [1, 0, 0, 0])
    assert robot.base_rotation().shape == (3, 3)


def test_sensor_frame_shapes_and_sign_convention(robot):
    f = robot.read_sensors()
    assert isinstance(f, poise.SensorFrame)
    assert f.sequence == 1
    assert f.encoder_position.shape == (21,)
    assert f.encoder_velocity.shape == (21,)
    assert f.imu_gyro.shape == (3,) and f.imu_accel.shape == (3,)
    assert f.foot_force.shape == (2, 3) and f.foot_torque.shape == (2, 3)
    cmd = hold_command(robot)
    for _ in range(500):
        robot.read_sensors(f)  # fills in place
        robot.apply_command(cmd)
        robot.step()
    assert f.sequence == 501
    weight = (robot.total_mass - robot.sole_mass) * 9.81
    assert f.foot_force[:, 2].sum() == pytest.approx(weight, rel=0.02)
    assert (f.foot_force[:, 2] > 0).all()
    assert f.imu_accel[2] == pytest.approx(9.81, abs=0.1)


def test_command_is_clamped_and_sanitised(robot):
    cmd = poise.ActuatorCommand(robot.num_actuators)
    t = np.zeros(robot.num_actuators)
    t[0], t[1] = 1e6, np.nan
    cmd.torque = t
    robot.apply_command(cmd)
    u = robot.applied_control()
    assert u[0] == robot.ctrl_upper[0]
    assert u[1] == 0.0
    c = robot.counters()
    assert c["non_finite_components"] == 1 and c["commands"] == 1


def test_options_validation_names_the_field(desc):
    with pytest.raises(ValueError, match="latency_ticks"):
        poise.MujocoRobot(poise.MujocoRobotOptions(xml=desc.mjcf(), latency_ticks=-2))
    with pytest.raises(ValueError, match="ft_force_noise"):
        poise.MujocoRobotOptions(xml="x", ft_force_noise=-1.0).validate()
    with pytest.raises(RuntimeError, match="MJCF"):
        poise.MujocoRobot(poise.MujocoRobotOptions(xml="<mujoco><bogus/></mujoco>"))


def test_latency_and_noise_options(desc):
    o = poise.MujocoRobotOptions(xml=desc.mjcf(), latency_ticks=2, gyro_noise=0.01, seed=7)
    a, b = poise.MujocoRobot(o), poise.MujocoRobot(o)
    np.testing.assert_array_equal(a.read_sensors().imu_gyro, b.read_sensors().imu_gyro)
    cmd = poise.ActuatorCommand(a.num_actuators)
    cmd.torque = np.full(a.num_actuators, 1.0)
    a.apply_command(cmd)
    assert np.all(a.applied_control() == 0.0)
    a.step(2)
    assert np.all(a.applied_control() == 1.0)
    assert a.counters()["latency_buffer_slots"] == 3


def test_open_loop_run_push_and_fall(robot):
    cmd = hold_command(robot)
    seconds = robot.run_open_loop(1000, cmd)
    assert seconds > 0
    assert robot.time == pytest.approx(1.0)
    assert robot.counters()["steps"] == 1000
    c = robot.contacts()
    assert c["left_sole_on_floor"] and c["right_sole_on_floor"] and not c["non_foot_floor_contact"]
    robot.apply_external_force("pelvis", np.array([150.0, 0, 0]))
    robot.run_open_loop(100, cmd)
    assert robot.base_linear_velocity()[0] > 0.0
    assert robot.com_velocity().shape == (3,)
    robot.apply_external_force("pelvis", np.zeros(3), np.zeros(3))
    assert robot.ankle_angles("left").shape == (2,)
    with pytest.raises(ValueError, match="side"):
        robot.ankle_angles("middle")
    # zero torque: it falls, and something other than the soles hits the floor
    robot.reset()
    assert robot.time == 0.0
    robot.run_open_loop(2000, poise.ActuatorCommand(robot.num_actuators))
    assert robot.contacts()["non_foot_floor_contact"]


def test_ankle_loop_closures_hold_under_a_push(robot, desc):
    """The four ankle `connect` closures stay closed (sites < 0.25 mm apart) while the
    PD-held robot settles, takes a 15 N·s pelvis push and recovers; ~0.085 mm measured."""
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_string(desc.mjcf())
    d = mujoco.MjData(m)
    closures = [(m.eq_obj1id[e], m.eq_obj2id[e]) for e in range(m.neq) if m.eq_type[e] == mujoco.mjtEq.mjEQ_CONNECT]
    assert len(closures) == 4

    def violation():
        d.qpos[:] = robot.qpos()
        mujoco.mj_kinematics(m, d)
        return max(np.linalg.norm(d.site_xpos[a] - d.site_xpos[b]) for a, b in closures)

    cmd = hold_command(robot)
    worst = 0.0
    for k in range(2000):
        robot.apply_external_force("pelvis", np.array([150.0 if 500 <= k < 600 else 0.0, 0.0, 0.0]))
        robot.apply_command(cmd)
        robot.step()
        worst = max(worst, violation())
    c = robot.contacts()
    assert c["left_sole_on_floor"] and c["right_sole_on_floor"] and not c["non_foot_floor_contact"]
    assert worst < 2.5e-4
