"""pa45: the three generated models agree with the specification and with each other."""
import math

import mujoco
import numpy as np
import pytest

import poise
import poise.kinematics  # noqa: F401  (poise.kinematics.kutzbach_grubler)
from poise.robots.ankle_rig import ClosedAnkleRig

DEG = math.pi / 180


@pytest.fixture(scope="module")
def pa45():
    return poise.robots.pa45_model.generate()


def load(pa45, ankle, **kw):
    m = mujoco.MjModel.from_xml_string(pa45.mjcf(ankle, **kw))
    return m, mujoco.MjData(m)


def name_ids(m, objtype):
    return {mujoco.mj_id2name(m, objtype, i) for i in range(getattr(m, {mujoco.mjtObj.mjOBJ_BODY: "nbody",
                                                                     mujoco.mjtObj.mjOBJ_JOINT: "njnt",
                                                                     mujoco.mjtObj.mjOBJ_SENSOR: "nsensor",
                                                                     mujoco.mjtObj.mjOBJ_ACTUATOR: "nu"}[objtype]))}


def test_mass_height_and_com_in_the_nominal_stance(pa45):
    assert abs(pa45.mass - 45.0) <= 0.02 * 45.0
    assert pa45.standing_height == pytest.approx(1.6, abs=0.01)
    for ankle in ("closed", "serial"):
        m, d = load(pa45, ankle)
        mujoco.mj_forward(m, d)
        assert m.body_subtreemass[0] == pytest.approx(pa45.mass, rel=1e-12)
        com = d.subtree_com[0]
        assert com[2] == pytest.approx(0.85, abs=1e-9)
        assert abs(com[1]) < 1e-9
        # top of the head at the standing height
        head = max(d.geom_xpos[g][2] + m.geom_size[g][0] for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE)
        assert head == pytest.approx(1.6, abs=0.01)


def test_feet_rest_flat_on_the_ground_at_zero_configuration(pa45):
    m, d = load(pa45, "closed")
    mujoco.mj_forward(m, d)
    p = pa45.params
    for side in ("left", "right"):
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{side}_sole_geom")
        bottom = d.geom_xpos[g][2] - m.geom_size[g][2]
        assert bottom == pytest.approx(0.0, abs=1e-9)
        assert 2 * m.geom_size[g][0] == pytest.approx(0.22) and 2 * m.geom_size[g][1] == pytest.approx(0.10)
        assert d.geom_xmat[g].reshape(3, 3) == pytest.approx(np.eye(3))
        # toe / heel distances from the ankle centre
        foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{side}_foot")
        ankle_x = d.xpos[foot][0]
        assert d.geom_xpos[g][0] + m.geom_size[g][0] - ankle_x == pytest.approx(p.toe_length)
        assert ankle_x - (d.geom_xpos[g][0] - m.geom_size[g][0]) == pytest.approx(p.heel_length)
        assert d.xpos[foot][2] == pytest.approx(p.ankle_height)
        assert m.geom_friction[g][0] == pytest.approx(p.foot_friction)
    m2, _ = load(poise.robots.pa45_model.generate(foot_friction=0.4), "closed")
    g = mujoco.mj_name2id(m2, mujoco.mjtObj.mjOBJ_GEOM, "left_sole_geom")
    assert m2.geom_friction[g][0] == pytest.approx(0.4)


def test_public_names_exist_in_both_variants(pa45):
    for ankle in ("closed", "serial"):
        m, _ = load(pa45, ankle)
        bodies = name_ids(m, mujoco.mjtObj.mjOBJ_BODY)
        joints = name_ids(m, mujoco.mjtObj.mjOBJ_JOINT)
        assert {"pelvis", "left_shank", "left_foot", "right_shank", "right_foot"} <= bodies
        assert {"left_ankle_pitch", "left_ankle_roll", "right_ankle_pitch", "right_ankle_roll"} <= joints
        cranks = {f"{s}_ankle_crank_{c}" for s in ("left", "right") for c in ("a", "b")}
        assert (cranks <= joints) == (ankle == "closed")
        assert not (cranks & joints) or ankle == "closed"


def test_actuators_sensors_and_limits(pa45):
    m, _ = load(pa45, "closed")
    act = name_ids(m, mujoco.mjtObj.mjOBJ_ACTUATOR)
    # the closed variant actuates the cranks, never the ankle angles
    assert "left_ankle_crank_a" in act and "left_ankle_pitch" not in act
    for j in ("left_hip_yaw", "left_hip_roll", "left_hip_pitch", "left_knee"):
        a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, j)
        assert m.actuator_ctrlrange[a] == pytest.approx([-150, 150])
    sensors = name_ids(m, mujoco.mjtObj.mjOBJ_SENSOR)
    assert {"imu_gyro", "imu_accel", "left_ft_force", "left_ft_torque", "right_ft_force", "right_ft_torque"} <= sensors
    assert {"enc_pos_left_ankle_crank_a", "enc_pos_left_ankle_crank_b"} <= sensors
    # encoders sit on the actuators (cranks); the ankle angles are ground truth only
    assert "enc_pos_left_ankle_pitch" not in sensors and "truth_pos_left_ankle_pitch" in sensors
    assert {"truth_base_pos", "truth_base_quat", "truth_base_linvel", "truth_com"} <= sensors
    lim = pa45.joint_limits("closed")
    assert lim["left_ankle_roll"]["range"] == pytest.approx((-40 * DEG, 40 * DEG))
    assert lim["left_ankle_pitch"]["range"] == pytest.approx((-40 * DEG, 20 * DEG))
    assert lim["left_ankle_crank_a"]["range"] == pytest.approx((-70 * DEG, 50 * DEG))
    for j, v in lim.items():
        assert v["effort"] == 0 or (v["velocity"] > 0 and m.dof_armature[m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]] > 0), j


def test_shank_mass_includes_ankle_actuators_and_linkage(pa45):
    ms, _ = load(pa45, "serial")
    mc, _ = load(pa45, "closed")
    bid = lambda m, n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
    # serial: linkage lumped into the shank; closed: shank + cranks + rods + crosses
    assert ms.body_mass[bid(ms, "left_shank")] == pytest.approx(2.8)
    linkage = ["left_ankle_crank_a_link", "left_ankle_crank_b_link", "left_ankle_rod_a_cross",
               "left_ankle_rod_b_cross", "left_ankle_rod_a", "left_ankle_rod_b"]
    assert mc.body_mass[bid(mc, "left_shank")] + sum(mc.body_mass[bid(mc, n)] for n in linkage) == pytest.approx(2.8)
    assert mc.body_subtreemass[bid(mc, "left_shank")] == pytest.approx(ms.body_subtreemass[bid(ms, "left_shank")])


def test_actuator_axes_are_not_coaxial(pa45):
    g = pa45.ankle_geometry("left")
    a, b = g.chain_a, g.chain_b
    axis_offset = np.cross(np.asarray(b.axis_point_shank) - np.asarray(a.axis_point_shank), np.asarray(a.axis_dir_shank))
    assert np.linalg.norm(axis_offset) > 0.01


def test_mobility_of_the_closed_ankle_is_two(pa45):
    """Kutzbach–Grübler F = 2, checked numerically: ankle DOFs minus the rank of the loop-closure Jacobian."""
    m, d = load(pa45, "closed", fixed_base=True)
    mujoco.mj_forward(m, d)
    for side in ("left", "right"):
        rows = []
        for c in ("a", "b"):
            s1 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_ankle_rod_{c}_end")
            s2 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_ankle_ball_{c}")
            J1, J2 = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, J1, None, s1)
            mujoco.mj_jacSite(m, d, J2, None, s2)
            rows.append(J1 - J2)
        J = np.vstack(rows)
        names = [f"{side}_ankle_{n}" for n in ("crank_a", "crank_b", "pitch", "roll", "rod_a_u1", "rod_a_u2", "rod_b_u1", "rod_b_u2")]
        cols = [m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names]
        # the closure involves only the ankle's own joints
        others = [k for k in range(m.nv) if k not in cols]
        assert np.abs(J[:, others]).max() < 1e-9
        rank = np.linalg.matrix_rank(J[:, cols], tol=1e-9)
        assert len(cols) - rank == 2
    assert poise.kinematics.kutzbach_grubler(6, 7, 8, [1, 1, 1, 1, 2, 2, 3, 3]) == 2


@pytest.mark.parametrize("side", ["left", "right"])
def test_parallel_ankle_agrees_with_the_simulated_linkage(pa45, side):
    """Cranks held at θ, linkage settled by MuJoCo: the foot's roll/pitch equal forward(θ) to 1e-3 rad."""
    ankle = poise.ParallelAnkle(pa45.ankle_geometry(side))
    rig = ClosedAnkleRig(pa45, side)
    g = pa45.ankle_geometry(side)
    worst = 0.0
    for roll in np.linspace(g.roll_min, g.roll_max, 5):
        for pitch in np.linspace(g.pitch_min, g.pitch_max, 4):
            theta = ankle.inverse(np.array([roll, pitch]))
            q_sim = rig.settle(theta)
            q_fk = ankle.forward(theta)
            worst = max(worst, float(np.abs(q_sim - q_fk).max()))
            assert rig.closure_violation() < 1e-4
    assert worst < 1e-3


def test_control_model_urdf_matches_the_serial_mjcf(pa45):
    model = pa45.control_model()
    assert model.mass == pytest.approx(pa45.mass, rel=1e-12)
    ms, _ = load(pa45, "serial")
    mujoco_joints = [mujoco.mj_id2name(ms, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(ms.njnt)
                     if ms.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert sorted(model.joint_names) == sorted(mujoco_joints)
    assert model.nv == ms.nv and model.nq == ms.nq
    for f in ("left_sole", "right_sole"):
        model.frame_id(f)


def test_bad_variant_and_parameter_are_rejected(pa45):
    with pytest.raises(ValueError, match="ankle='hybrid'"):
        pa45.mjcf("hybrid")
    with pytest.raises(ValueError, match="side='middle'"):
        pa45.ankle_geometry("middle")
    with pytest.raises(TypeError, match="foot_frict"):
        poise.robots.pa45_model.generate(foot_frict=0.3)
