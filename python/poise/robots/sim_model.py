"""The simulation model of a robot given as a URDF: MuJoCo's URDF import (MjSpec) plus what poise's
simulation contract needs and a URDF lacks.

Added to the imported tree: a floating base, the floor, a box sole under each sole frame (the only geoms that
touch the floor by design: the feet's own collision shapes are switched off), an IMU site on the base, a 6-axis
F/T site on each sole, a torque motor per controlled joint (its limit from the URDF's effort, in bus order),
encoder sensors, ground-truth sensors, joint damping / armature / dry friction. Locked joints are fixed at their
angles (robot_file.locked_urdf). A mesh MuJoCo cannot read (anything but STL, OBJ, MSH) is dropped with a warning:
its link keeps its collision primitives and its inertia.

Not RT-safe (configure time). A parallel ankle's linkage is not built from a URDF: give such a robot its MJCF.
"""
from __future__ import annotations

import pathlib
import re
import warnings
import xml.etree.ElementTree as ET

import numpy as np

from .robot_file import SIDES, RobotFileError, locked_urdf

READABLE_MESHES = (".stl", ".obj", ".msh")
# The sole box's thickness per sole length, and its cap [m]: a plate under the sole frame, the F/T site on top.
SOLE_THICKNESS, SOLE_THICKNESS_MAX = 0.1, 0.02


def _mesh_files(root: ET.Element) -> list:
    return [m.get("filename", "") for m in root.iter("mesh")]


def _strip_unreadable_meshes(root: ET.Element, origin: str) -> list:
    """Removes <visual> / <collision> elements whose mesh MuJoCo cannot read; returns the dropped file names."""
    dropped = []
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in list(link.findall(tag)):
                mesh = el.find("geometry/mesh")
                if mesh is not None and pathlib.Path(mesh.get("filename", "")).suffix.lower() not in READABLE_MESHES:
                    dropped.append(mesh.get("filename"))
                    link.remove(el)
    if dropped:
        warnings.warn(f"{origin}: {len(dropped)} mesh(es) in a format MuJoCo cannot read (e.g. {dropped[0]}) "
                      f"dropped; their links keep their collision primitives and inertia", stacklevel=3)
    return dropped


def resolve_meshes(root: ET.Element, urdf_path: pathlib.Path, meshdir=None) -> None:
    """Rewrites every mesh filename to an absolute path: `package://` and relative paths are looked up under
    meshdir (robot.yaml simulation.meshdir), the URDF's folder and its parents. A mesh that is not found is
    dropped with its visual / collision element, with a warning."""
    bases = ([pathlib.Path(meshdir)] if meshdir else []) + [urdf_path.parent, *urdf_path.parents]
    missing = []
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in list(link.findall(tag)):
                mesh = el.find("geometry/mesh")
                if mesh is None:
                    continue
                name = re.sub(r"^(package|file)://", "", mesh.get("filename", ""))
                found = pathlib.Path(name) if pathlib.Path(name).is_absolute() and pathlib.Path(name).is_file() else None
                parts = pathlib.Path(name).parts
                for base in bases:
                    if found:
                        break
                    for k in range(len(parts)):
                        cand = base.joinpath(*parts[k:])
                        if cand.is_file():
                            found = cand
                            break
                if found is None:
                    missing.append(mesh.get("filename"))
                    link.remove(el)
                else:
                    mesh.set("filename", str(found.resolve()))
    if missing:
        warnings.warn(f"{urdf_path}: {len(missing)} mesh file(s) not found (e.g. {missing[0]}) and dropped; give "
                      f"simulation.meshdir", stacklevel=3)


def build_mjcf(robot) -> str:
    """MJCF text of `robot` (a poise.robots.Robot) built from its URDF (see the module doc)."""
    import mujoco

    spec = robot.spec
    root = ET.fromstring(locked_urdf(spec))
    _strip_unreadable_meshes(root, str(spec.urdf_path))
    resolve_meshes(root, spec.urdf_path, spec.meshdir)
    ext = ET.SubElement(root, "mujoco")
    # a massless moving link (a vendor's sensor or finger frame on a joint) gets a negligible mass
    ET.SubElement(ext, "compiler", balanceinertia="true", discardvisual="false", fusestatic="false",
                  strippath="false", boundmass="1e-6", boundinertia="1e-9")
    ms = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    ms.modelname = spec.name
    ms.option.timestep = 0.001
    ms.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    ms.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    ms.visual.global_.offwidth, ms.visual.global_.offheight = 1280, 720
    q = robot.quantities
    sim = spec.simulation
    world = ms.worldbody
    floor = world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 20, 0.1])
    floor.contype, floor.conaffinity = 1, 2
    floor.friction = [sim["foot_friction"], 0.005, 0.0001]
    world.add_light(pos=[0, -2, 3], dir=[0, 0.5, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    base = ms.body(spec.base)
    base.pos = [0.0, 0.0, q.base_height]
    base.add_freejoint(name="floating_base")
    base.add_site(name="imu", pos=[0, 0, 0], size=[0.005, 0.005, 0.005])
    # Every robot geom may touch the floor (a fall) but not the robot; the feet touch it through their soles only.
    foot_bodies = set()
    for s in SIDES:
        ankle = {spec.legs[s].ankle.roll, spec.legs[s].ankle.pitch}
        body = ms.body(spec.legs[s].sole.frame)
        while body is not None and body.name != spec.base and ankle:
            foot_bodies.add(body.name)
            ankle -= {j.name for j in body.joints}
            body = body.parent
        foot_bodies |= _subtree(ms, min(foot_bodies, key=lambda n: _depth(ms.body(n))))
    for g in ms.geoms:
        if g.name == "floor":
            continue
        if g.contype == 0 and g.conaffinity == 0:  # a visual geom stays visual
            continue
        if g.parent.name in foot_bodies:
            g.contype, g.conaffinity = 0, 0
        else:
            g.contype, g.conaffinity = 2, 1
    for s in SIDES:
        sole = spec.legs[s].sole
        body = ms.body(sole.frame)
        length = sole.toe + sole.heel
        t = min(SOLE_THICKNESS_MAX, SOLE_THICKNESS * length)
        inner_sign = -1.0 if s == "left" else 1.0  # the inner side is toward the other foot
        cy = 0.5 * (sole.inner - sole.outer) * inner_sign
        g = body.add_geom(name=f"{s}_sole_geom", type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[0.5 * length, 0.5 * (sole.inner + sole.outer), 0.5 * t],
                          pos=[0.5 * (sole.toe - sole.heel), cy, 0.5 * t], rgba=[0.2, 0.2, 0.2, 1])
        g.contype, g.conaffinity, g.priority = 2, 1, 1
        g.friction = [sim["foot_friction"], 0.005, 0.0001]
        body.add_site(name=f"{s}_ft", pos=[0, 0, t], size=[0.005, 0.005, 0.005])
    armature = spec.simulation_armature
    damping, friction = sim["joint_damping"], sim["joint_friction"]
    for name in robot.actuator_order():
        j = ms.joint(name)
        if j is None:
            raise RobotFileError(f"{spec.path}: actuators.order: {name!r} is not a joint of the simulation model")
        j.damping[0] = max(j.damping[0], damping)
        j.frictionloss = max(j.frictionloss, friction)
        j.armature = armature.get(name, sim["armature"])
        effort = spec.urdf.joints[name]["effort"]
        if not effort > 0:
            raise RobotFileError(f"{spec.urdf_path}: joint {name!r} has no effort limit: expected <limit effort=...> "
                                 f"> 0 (or actuators.order without it)")
        a = ms.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.gear[0] = 1.0
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [-effort, effort]
    sensors = [("imu_gyro", mujoco.mjtSensor.mjSENS_GYRO, mujoco.mjtObj.mjOBJ_SITE, "imu"),
               ("imu_accel", mujoco.mjtSensor.mjSENS_ACCELEROMETER, mujoco.mjtObj.mjOBJ_SITE, "imu"),
               ("truth_base_pos", mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtObj.mjOBJ_BODY, spec.base),
               ("truth_base_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT, mujoco.mjtObj.mjOBJ_BODY, spec.base),
               ("truth_base_linvel", mujoco.mjtSensor.mjSENS_FRAMELINVEL, mujoco.mjtObj.mjOBJ_BODY, spec.base),
               ("truth_base_angvel", mujoco.mjtSensor.mjSENS_FRAMEANGVEL, mujoco.mjtObj.mjOBJ_BODY, spec.base),
               ("truth_com", mujoco.mjtSensor.mjSENS_SUBTREECOM, mujoco.mjtObj.mjOBJ_BODY, spec.base)]
    for s in SIDES:
        sensors += [(f"{s}_ft_force", mujoco.mjtSensor.mjSENS_FORCE, mujoco.mjtObj.mjOBJ_SITE, f"{s}_ft"),
                    (f"{s}_ft_torque", mujoco.mjtSensor.mjSENS_TORQUE, mujoco.mjtObj.mjOBJ_SITE, f"{s}_ft")]
    for name in robot.actuator_order():
        sensors += [(f"enc_pos_{name}", mujoco.mjtSensor.mjSENS_JOINTPOS, mujoco.mjtObj.mjOBJ_JOINT, name),
                    (f"enc_vel_{name}", mujoco.mjtSensor.mjSENS_JOINTVEL, mujoco.mjtObj.mjOBJ_JOINT, name)]
    for name, kind, objtype, obj in sensors:
        ms.add_sensor(name=name, type=kind, objtype=objtype, objname=obj)
    # the stance as the keyframe MujocoRobot resets to: the base at its standing height, the joints at the stance
    m = ms.compile()
    qpos = np.array(m.qpos0)
    qpos[2] = q.base_height
    for jname, angle in spec.stance.items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, jname)
        qpos[m.jnt_qposadr[jid]] = angle
    ms.add_key(name="stance", qpos=qpos.tolist())
    ms.compile()
    return ms.to_xml()


def stance_mass_matrix(m) -> np.ndarray:
    """The joint-space inertia M (nv × nv) of the MjModel `m` at its keyframe `stance` (qpos0 without one)."""
    import mujoco

    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stance")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(m, d, key)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return M


def _depth(body) -> int:
    d = 0
    while body.parent is not None and body.name != "world":
        body, d = body.parent, d + 1
    return d


def _subtree(ms, name) -> set:
    """Names of the body `name` and every body below it."""
    out, todo = set(), [ms.body(name)]
    while todo:
        b = todo.pop()
        out.add(b.name)
        todo.extend(b.bodies)
    return out
