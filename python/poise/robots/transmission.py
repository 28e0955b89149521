"""A flexible transmission in the simulation model (a robot file's actuators.transmission: flexible): between
each motor and its link, a harmonic drive's compliance.

For every actuated joint J (its body B, B's parent P), the MJCF gains
  * a rotor: a body `J_rotor` on P at B's frame with a hinge `J_rotor` on J's axis, whose armature is J's
    reflected rotor inertia (moved from J: the link keeps none);
  * the spring-damper: a fixed tendon `J_transmission` = q_J − q_rotor with the configured stiffness and
    damping, rest length 0 and, with backlash b, a dead band [−b/2, b/2] (MuJoCo's two-sided spring length);
  * the motor on the rotor (the actuator keeps its name) and the encoders on the motor side: sensors
    enc_pos_J_rotor / enc_vel_J_rotor (MujocoRobot's contract names them after the actuator's joint).
The keyframe `stance` puts each rotor at its link's angle. The springs, their dampers and the servos are
integrated explicitly: the model's step becomes the tick / n, with n (the MJCF's numeric `poise_substeps`,
MujocoRobot's physics steps per tick) the least that keeps every rotor and every link stable with margin under
semi-implicit Euler (stable_step). Not RT-safe (configure time).
"""
from __future__ import annotations

import math

import numpy as np

from .robot_file import RobotFileError, actuator_value
from .sim_model import stance_mass_matrix

# A rotor is a body: its own mass and inertia are negligible beside its armature [kg], [kg·m²].
ROTOR_MASS, ROTOR_INERTIA = 1e-3, 1e-7
# Semi-implicit Euler on I ẍ + c ẋ + s x = 0 is stable while (ω dt)² + 2 (c / I) dt < 4 (ω² = s / I: the
# step's matrix has determinant 1 − (c / I) dt and trace 2 − (ω dt)² − (c / I) dt, Jury's test). The step keeps
# the left side at MAX_OMEGA_DT² (an undamped mode at ω·dt = 1.5).
MAX_OMEGA_DT = 1.5
MAX_SUBSTEPS = 20


def stable_step(inertia: float, stiffness: float, damping: float) -> float:
    """The longest explicit step [s] of a mode (inertia [kg·m²], stiffness [N·m/rad], damping [N·m·s/rad]) with
    (ω dt)² + 2 (c / I) dt = MAX_OMEGA_DT²; inf for a mode with neither."""
    margin = MAX_OMEGA_DT ** 2 * inertia
    if stiffness > 0.0:
        return (-damping + math.sqrt(damping * damping + stiffness * margin)) / stiffness
    return margin / (2.0 * damping) if damping > 0.0 else math.inf


def flexible_transmission(xml: str, flexible: dict, origin: str, servo_kp=None, servo_kd=None) -> str:
    """The MJCF `xml` with a flexible transmission on every actuator (see the module doc). flexible:
    {"stiffness": N·m/rad, "damping": N·m·s/rad, "backlash": rad}, each a number or {actuator: value}
    (stiffness and damping needed for every actuator). servo_kp, servo_kd: {actuator: N·m/rad},
    {actuator: N·m·s/rad} of position servos (their stiffness and damping on the rotor count in its mode).
    RobotFileError (naming `origin` and the field) when an actuated joint shares its body with another joint, has
    no rotor inertia, or its springs need more than MAX_SUBSTEPS physics steps per tick (the field, stiffness or
    damping, that sets it)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(xml)
    ms = mujoco.MjSpec.from_string(xml)
    dt = m.opt.timestep
    Minv = np.linalg.inv(stance_mass_matrix(m))
    step_min, stiffest, field_min = math.inf, "", "stiffness"
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stance")
    stance = np.array(m.key_qpos[key]) if key >= 0 else np.array(m.qpos0)
    old_qpos = {}
    for j in range(m.njnt):
        n = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
        width = {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)
        old_qpos[n] = stance[m.jnt_qposadr[j]: m.jnt_qposadr[j] + width]
    rotors = {}
    for a in ms.actuators:
        name, jname = a.name, a.target
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, jname)
        bid = m.jnt_bodyid[jid]
        if m.body_jntnum[bid] != 1:
            raise RobotFileError(f"{origin}: actuators.transmission: flexible: the joint {jname!r} of actuator "
                                 f"{name!r} shares its body with other joints: expected one joint per actuated body")
        k = actuator_value(flexible["stiffness"], name)
        d = actuator_value(flexible["damping"], name)
        b = actuator_value(flexible["backlash"], name) or 0.0
        for field, v in (("stiffness", k), ("damping", d)):
            if v is None:
                raise RobotFileError(f"{origin}: actuators.flexible.{field}: no value for actuator {name!r}")
        j = ms.joint(jname)
        inertia = float(j.armature[0] if np.ndim(j.armature) else j.armature)
        if not inertia > 0:
            raise RobotFileError(f"{origin}: actuators.transmission: flexible: joint {jname!r} has no rotor inertia "
                                 f"(armature 0): expected simulation.armature > 0 for it (the rotor's reflected "
                                 f"inertia)")
        # the rotor between its spring and its servo; the link on its spring with the rest of the robot free
        dof = m.jnt_dofadr[jid]
        link = max(1.0 / Minv[dof, dof] - inertia, ROTOR_INERTIA)
        # the rotor: its armature between the servo (kp, kd) and the spring-damper (k, d), the link held. The
        # link's damping is left out: its inertia here is the free joint's, and a link that closes a chain (an
        # ankle crank on its rod) moves with far more (pa45's cranks, counted so, would need 67 steps; they
        # run stable at 5)
        kp, kd = (servo_kp or {}).get(name, 0.0), (servo_kd or {}).get(name, 0.0)
        step = min(stable_step(inertia, k + kp, d + kd), stable_step(link, k, 0.0))
        if step < step_min:  # which field shortens it: the step on the stiffness alone says
            undamped = min(stable_step(inertia, k + kp, 0.0), stable_step(link, k, 0.0))
            step_min, stiffest = step, name
            field_min = "stiffness" if undamped < 1.2 * step else "damping"
        parent = ms.body(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.body_parentid[bid])))
        rotor = parent.add_body(name=f"{jname}_rotor", pos=m.body_pos[bid].tolist(), quat=m.body_quat[bid].tolist(),
                                mass=ROTOR_MASS, inertia=[ROTOR_INERTIA] * 3, ipos=[0.0, 0.0, 0.0])
        rotor.explicitinertial = True  # no geoms: the compiler must not derive its inertia from them
        rj = rotor.add_joint(name=f"{jname}_rotor", type=mujoco.mjtJoint.mjJNT_HINGE, axis=m.jnt_axis[jid].tolist(),
                             pos=m.jnt_pos[jid].tolist())
        rj.armature = inertia
        j.armature = 0.0
        a.target = f"{jname}_rotor"
        t = ms.add_tendon(name=f"{jname}_transmission")
        t.stiffness, t.damping = [float(k), 0.0, 0.0], [float(d), 0.0, 0.0]  # [linear, higher orders]
        t.springlength = [-0.5 * b, 0.5 * b]
        t.wrap_joint(jname, 1.0)
        t.wrap_joint(f"{jname}_rotor", -1.0)
        rotors[f"{jname}_rotor"] = jname
        for s in ms.sensors:
            for prefix in ("enc_pos_", "enc_vel_"):
                if s.name == prefix + jname:
                    s.name, s.objname = prefix + jname + "_rotor", f"{jname}_rotor"
    substeps = max(1, math.ceil(dt / step_min - 1e-9))
    if substeps > MAX_SUBSTEPS:
        raise RobotFileError(f"{origin}: actuators.flexible.{field_min}: the transmission of {stiffest!r} needs "
                             f"physics steps of {step_min:.2e} s to stay stable, {substeps} per {dt} s tick: "
                             f"expected at most {MAX_SUBSTEPS} (a softer or less damped spring, a slower servo or "
                             f"a larger rotor inertia)")
    ms.option.timestep = dt / substeps
    ms.add_numeric(name="poise_substeps", data=[float(substeps)])
    for k in list(ms.keys):
        ms.delete(k)
    m2 = ms.compile()
    qpos = np.array(m2.qpos0)
    for j in range(m2.njnt):
        n = mujoco.mj_id2name(m2, mujoco.mjtObj.mjOBJ_JOINT, j)
        src = old_qpos.get(rotors.get(n, n))
        if src is not None:
            qpos[m2.jnt_qposadr[j]: m2.jnt_qposadr[j] + len(src)] = src
    ms.add_key(name="stance", qpos=qpos.tolist())
    ms.compile()
    return ms.to_xml()
