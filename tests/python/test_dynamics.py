"""poise._core dynamics: cross-check against MuJoCo on pa45's serial MJCF, and
the Python bindings (errors, sizes, ZMP helpers, bench entry point).

Coordinate mapping Pinocchio → MuJoCo (free joint + hinges):
  Pinocchio  q = [p (3), quat x y z w (4), joints],  v = [R^T p_dot (3), omega_body (3), joints]
  MuJoCo     qpos = [p (3), quat w x y z (4), hinges], qvel = [p_dot world (3), omega_body (3), hinges]
so qvel = T v with T = blockdiag(R_world_base, I3, P), P the permutation of the
hinges (matched by name). Kinetic energy ½ qvelᵀ M_mj qvel = ½ vᵀ (Tᵀ M_mj T) v
gives M_pin = Tᵀ M_mj T. Power invariance gives τ_pin = Tᵀ τ_mj; with
qacc = T v̇ + Ṫ v, M_mj qacc + b_mj = τ_mj becomes
  M_pin v̇ + Tᵀ (b_mj + M_mj Ṫ v) = τ_pin   ⇒   nle_pin = Tᵀ (qfrc_bias + M_mj Ṫ v),
Ṙ = R [ω]× (ω in body axes) ⇒ Ṫ v = [R (ω × v_lin); 0; 0].
"""
from __future__ import annotations

import gc

import mujoco
import numpy as np
import pytest

import poise
import poise._bench
import poise._core as core

REL_TOL = 1e-6
N_STATES = 20
MAX_REL_ERR: dict = {}  # filled by the cross-check, printed by the summary test


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def robot():
    return poise.robots.pa45_model.generate()


@pytest.fixture(scope="module")
def model(robot):
    return robot.control_model()


@pytest.fixture(scope="module")
def mj(robot):
    m = mujoco.MjModel.from_xml_string(robot.mjcf(ankle="serial"))
    return m, mujoco.MjData(m)


def _quat_xyzw_to_R(qx, qy, qz, qw):
    return np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ])


class Mapping:
    """Pinocchio (q, v) ↔ MuJoCo (qpos, qvel) for the free joint + hinges, by joint name."""

    def __init__(self, model, m):
        assert m.nq == model.nq and m.nv == model.nv
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        assert len(free) == 1 and m.jnt_qposadr[free[0]] == 0 and m.jnt_dofadr[free[0]] == 0
        self.qpos_idx = np.empty(model.num_joints, dtype=int)  # hinge i of Pinocchio → qpos index
        self.dof_idx = np.empty(model.num_joints, dtype=int)   # hinge i of Pinocchio → qvel index
        for i, name in enumerate(model.joint_names):
            j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            assert j >= 0, f"joint {name!r} missing from the MJCF"
            assert m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
            self.qpos_idx[i] = m.jnt_qposadr[j]
            self.dof_idx[i] = m.jnt_dofadr[j]
        self.nv = model.nv

    def qpos(self, q):
        out = np.empty_like(q)
        out[0:3] = q[0:3]
        out[3:7] = [q[6], q[3], q[4], q[5]]  # w x y z
        out[self.qpos_idx] = q[7:]
        return out

    def T(self, q):
        T = np.zeros((self.nv, self.nv))
        T[0:3, 0:3] = _quat_xyzw_to_R(*q[3:7])
        T[3:6, 3:6] = np.eye(3)
        T[self.dof_idx, 6 + np.arange(self.nv - 6)] = 1.0
        return T

    def Tdot_v(self, q, v):
        out = np.zeros(self.nv)
        out[0:3] = _quat_xyzw_to_R(*q[3:7]) @ np.cross(v[3:6], v[0:3])
        return out


def random_state(model, rng):
    q = np.empty(model.nq)
    q[0:3] = rng.uniform(-0.5, 0.5, 3) + [0.0, 0.0, 0.8]
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo = np.maximum(model.joint_lower_limits, -np.pi)
    hi = np.minimum(model.joint_upper_limits, np.pi)
    q[7:] = rng.uniform(lo, hi)
    v = rng.uniform(-2.0, 2.0, model.nv)
    return q, v


def rel(a, b):
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


# --------------------------------------------------------------------------- MuJoCo cross-check
def test_total_mass_matches_mujoco(model, mj, robot):
    m, _ = mj
    err = abs(model.mass - mujoco.mj_getTotalmass(m)) / model.mass
    MAX_REL_ERR["mass"] = err
    assert err < REL_TOL
    assert abs(model.mass - robot.mass) < 1e-9


def test_mass_matrix_bias_com_match_mujoco_at_random_states(model, mj):
    m, d = mj
    mp = Mapping(model, m)
    dyn = core.FloatingBaseDynamics(model)
    rng = np.random.default_rng(1234)
    worst = {"com": 0.0, "mass_matrix": 0.0, "mass_matrix_elementwise": 0.0, "bias": 0.0, "gravity": 0.0,
             "com_velocity": 0.0, "linear_momentum": 0.0}
    M_mj = np.zeros((m.nv, m.nv))
    for _ in range(N_STATES):
        q, v = random_state(model, rng)
        T = mp.T(q)
        d.qpos[:] = mp.qpos(q)
        d.qvel[:] = T @ v
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_fullM(m, d, M_mj)
        dyn.update(q, v)

        # CoM: the world body's subtree CoM
        worst["com"] = max(worst["com"], rel(dyn.com_position(), d.subtree_com[0]))
        # M_pin = Tᵀ M_mj T
        M_ref = T.T @ M_mj @ T
        M = dyn.mass_matrix()
        worst["mass_matrix"] = max(worst["mass_matrix"], rel(M, M_ref))
        worst["mass_matrix_elementwise"] = max(worst["mass_matrix_elementwise"],
                                               float(np.max(np.abs(M - M_ref)) / np.max(np.abs(M_ref))))
        # nle_pin = Tᵀ (qfrc_bias + M_mj Ṫ v)
        nle_ref = T.T @ (d.qfrc_bias + M_mj @ mp.Tdot_v(q, v))
        worst["bias"] = max(worst["bias"], rel(dyn.nonlinear_effects(), nle_ref))
        # gravity alone: MuJoCo's bias at zero velocity
        d.qvel[:] = 0.0
        mujoco.mj_fwdVelocity(m, d)
        worst["gravity"] = max(worst["gravity"], rel(dyn.gravity_torque(), T.T @ d.qfrc_bias))
        # CoM velocity / linear momentum: MuJoCo's subtree linear momentum of the root body
        d.qvel[:] = T @ v
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_subtreeVel(m, d)
        root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
        worst["linear_momentum"] = max(worst["linear_momentum"],
                                       rel(dyn.centroidal_momentum()[0:3], d.subtree_linvel[root] * model.mass))
        worst["com_velocity"] = max(worst["com_velocity"], rel(dyn.com_velocity(), d.subtree_linvel[root]))
    MAX_REL_ERR.update(worst)
    for key, err in worst.items():
        assert err < REL_TOL, f"{key}: max relative error {err:.3e}"


def test_centroidal_angular_momentum_matches_mujoco(model, mj):
    """Angular momentum about the CoM vs MuJoCo's subtree angular momentum of the root body."""
    m, d = mj
    mp = Mapping(model, m)
    dyn = core.FloatingBaseDynamics(model)
    rng = np.random.default_rng(99)
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    worst = 0.0
    for _ in range(N_STATES):
        q, v = random_state(model, rng)
        d.qpos[:] = mp.qpos(q)
        d.qvel[:] = mp.T(q) @ v
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_subtreeVel(m, d)
        dyn.update(q, v)
        # subtree_angmom: angular momentum of the subtree about its own CoM (world axes). Rotor
        # (armature) inertia is not a body inertia in either model.
        worst = max(worst, rel(dyn.centroidal_momentum()[3:6], d.subtree_angmom[root]))
    MAX_REL_ERR["angular_momentum"] = worst
    assert worst < REL_TOL


def test_contact_frames_match_mujoco(model, mj):
    """Contact frame placements against the MuJoCo site or body of the same name."""
    m, d = mj
    mp = Mapping(model, m)
    dyn = core.FloatingBaseDynamics(model)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(5):
        q, v = random_state(model, rng)
        d.qpos[:] = mp.qpos(q)
        mujoco.mj_kinematics(m, d)
        dyn.update(q, v)
        for k, name in enumerate(model.contact_frames):
            sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
            bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
            if sid >= 0:
                p, R = d.site_xpos[sid], d.site_xmat[sid].reshape(3, 3)
            elif bid >= 0:
                p, R = d.xpos[bid], d.xmat[bid].reshape(3, 3)
            else:
                continue
            checked += 1
            np.testing.assert_allclose(dyn.contact_position(k), p, atol=1e-9)
            np.testing.assert_allclose(dyn.contact_rotation(k), R, atol=1e-9)
    assert checked == 5 * len(model.contact_frames), "the MJCF must name a site or body after each contact frame"


def test_report_max_relative_errors(capsys):
    """Prints the maxima gathered above (run with -s to see them)."""
    with capsys.disabled():
        print("\nMuJoCo cross-check, max relative error over", N_STATES, "random states:")
        for key, err in MAX_REL_ERR.items():
            print(f"  {key:26s} {err:.3e}")
    assert all(err < REL_TOL for err in MAX_REL_ERR.values())


# --------------------------------------------------------------------------- bindings: RobotModel
def test_robot_model_properties(model, robot):
    assert model.nq == 7 + model.num_joints and model.nv == 6 + model.num_joints
    assert set(model.joint_names) == set(robot.joint_names("serial"))
    assert model.contact_frames == ["left_sole", "right_sole"]
    assert model.frame_name(model.frame_id("left_sole")) == "left_sole"
    assert model.contact_frame_ids[0] == model.frame_id("left_sole")
    i = model.joint_index("left_knee")
    assert model.joint_names[i] == "left_knee"
    assert model.joint_armature[i] == pytest.approx(robot.armature()["left_knee"])
    q0 = model.neutral_configuration()
    assert q0.shape == (model.nq,) and q0[6] == 1.0 and np.count_nonzero(q0) == 1
    assert model.joint_lower_limits.shape == (model.num_joints,)
    assert np.all(model.joint_lower_limits < model.joint_upper_limits)
    assert "RobotModel" in repr(model)
    with pytest.raises(ValueError, match="no such joint"):
        model.joint_index("nope")
    with pytest.raises(ValueError, match="no such frame"):
        model.frame_id("nope")


def test_from_urdf_errors_name_the_field(robot):
    urdf = robot.urdf()
    with pytest.raises(ValueError, match=r"RobotModelOptions\.armature\['left_knee_x'\]: no such joint; joints are: "):
        core.RobotModel.from_urdf(urdf, armature={"left_knee_x": 0.1})
    with pytest.raises(ValueError, match=r"RobotModelOptions\.armature\['left_knee'\].*-0\.5"):
        core.RobotModel.from_urdf(urdf, armature={"left_knee": -0.5})
    with pytest.raises(ValueError, match=r"RobotModelOptions\.contact_frames\['left_toe'\]: no such frame"):
        core.RobotModel.from_urdf(urdf, contact_frames=["left_sole", "left_toe"])
    with pytest.raises(ValueError, match="urdf_xml"):
        core.RobotModel.from_urdf("definitely not a URDF")
    with pytest.raises(ValueError, match="urdf_xml"):
        core.RobotModel.from_urdf("<robot name='x'><link name='a'></robot>")
    plain = core.RobotModel.from_urdf(urdf)  # defaults: no armature, no contact frames
    assert plain.contact_frames == [] and np.all(plain.joint_armature == 0.0)


# --------------------------------------------------------------------------- bindings: dynamics
def test_dynamics_shapes_and_size_errors(model):
    dyn = core.FloatingBaseDynamics(model)
    nv = model.nv
    q, v = random_state(model, np.random.default_rng(0))
    dyn.update(q, v)
    assert dyn.mass_matrix().shape == (nv, nv)
    assert dyn.nonlinear_effects().shape == (nv,)
    assert dyn.gravity_torque().shape == (nv,)
    assert dyn.com_position().shape == (3,) and dyn.com_velocity().shape == (3,)
    assert dyn.com_jacobian().shape == (3, nv)
    assert dyn.centroidal_momentum_matrix().shape == (6, nv)
    assert dyn.centroidal_momentum().shape == (6,) and dyn.centroidal_momentum_bias().shape == (6,)
    assert dyn.contact_jacobian(1).shape == (6, nv) and dyn.contact_drift(1).shape == (6,)
    assert dyn.contact_position(0).shape == (3,) and dyn.contact_rotation(0).shape == (3, 3)
    fid = model.frame_id("left_sole")
    np.testing.assert_array_equal(dyn.frame_position(fid), dyn.contact_position(0))
    # accessors return copies
    M = dyn.mass_matrix()
    M[0, 0] = 1e9
    assert dyn.mass_matrix()[0, 0] != 1e9
    # lists are accepted
    dyn.update(list(q), list(v))

    with pytest.raises(ValueError, match=rf"q: expected shape \({model.nq},\), got \({model.nq - 1},\)"):
        dyn.update(q[:-1], v)
    with pytest.raises(ValueError, match=rf"v: expected shape \({nv},\)"):
        dyn.update(q, np.zeros((nv, 1)))
    bad = q.copy()
    bad[3:7] *= 2.0
    with pytest.raises(ValueError, match="normalised"):
        dyn.update(bad, v)
    with pytest.raises(IndexError, match="contact index 2 out of range"):
        dyn.contact_jacobian(2)
    with pytest.raises(IndexError):
        dyn.contact_position(-1)
    with pytest.raises(IndexError, match="frame id"):
        dyn.frame_position(model.num_frames)


def test_dynamics_physics_consistency(model):
    dyn = core.FloatingBaseDynamics(model)
    q, v = random_state(model, np.random.default_rng(3))
    dyn.update(q, v)
    M = dyn.mass_matrix()
    np.testing.assert_array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0
    A = dyn.centroidal_momentum_matrix()
    np.testing.assert_allclose(A @ v, dyn.centroidal_momentum(), atol=1e-10)
    np.testing.assert_allclose(dyn.com_jacobian() @ v, dyn.com_velocity(), atol=1e-10)
    np.testing.assert_allclose(A[0:3], model.mass * dyn.com_jacobian(), atol=1e-10)
    # the base block of M: total mass on the linear diagonal
    np.testing.assert_allclose(np.diag(M)[0:3], model.mass, rtol=1e-12)
    # update_centroidal agrees with update (to rounding: other Pinocchio algorithms)
    dyn2 = core.FloatingBaseDynamics(model)
    dyn2.update_centroidal(q, v)
    bias = dyn.centroidal_momentum_bias()
    np.testing.assert_allclose(dyn2.centroidal_momentum_bias(), bias, rtol=0, atol=1e-12 * max(1.0, np.linalg.norm(bias)))


def test_dynamics_keeps_model_alive(robot):
    m = robot.control_model()
    dyn = core.FloatingBaseDynamics(m)
    nq, nv = m.nq, m.nv
    del m
    gc.collect()
    q = np.zeros(nq)
    q[6] = 1.0
    dyn.update(q, np.zeros(nv))
    assert dyn.model.nq == nq
    assert dyn.mass_matrix().shape == (nv, nv)


# --------------------------------------------------------------------------- bindings: ZMP helpers
def test_zmp_from_wrenches():
    p = np.array([[0.1, 0.1, 0.0], [0.1, -0.1, 0.0]])
    f = np.array([[0.0, 0.0, 200.0], [0.0, 0.0, 200.0]])
    np.testing.assert_allclose(core.zmp_from_wrenches(p, f, np.zeros((2, 3))), [0.1, 0.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(core.zmp_from_wrenches(p, f), [0.1, 0.0, 0.0], atol=1e-14)  # torques=None
    # single force (with a tangential part) at a ground point: the ZMP is that point
    np.testing.assert_allclose(core.zmp_from_wrenches([[0.3, -0.2, 0.0]], [[5.0, -3.0, 400.0]], [[0, 0, 0]]),
                               [0.3, -0.2, 0.0], atol=1e-14)
    # plane z0
    out = core.zmp_from_wrenches([[0.3, -0.2, 0.05]], [[5.0, -3.0, 400.0]], None, z0=0.05)
    np.testing.assert_allclose(out, [0.3, -0.2, 0.05], atol=1e-14)
    # below the minimum normal force → None
    assert core.zmp_from_wrenches(p, f * 1e-3) is None
    assert core.zmp_from_wrenches(np.zeros((0, 3)), np.zeros((0, 3))) is None
    assert core.ZMP_MIN_NORMAL_FORCE == 1.0
    with pytest.raises(ValueError, match=r"forces: expected shape \(2, 3\), got \(1, 3\)"):
        core.zmp_from_wrenches(p, f[:1])
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\), got \(3,\)"):
        core.zmp_from_wrenches([0.0, 0.0, 0.0], f)
    with pytest.raises(ValueError, match=r"torques: expected shape \(2, 3\)"):
        core.zmp_from_wrenches(p, f, np.zeros((2, 2)))


def test_cop_from_sensor_wrench_and_moment_about_com():
    s = np.array([0.01, -0.005, 0.045])
    c = np.array([0.06, 0.02, 0.0])
    f = np.array([8.0, -5.0, 350.0])
    np.testing.assert_allclose(core.cop_from_sensor_wrench(s, f, np.cross(c - s, f)), c[:2], atol=1e-14)
    assert core.cop_from_sensor_wrench(s, [0.0, 0.0, 0.5], [0.0, 0.0, 0.0]) is None
    with pytest.raises(ValueError, match=r"torque: expected shape \(3,\), got \(2,\)"):
        core.cop_from_sensor_wrench(s, f, [0.0, 0.0])
    zmp, com, fv = np.array([0.05, -0.02, 0.0]), np.array([0.0, 0.0, 0.8]), np.array([10.0, 0.0, 441.0])
    np.testing.assert_allclose(core.moment_about_com(zmp, com, fv), np.cross(zmp - com, fv), atol=1e-14)
    with pytest.raises(ValueError, match=r"p_com: expected shape \(3,\)"):
        core.moment_about_com(zmp, com[:2], fv)


# --------------------------------------------------------------------------- bindings: bench
def test_bench_time_dynamics(model):
    for which in ("rnea", "crba", "centroidal", "update"):
        t = poise._bench.time_dynamics(model, which, 5, 2, 0)
        assert t.shape == (5,) and np.all(t > 0)
    with pytest.raises(ValueError, match="'rnea', 'crba', 'centroidal', 'update'"):
        poise._bench.time_dynamics(model, "aba", 5, 2, 0)
