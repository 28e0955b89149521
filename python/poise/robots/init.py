"""`poise robot init`: a first robot.yaml inferred from a vendor's URDF, every guessed field commented.

What it infers, at the URDF's zero configuration (links aligned as the vendor drew them):
* the base: the URDF's root (a floating root joint is poise's free flyer);
* the legs: the two chains from the base to the lowest leaf links; in each, the joints by their axis in the
  world (hip yaw ∥ z, hip roll ∥ x, hip pitch ∥ y, then the knee ∥ y, the ankle's pitch ∥ y and roll ∥ x);
  the side by the sign of y;
* the soles: the foot's collision shapes' lowest points (boxes, spheres, cylinders, capsules, meshes): the
  sole plane, its extents ahead, behind, inside and outside of the point below the ankle;
* the torso: the lowest link carrying both arms (the common ancestor of the upper body's branches);
* the upper body: every other movable joint whose subtree weighs at least LOCK_MASS of the robot; the rest
  (hands, fingers, head, sensors) locked at 0;
* the arm swing: each arm's first joint about y;
* the stance: the knees bent to STANCE_FLEXION with the hips and ankle pitches turning back half as much, so
  the feet stay flat under the hips.
Ankles are serial (a URDF holds no closed linkage); a parallel ankle needs its geometry and MJCF by hand.
"""
from __future__ import annotations

import math
import pathlib
import re

import numpy as np

#: Joints whose moving subtree is lighter than this share of the robot are locked (hands, head, sensors).
LOCK_MASS = 0.01
#: The stance's knee flexion [rad] (0: straight).
STANCE_FLEXION = math.radians(30.0)


class InitError(ValueError):
    """init could not infer a field: the message names it and what to give instead."""


def _axis_name(a) -> str:
    k = int(np.argmax(np.abs(a)))
    return "xyz"[k] if abs(a[k]) > 0.9 else "?"


def init_robot(urdf: str | pathlib.Path, out: str | pathlib.Path, *, mjcf: str | None = None, name: str | None = None) -> dict:
    """Writes out/robot.yaml for `urdf` (see the module doc); returns {"path", "guessed": [fields], "notes"}."""
    import mujoco
    import pinocchio as pin

    import xml.etree.ElementTree as ET

    from .robot_file import UrdfInfo

    urdf = pathlib.Path(urdf).resolve()
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    text = urdf.read_text()
    info = UrdfInfo.parse(text, str(urdf))
    root_xml = ET.fromstring(text)
    if info.floating_joint:
        j = next(e for e in root_xml.findall("joint") if e.get("name") == info.floating_joint)
        root_xml.remove(j)
        for link in root_xml.findall("link"):
            if link.get("name") == j.find("parent").get("link"):
                root_xml.remove(link)
    pm = pin.buildModelFromXML(ET.tostring(root_xml, encoding="unicode"), pin.JointModelFreeFlyer())
    pd = pm.createData()
    q0 = pin.neutral(pm)
    pin.forwardKinematics(pm, pd, q0)
    pin.updateFramePlacements(pm, pd)
    total = sum(i.mass for i in pm.inertias)
    guessed, notes = [], []

    # joint tree (Pinocchio joint ids; 1 = the free flyer)
    names = [pm.names[i] for i in range(2, pm.njoints)]
    parent = {pm.names[i]: pm.names[pm.parents[i]] for i in range(2, pm.njoints)}
    children = {n: [] for n in names}
    for n in names:
        if parent[n] in children:
            children[parent[n]].append(n)
    world_axis = {}
    for i in range(2, pm.njoints):
        n = pm.names[i]
        axis = np.array(info.joints[n]["axis"], float)
        world_axis[n] = pd.oMi[i].rotation @ (axis / np.linalg.norm(axis))
    subtree_mass = {}
    for i in range(pm.njoints - 1, 1, -1):
        n = pm.names[i]
        subtree_mass[n] = pm.inertias[i].mass + sum(subtree_mass[c] for c in children[n])

    # the feet: the two lowest leaf bodies (frames of type BODY), one on each side
    bodies = [f for f in pm.frames if f.type == pin.FrameType.BODY and f.name != "universe"]
    leaf_joints = [n for n in names if not children[n]]
    leaf_links = {}
    for f in bodies:
        jn = pm.names[f.parentJoint]
        if jn in leaf_joints or (jn in names and not children[jn]):
            leaf_links.setdefault(jn, f.name)
    z = {n: pd.oMi[pm.getJointId(n)].translation[2] for n in names}
    lowest = sorted(leaf_joints, key=lambda n: z[n])
    sides = {}
    for n in lowest:
        y = pd.oMi[pm.getJointId(n)].translation[1]
        side = "left" if y > 0 else "right"
        if side not in sides:
            sides[side] = n
        if len(sides) == 2:
            break
    if len(sides) != 2:
        raise InitError(f"{urdf}: legs: found no lowest leaf link on each side (y > 0, y < 0)")

    def chain(n):
        out = []
        while n in parent:
            out.append(n)
            n = parent[n]
        return out[::-1]

    legs = {}
    for side, foot_joint in sides.items():
        js = [j for j in chain(foot_joint) if info.joints[j]["type"] in ("revolute", "continuous")]
        if len(js) < 6:
            raise InitError(f"{urdf}: legs.{side}: the chain to the foot has {len(js)} revolute joints, expected at "
                            f"least 6 (hip yaw, roll, pitch, knee, ankle pitch, roll)")
        leg6 = js[-6:]
        ax = [_axis_name(world_axis[j]) for j in leg6]
        hips = dict(zip([ax[0], ax[1], ax[2]], leg6[:3]))
        if sorted(hips) != ["x", "y", "z"] or ax[3] != "y" or sorted(ax[4:]) != ["x", "y"]:
            raise InitError(f"{urdf}: legs.{side}: joints {leg6} have axes {ax}: expected the hip's three (x, y, z in any "
                            f"order), the knee about y, the ankle's pitch about y and roll about x")
        ankle = dict(zip(ax[4:], leg6[4:]))
        legs[side] = {"hip_yaw": hips["z"], "hip_roll": hips["x"], "hip_pitch": hips["y"], "knee": leg6[3],
                      "ankle_pitch": ankle["y"], "ankle_roll": ankle["x"], "chain": js}
    guessed.append("legs (joints by axis, side by y)")

    # soles from the foot's collision shapes, in the distal ankle joint's body
    xml_mj = _mujoco_urdf(root_xml, urdf)
    m = mujoco.MjModel.from_xml_string(xml_mj)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    soles = {}
    for side, leg in legs.items():
        distal = leg["chain"][-1]
        link = info.joints[distal]["child"]
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link)
        pts = _collision_points(m, d, _subtree_bodies(m, bid))
        if pts.size == 0:
            raise InitError(f"{urdf}: legs.{side}.sole: {link} has no collision shapes below it; give sole.link, "
                            f"sole.offset and the extents by hand")
        R, p = d.xmat[bid].reshape(3, 3), d.xpos[bid]
        local = (pts - p) @ R  # in the foot link's frame
        zmin = local[:, 2].min()
        bottom = local[local[:, 2] < zmin + 0.005]
        toe, heel = bottom[:, 0].max(), -bottom[:, 0].min()
        sgn = 1.0 if side == "left" else -1.0
        outer, inner = (sgn * bottom[:, 1]).max(), -(sgn * bottom[:, 1]).min()
        if min(toe, heel, inner, outer) <= 0:
            raise InitError(f"{urdf}: legs.{side}.sole: the foot's contact points (x {bottom[:, 0].min():.3f}.."
                            f"{bottom[:, 0].max():.3f}, y {bottom[:, 1].min():.3f}..{bottom[:, 1].max():.3f} m) do not "
                            f"surround the point below the ankle: give the sole by hand")
        soles[side] = {"link": link, "offset": [0.0, 0.0, round(float(zmin), 6)], "toe": round(float(toe), 6),
                       "heel": round(float(heel), 6), "inner": round(float(inner), 6), "outer": round(float(outer), 6)}
    guessed.append("legs.*.sole (the lowest collision points of each foot)")

    # upper body: the rest of the movable joints, the light ones locked
    leg_joints = {j for leg in legs.values() for j in leg["chain"]}
    upper, locked = [], {}
    for n in names:
        if n in leg_joints or info.joints[n]["type"] not in ("revolute", "continuous"):
            continue
        if subtree_mass[n] < LOCK_MASS * total:
            locked[n] = 0.0
        else:
            upper.append(n)
    if locked:
        guessed.append(f"locked ({len(locked)} joints lighter than {LOCK_MASS:.0%} of the robot, at 0)")
    # the arm swing: each arm's first joint about y (an arm: an upper-body branch well off the midline)
    arm_swing = []
    for side in ("left", "right"):
        cands = [n for n in upper if _axis_name(world_axis[n]) == "y" and
                 (pd.oMi[pm.getJointId(n)].translation[1] > 0) == (side == "left") and
                 abs(pd.oMi[pm.getJointId(n)].translation[1]) > 0.05]
        # a shoulder joint: at most one other arm joint between it and the torso
        off_midline = {n for n in upper if abs(pd.oMi[pm.getJointId(n)].translation[1]) > 0.05}
        cands = [n for n in cands if len([j for j in chain(n) if j in off_midline]) <= 2]
        cands.sort(key=lambda n: len(chain(n)))
        if cands:
            arm_swing.append(cands[0])
    if len(arm_swing) == 2:
        guessed.append("upper_body.arm_swing (each arm's first joint about y)")
    else:
        arm_swing = []
    # the torso: the body both arms branch from (each arm's first joint off the midline); without arms, the
    # common ancestor of the upper-body joints, else the base
    off_midline = [n for n in upper if abs(pd.oMi[pm.getJointId(n)].translation[1]) > 0.05]
    shoulders = []
    for side_sign in (1.0, -1.0):
        side_joints = [n for n in off_midline if np.sign(pd.oMi[pm.getJointId(n)].translation[1]) == side_sign]
        if side_joints:
            shoulders.append(min(side_joints, key=lambda n: len(chain(n))))
    torso = info.root
    branches = shoulders if len(shoulders) == 2 else upper
    if branches:
        paths = [chain(n) for n in branches]
        common = paths[0][:-1]
        for pth in paths[1:]:
            k = 0
            while k < min(len(common), len(pth)) and common[k] == pth[k]:
                k += 1
            common = common[:k]
        torso = info.joints[common[-1]]["child"] if common else info.root
    guessed.append("torso (the body the arms branch from)")

    # the stance: knee flexion STANCE_FLEXION, the hip and ankle pitch turning back half the change each
    stance = {}
    for side, leg in legs.items():
        hip = pd.oMi[pm.getJointId(leg["hip_pitch"])].translation
        knee = pd.oMi[pm.getJointId(leg["knee"])].translation
        ankle = pd.oMi[pm.getJointId(leg["ankle_pitch"])].translation
        ka = world_axis[leg["knee"]]
        # flexion turns the shank backward: the knee's positive direction is flexion if it moves the ankle to −x
        sign = -float(np.sign(np.cross(ka, ankle - knee)[0]))
        u, w = knee - hip, ankle - knee
        flex0 = sign * math.atan2(float(np.cross(u, w) @ ka), float(u @ w))
        dk = sign * max(0.0, STANCE_FLEXION - flex0)
        stance[leg["knee"]] = dk
        for j in (leg["hip_pitch"], leg["ankle_pitch"]):
            stance[j] = -0.5 * dk * float(np.sign(world_axis[j] @ ka))
        for j, a in list(stance.items()):
            lo, hi = info.joints[j]["lower"], info.joints[j]["upper"]
            if not lo <= a <= hi:
                raise InitError(f"{urdf}: stance.joints.{j} = {a:.3f}: outside its limits [{lo}, {hi}] rad; give the "
                                f"stance by hand")
    guessed.append(f"stance (knees at {math.degrees(STANCE_FLEXION):.0f}° of flexion, feet flat)")
    if any(info.joints[j]["effort"] <= 0 for leg in legs.values() for j in leg["chain"][-6:]) or \
            any(info.joints[j]["effort"] <= 0 for j in upper):
        notes.append("some controlled joints have no effort limit in the URDF: give actuators by hand")

    rel = pathlib.Path(_relpath(urdf, out))
    name = name or re.sub(r"[^A-Za-z0-9_-]+", "_", urdf.stem)
    lines = [f"# robot.yaml for {urdf.name}, written by `poise robot init` (every inferred field says so).",
             f"name: {name}", f"urdf: {rel.as_posix()}"]
    if mjcf:
        lines.append(f"mjcf: {pathlib.Path(_relpath(pathlib.Path(mjcf).resolve(), out)).as_posix()}")
    lines += [f"base: {info.root}  # inferred: the URDF's root", f"torso: {torso}  # inferred: the arms branch from it",
              "legs:  # inferred: joints by their axes, the side by y, soles from the feet's collision shapes"]
    for side in ("left", "right"):
        leg, sole = legs[side], soles[side]
        lines += [f"  {side}:", f"    hip_yaw: {leg['hip_yaw']}", f"    hip_roll: {leg['hip_roll']}",
                  f"    hip_pitch: {leg['hip_pitch']}", f"    knee: {leg['knee']}",
                  f"    ankle: {{kind: serial, pitch: {leg['ankle_pitch']}, roll: {leg['ankle_roll']}}}",
                  f"    sole: {{link: {sole['link']}, offset: {sole['offset']}, toe: {sole['toe']}, heel: {sole['heel']}, "
                  f"inner: {sole['inner']}, outer: {sole['outer']}}}"]
    lines += ["upper_body:  # inferred: the movable joints outside the legs that carry ≥ 1 % of the mass",
              f"  joints: [{', '.join(upper)}]"]
    if arm_swing:
        lines.append(f"  arm_swing: [{', '.join(arm_swing)}]  # inferred: each arm's first joint about y")
    if locked:
        lines.append("locked:  # inferred: joints too light to matter for balance, held at 0")
        lines += [f"  {j}: 0.0" for j in locked]
    lines += ["stance:  # inferred: knees bent, feet flat under the hips", "  joints:"]
    lines += [f"    {j}: {round(a, 6)}" for j, a in stance.items()]
    lines += ["controller: {}  # poise's defaults derived from the robot", "walking: {}"]
    path = out / "robot.yaml"
    path.write_text("\n".join(lines) + "\n")
    return {"path": str(path), "guessed": guessed, "notes": notes}


def _relpath(target: pathlib.Path, start: pathlib.Path) -> str:
    import os
    return os.path.relpath(target, start.resolve())


def _mujoco_urdf(root_xml, urdf: pathlib.Path) -> str:
    """The URDF with a compiler section so that MuJoCo finds its meshes and keeps every link as a body."""
    import copy
    import xml.etree.ElementTree as ET

    from .sim_model import _strip_unreadable_meshes, resolve_meshes

    r = copy.deepcopy(root_xml)
    _strip_unreadable_meshes(r, str(urdf))
    resolve_meshes(r, urdf)
    ext = ET.SubElement(r, "mujoco")
    ET.SubElement(ext, "compiler", fusestatic="false", discardvisual="true", strippath="false", boundmass="1e-6",
                  boundinertia="1e-9")  # massless links (fingers) only to find the feet
    return ET.tostring(r, encoding="unicode")


def _subtree_bodies(m, bid) -> list:
    return [b for b in range(m.nbody) if _is_below(m, b, bid)]


def _is_below(m, b, top) -> bool:
    while b > 0:
        if b == top:
            return True
        b = m.body_parentid[b]
    return False


def _collision_points(m, d, bodies) -> np.ndarray:
    """World points on the collision shapes of `bodies` (box corners, sphere / capsule bottoms, mesh vertices)."""
    import mujoco

    pts = []
    for g in range(m.ngeom):
        if m.geom_bodyid[g] not in bodies or (m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0):
            continue
        R, p, size, t = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], m.geom_size[g], m.geom_type[g]
        if t == mujoco.mjtGeom.mjGEOM_BOX:
            for sx in (-1, 1):
                for sy in (-1, 1):
                    for sz in (-1, 1):
                        pts.append(p + R @ (size * np.array([sx, sy, sz])))
        elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
            pts.append(p - np.array([0, 0, size[0]]))
        elif t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            for sz in (-1, 1):
                c = p + R @ np.array([0, 0, sz * size[1]])
                pts.append(c - np.array([0, 0, size[0]]))
        elif t == mujoco.mjtGeom.mjGEOM_MESH:
            mid = m.geom_dataid[g]
            a, n = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
            v = m.mesh_vert[a:a + n]
            pts.extend(p + v @ R.T)
    return np.array(pts) if pts else np.zeros((0, 3))
