"""The WBC holds the closed-chain pa45 up in MuJoCo (base state from the simulator
for now; the EKF replaces it in the composed controller).

Per tick: crank encoders → ParallelAnkle.forward → ankle (roll, pitch) and J_a;
WholeBodyQp → joint torques and the two ankle MOTOR torques J_aᵀ τ_ankle → the
crank actuators of the closed-chain model.
"""
import mujoco
import numpy as np
import pytest

import poise

SIDES = ("left", "right")


class ClosedLoop:
    def __init__(self):
        self.desc = poise.robots.pa45()
        self.model = self.desc.control_model()
        self.dyn = poise.FloatingBaseDynamics(self.model)
        self.config = self.desc.wbc_config()
        self.wbc = poise.WholeBodyQp(self.model, self.config)
        self.ankle = {s: poise.ParallelAnkle(self.desc.ankle_geometry(s)) for s in SIDES}
        self.m = mujoco.MjModel.from_xml_string(self.desc.mjcf())
        self.d = mujoco.MjData(self.m)
        mujoco.mj_forward(self.m, self.d)
        jid = lambda n: mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, n)
        self.names = self.model.joint_names
        self.serial = [n for n in self.names if "ankle" not in n]
        self.qadr = {n: self.m.jnt_qposadr[jid(n)] for n in self.serial}
        self.vadr = {n: self.m.jnt_dofadr[jid(n)] for n in self.serial}
        self.crank_q = {s: [self.m.jnt_qposadr[jid(f"{s}_ankle_crank_{c}")] for c in "ab"] for s in SIDES}
        self.crank_v = {s: [self.m.jnt_dofadr[jid(f"{s}_ankle_crank_{c}")] for c in "ab"] for s in SIDES}
        self.act = {mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_ACTUATOR, i): i for i in range(self.m.nu)}
        self.pelvis = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
        self.out = poise.WbcOutput()
        q, v, J = self.state()
        self.dyn.update(q, v)
        self.ref = poise.WbcReferences()
        self.ref.p_com = self.dyn.com_position()
        self.ref.q_posture = np.zeros(self.model.num_joints)
        self.ref.p_foot = [self.dyn.contact_position(0), self.dyn.contact_position(1)]
        self.ref.R_foot = [self.dyn.contact_rotation(0), self.dyn.contact_rotation(1)]
        self.max_motor_torque = 0.0

    def state(self):
        d, names = self.d, self.names
        q = self.model.neutral_configuration()
        v = np.zeros(self.model.nv)
        q[0:3] = d.qpos[0:3]
        w, x, y, z = d.qpos[3:7]
        q[3:7] = [x, y, z, w]
        R = d.xmat[self.pelvis].reshape(3, 3)
        v[0:3] = R.T @ d.qvel[0:3]   # MuJoCo: world linear velocity; Pinocchio: base frame
        v[3:6] = d.qvel[3:6]
        for n in self.serial:
            q[7 + names.index(n)] = d.qpos[self.qadr[n]]
            v[6 + names.index(n)] = d.qvel[self.vadr[n]]
        jac = []
        for s in SIDES:
            theta = d.qpos[self.crank_q[s]]
            q_ankle = self.ankle[s].forward(theta)
            J = self.ankle[s].jacobian(theta, q_ankle)
            q_dot = J @ d.qvel[self.crank_v[s]]
            for k, axis in enumerate(("roll", "pitch")):
                q[7 + names.index(f"{s}_ankle_{axis}")] = q_ankle[k]
                v[6 + names.index(f"{s}_ankle_{axis}")] = q_dot[k]
            jac.append(J)
        return q, v, jac

    def run(self, seconds, push_force_x=0.0, push_start=1.0, push_duration=0.1):
        failures = 0
        for k in range(int(seconds * 1000)):
            q, v, jac = self.state()
            self.dyn.update(q, v)
            status = self.wbc.solve(self.dyn, q, v, self.ref, jac, self.out)
            failures += status != poise.WbcStatus.ok
            for n in self.serial:
                self.d.ctrl[self.act[n]] = self.out.tau[self.names.index(n)]
            for i, s in enumerate(SIDES):
                motor = self.out.ankle_motor_torque[i]
                self.max_motor_torque = max(self.max_motor_torque, float(np.abs(motor).max()))
                for c, tau in zip("ab", motor):
                    self.d.ctrl[self.act[f"{s}_ankle_crank_{c}"]] = tau
            t = k / 1000
            self.d.xfrc_applied[self.pelvis, 0] = push_force_x if push_start <= t < push_start + push_duration else 0.0
            mujoco.mj_step(self.m, self.d)
        return failures


def test_stands_still_with_actuator_space_ankle_torques():
    loop = ClosedLoop()
    com0 = loop.d.subtree_com[0].copy()
    assert loop.run(2.0) == 0
    assert np.linalg.norm(loop.d.subtree_com[0] - com0) < 0.005
    assert loop.d.qpos[2] > 0.84
    # every ankle motor command stayed inside its own limit
    assert loop.max_motor_torque <= loop.config.ankles[0].motor_torque_max + 1e-9


def test_recovers_from_a_6_Ns_push_without_stepping():
    loop = ClosedLoop()
    feet0 = [loop.dyn.contact_position(k).copy() for k in range(2)]
    assert loop.run(2.5, push_force_x=60.0) == 0
    q, v, _ = loop.state()
    loop.dyn.update(q, v)
    assert np.linalg.norm(v[:3]) < 0.05                # at rest again
    assert loop.d.qpos[2] > 0.84
    for k in range(2):                                   # feet did not move
        assert np.linalg.norm(loop.dyn.contact_position(k) - feet0[k]) < 0.005
