"""A robot is data: `robot.yaml` beside a URDF (the control model) and optionally an MJCF (the simulation).

    robot = poise.load_robot("pa45")              # a built-in name, a robot.yaml, or its folder
    robot.control_model()                         # poise.RobotModel (Pinocchio, free flyer)
    robot.balance_controller_config(names)        # derived defaults + the file's `controller:` section

The file is validated when it is loaded: an error (RobotFileError, a ValueError)
names the file, the dotted field, the value and what was expected, and a joint
or frame the file names must exist in the URDF. The fields are documented in
`FIELDS` below (one line each, the reference page is generated from it).

Built-in robots live in `poise/robots/data/<name>/robot.yaml` and load through
this same path.
"""
from __future__ import annotations

import difflib
import math
import pathlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from .. import _core

DATA = pathlib.Path(__file__).parent / "data"
SIDES = ("left", "right")
LEG_JOINT_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee")
ANKLE_KINDS = tuple(_core.AnkleKind.__members__)  # the C++ WbcAnkle kinds: what robot.py maps kind to

#: Every field of robot.yaml: dotted name (`<side>` for left and right) → what it is.
FIELDS = {
    "name": "the robot's name (str)",
    "description": "one line about the robot (str, optional)",
    "urdf": "the control model, a URDF path relative to robot.yaml (str)",
    "mjcf": "the simulation model, an MJCF path relative to robot.yaml (str, optional); it must carry poise's "
            "simulation contract (sensors imu_gyro / imu_accel, <side>_ft_force / _torque, enc_pos_* / enc_vel_*, "
            "<side>_sole_geom, a floor geom)",
    "base": "the floating-base link of the URDF (its root) (str)",
    "torso": "the frame whose orientation the torso task holds (str, a URDF link)",
    "legs.<side>.hip_yaw": "hip yaw joint (str)",
    "legs.<side>.hip_roll": "hip roll joint (str)",
    "legs.<side>.hip_pitch": "hip pitch joint (str)",
    "legs.<side>.knee": "knee joint (str)",
    "legs.<side>.ankle.kind": "serial (two revolute joints actuated directly) or parallel (two motors through a "
                              "closed linkage; the URDF keeps the serial pitch / roll joints)",
    "legs.<side>.ankle.pitch": "ankle pitch joint of the URDF (str)",
    "legs.<side>.ankle.roll": "ankle roll joint of the URDF (str)",
    "legs.<side>.ankle.motors": "parallel: the two motors' actuator names [a, b] (poise names them "
                                "<side>_ankle_crank_a / _b)",
    "legs.<side>.ankle.motor_torque_max": "parallel: peak torque per motor [N·m], > 0",
    "legs.<side>.ankle.geometry": "parallel: the ParallelAnkle geometry in the shank frame at the ankle centre: "
                                  "chain_a / chain_b {axis_point, axis_dir, crank_zero_dir, crank_radius, rod_length, "
                                  "ball_point_foot} [m], roll_range / pitch_range / crank_range [rad]",
    "legs.<side>.sole.frame": "the sole frame (URDF link): on the sole's bottom plane, x forward, z up (str); or, "
                              "for a URDF without one, sole.link and sole.offset",
    "legs.<side>.sole.link": "the foot link the sole frame is fixed to, when the URDF has no sole frame (str)",
    "legs.<side>.sole.offset": "the sole frame's position in sole.link's frame [x, y, z] [m] (its axes are the "
                               "link's: x forward, z up at the stance)",
    "legs.<side>.sole.toe": "sole extent ahead of the sole frame [m], > 0",
    "legs.<side>.sole.heel": "sole extent behind the sole frame [m], > 0",
    "legs.<side>.sole.inner": "sole extent toward the other foot [m], > 0",
    "legs.<side>.sole.outer": "sole extent away from the other foot [m], > 0",
    "upper_body.joints": "controlled joints besides the legs (waist, arms) (list of str)",
    "upper_body.momentum": "momentum coordination's stage-3 joints (default: the hips' pitch and roll and the "
                           "upper-body joints that move at least 5 % of the robot's mass, but not a waist joint "
                           "that tilts the torso) (list of str)",
    "upper_body.arm_swing": "[left, right] shoulder pitch joints that swing against the legs while walking "
                            "(optional, list of 2 str)",
    "locked": "joints held fixed, at the stated angle: {joint: angle [rad]} (hands, head, grippers)",
    "actuators.order": "actuator names in bus order (default: the simulation model's order)",
    "actuators.drive": "how the drives take a command: torque (default: torque with an optional joint PD, MIT / "
                       "CiA 402 CST drives) or position (position servos with their own gains: the controller's "
                       "torques go through the admittance, controller.admittance)",
    "actuators.servo.bandwidth": "drive: position: the servos' position bandwidth [Hz], > 0: k_p = I ω², "
                                 "k_d = 2 ζ I ω on each actuator's joint-space inertia I at the stance",
    "actuators.servo.damping_ratio": "its damping ratio ζ (> 0, default 1)",
    "actuators.servo.kp": "drive: position: the servos' stiffness [N·m/rad], a number or {actuator: value}, over "
                          "the bandwidth's",
    "actuators.servo.kd": "drive: position: the servos' damping [N·m·s/rad], a number or {actuator: value}, over "
                          "the bandwidth's",
    "actuators.transmission": "rigid (default) or flexible: in simulation, a harmonic drive's compliance between "
                              "each motor (a rotor with the joint's armature, the encoder on it) and its link",
    "actuators.flexible.stiffness": "transmission: flexible: the spring [N·m/rad], a number or {actuator: value} "
                                    "(harmonic drives: 5–20 kN·m/rad)",
    "actuators.flexible.damping": "transmission: flexible: its damping [N·m·s/rad], a number or {actuator: value}",
    "actuators.flexible.backlash": "transmission: flexible: a dead band [rad] (default 0), a number or "
                                   "{actuator: value}",
    "stance.joints": "the nominal stance: {joint: angle [rad]}; joints not named stand at 0",
    "sensors.imu.gyro_bias_std": "the IMU's gyro bias after its turn-on calibration, one standard deviation "
                                 "[rad/s] (> 0; default 0.01, an uncalibrated MEMS gyro's): the estimator's prior "
                                 "on it (ekf.init_gyro_bias_std)",
    "sensors.imu.accel_bias_std": "the IMU's accelerometer bias after calibration, one standard deviation [m/s²] "
                                  "(> 0; default 0.05): the estimator's prior on it (ekf.init_accel_bias_std); a "
                                  "horizontal bias is not observable standing and reads as a tilt of b/g",
    "simulation.foot_friction": "sliding friction of the soles in simulation (> 0, default 1.0)",
    "simulation.joint_damping": "viscous damping of every actuated joint, at least [N·m·s/rad] (≥ 0, default 0: "
                                "the URDF's <dynamics damping>); only for a model built from the URDF",
    "simulation.joint_friction": "dry friction of every actuated joint, at least [N·m] (≥ 0, default 0)",
    "simulation.armature": "reflected rotor inertia [kg·m²]: a number for every actuated joint, or {joint: value} "
                           "(default 0); the control model uses the same",
    "simulation.settle_kp": "the joint PD [N·m/rad] that holds the stance while the contacts settle before the "
                            "controller starts, every joint (default: critically damped at "
                            "ClosedLoopSimulation.settle_bandwidth on each joint's inertia)",
    "simulation.settle_kd": "its damping [N·m·s/rad] (with settle_kp)",
    "simulation.meshdir": "the folder of the URDF's meshes, relative to robot.yaml (default: found from the mesh "
                          "paths)",
    "controller": "any subset of the controller configuration (the keys `poise export-config` writes), over the "
                  "defaults derived from the robot",
    "walking": "any subset of the walking parameters (poise.robots.defaults.WalkingParameters), over the "
               "defaults derived from the robot",
}


class RobotFileError(ValueError):
    """A robot file is invalid: the message names the file, the dotted field, the value and what was expected."""


@dataclass(frozen=True)
class Sole:
    frame: str
    toe: float
    heel: float
    inner: float
    outer: float
    link: str = ""          # set when poise adds the frame: the link it is fixed to ...
    offset: tuple = ()      # ... at this position in the link's frame [m] (the link's axes)

    @property
    def half_width(self) -> float:
        """The WBC's CoP box is symmetric about the sole frame: an asymmetric sole uses its smaller side."""
        return min(self.inner, self.outer)


@dataclass(frozen=True)
class Ankle:
    kind: str
    pitch: str
    roll: str
    motors: tuple = ()
    motor_torque_max: float = 0.0
    geometry: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Leg:
    side: str
    hip_yaw: str
    hip_roll: str
    hip_pitch: str
    knee: str
    ankle: Ankle
    sole: Sole

    @property
    def joints(self) -> tuple:
        """The chain from hip to ankle."""
        return (self.hip_yaw, self.hip_roll, self.hip_pitch, self.knee, self.ankle.pitch, self.ankle.roll)


class _Reader:
    """Typed access to a YAML mapping with errors that name the file and the dotted field."""

    def __init__(self, path: pathlib.Path):
        self.path = path

    def fail(self, dotted: str, value, expected: str):
        raise RobotFileError(f"{self.path}: {dotted} = {value!r}: expected {expected}")

    def mapping(self, data, dotted: str, known) -> dict:
        if data is None:
            data = {}
        if not isinstance(data, dict):
            self.fail(dotted, data, "a mapping")
        for key in data:
            if key not in known:
                close = difflib.get_close_matches(str(key), list(known), n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                where = f"{dotted}." if dotted else ""
                raise RobotFileError(f"{self.path}: {where}{key}: unknown field{hint}; valid: {', '.join(known)}")
        return data

    def string(self, data: dict, key: str, dotted: str, *, required: bool = True, default=None):
        if key not in data:
            if required:
                raise RobotFileError(f"{self.path}: {dotted}: missing (expected {FIELDS.get(_generic(dotted), 'a str')})")
            return default
        v = data[key]
        if not isinstance(v, str) or not v:
            self.fail(dotted, v, "a non-empty string")
        return v

    def number(self, data: dict, key: str, dotted: str, *, positive: bool = False, required: bool = True,
               default=None) -> float:
        if key not in data:
            if required:
                raise RobotFileError(f"{self.path}: {dotted}: missing (expected a number)")
            return default
        v = data[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(dotted, v, "a finite number")
        if positive and not v > 0:
            self.fail(dotted, v, "a number > 0")
        return float(v)

    def strings(self, data: dict, key: str, dotted: str, *, length=None, default=()) -> tuple:
        if key not in data:
            return tuple(default)
        v = data[key]
        if not isinstance(v, list) or not all(isinstance(s, str) and s for s in v) or (
                length is not None and len(v) != length):
            self.fail(dotted, v, f"a list of {length if length else 'any number of'} non-empty strings")
        return tuple(v)

    def angles(self, data: dict, key: str, dotted: str) -> dict:
        v = self.mapping(data.get(key, {}), dotted, data.get(key, {}) or {})
        out = {}
        for j, a in v.items():
            if isinstance(a, bool) or not isinstance(a, (int, float)) or not math.isfinite(a):
                self.fail(f"{dotted}.{j}", a, "an angle in rad (a finite number)")
            out[str(j)] = float(a)
        return out


def _generic(dotted: str) -> str:
    for s in SIDES:
        dotted = dotted.replace(f"legs.{s}.", "legs.<side>.")
    return dotted


@dataclass
class UrdfInfo:
    """What the loader checks names against: the URDF's links, joints (name → type, axis, limits)."""
    root: str
    links: set
    joints: dict

    @classmethod
    def parse(cls, text: str, origin: str) -> "UrdfInfo":
        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            raise RobotFileError(f"{origin}: not valid XML ({exc})") from None
        if root.tag != "robot":
            raise RobotFileError(f"{origin}: expected a <robot> URDF, got <{root.tag}>")
        links = {l.get("name") for l in root.findall("link")}
        joints, children = {}, set()
        for j in root.findall("joint"):
            lim = j.find("limit")
            axis = j.find("axis")
            joints[j.get("name")] = {
                "type": j.get("type"), "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
                "axis": [float(x) for x in (axis.get("xyz").split() if axis is not None else "1 0 0".split())],
                "effort": float(lim.get("effort", 0.0)) if lim is not None else 0.0,
                "velocity": float(lim.get("velocity", 0.0)) if lim is not None else 0.0,
                "lower": float(lim.get("lower", -math.pi)) if lim is not None else -math.pi,
                "upper": float(lim.get("upper", math.pi)) if lim is not None else math.pi}
            children.add(j.find("child").get("link"))
        roots = sorted(links - children)
        if len(roots) != 1:
            raise RobotFileError(f"{origin}: expected one root link, found {roots}")
        root = roots[0]
        # a vendor's "world" link on a floating joint: the free flyer is poise's, the child is the base
        below = [n for n, j in joints.items() if j["parent"] == root]
        floating = None
        if len(below) == 1 and joints[below[0]]["type"] == "floating":
            floating = below[0]
            root = joints[floating]["child"]
        info = cls(root, links, joints)
        info.floating_joint = floating
        return info

    floating_joint = None

    @property
    def movable(self) -> list:
        """Revolute / continuous / prismatic joints, in file order."""
        return [n for n, j in self.joints.items() if j["type"] in ("revolute", "continuous", "prismatic")]


KNOWN_TOP = ("name", "description", "urdf", "mjcf", "base", "torso", "legs", "upper_body", "locked", "actuators",
             "stance", "sensors", "simulation", "controller", "walking")


class RobotSpec:
    """A validated robot.yaml (plain data, no model built yet)."""

    def __init__(self, path: pathlib.Path, data: dict):
        r = _Reader(path)
        self.path = path
        self.folder = path.parent
        data = r.mapping(data, "", KNOWN_TOP)
        self.name = r.string(data, "name", "name")
        self.description = r.string(data, "description", "description", required=False, default="")
        self.urdf_path = self._file(r, data, "urdf", required=True)
        self.mjcf_path = self._file(r, data, "mjcf", required=False)
        self.urdf_text = self.urdf_path.read_text()
        self.mjcf_text = self.mjcf_path.read_text() if self.mjcf_path else None
        urdf = UrdfInfo.parse(self.urdf_text, str(self.urdf_path))
        self.urdf = urdf
        self.base = r.string(data, "base", "base")
        if self.base != urdf.root:
            r.fail("base", self.base, f"the URDF's root link ({urdf.root})")
        self.torso = r.string(data, "torso", "torso")
        self._link(r, "torso", self.torso)

        legs = r.mapping(data.get("legs"), "legs", SIDES)
        self.legs = {}
        for side in SIDES:
            if side not in legs:
                raise RobotFileError(f"{path}: legs.{side}: missing (expected the {side} leg's joints, ankle and sole)")
            self.legs[side] = self._leg(r, side, legs[side])

        ub = r.mapping(data.get("upper_body"), "upper_body", ("joints", "momentum", "arm_swing"))
        self.upper_body = r.strings(ub, "joints", "upper_body.joints")
        for i, j in enumerate(self.upper_body):
            self._joint(r, f"upper_body.joints[{i}]", j)
        leg_joints = [j for leg in self.legs.values() for j in leg.joints]
        self.momentum_joints = r.strings(ub, "momentum", "upper_body.momentum", default=())  # () : Robot derives
        for i, j in enumerate(self.momentum_joints):
            if j not in leg_joints and j not in self.upper_body:
                r.fail(f"upper_body.momentum[{i}]", j, "a leg or upper-body joint")
        self.arm_swing = r.strings(ub, "arm_swing", "upper_body.arm_swing", length=2)
        for i, j in enumerate(self.arm_swing):
            if j not in self.upper_body:
                r.fail(f"upper_body.arm_swing[{i}]", j, "an upper-body joint (upper_body.joints)")

        self.locked = r.angles(data, "locked", "locked")
        for j, a in self.locked.items():
            self._joint(r, f"locked.{j}", j)
            if j in leg_joints or j in self.upper_body:
                r.fail(f"locked.{j}", a, "a joint the controller does not use (it is a leg or upper-body joint)")
        controlled = set(leg_joints) | set(self.upper_body)
        for j in urdf.movable:
            if j not in controlled and j not in self.locked:
                raise RobotFileError(f"{path}: the URDF joint {j!r} is neither controlled (legs, upper_body.joints) "
                                     f"nor locked (locked: {{{j}: angle}}): expected every movable joint in one of them")

        act = r.mapping(data.get("actuators"), "actuators", ("order", "drive", "servo", "transmission", "flexible"))
        self.actuator_order = r.strings(act, "order", "actuators.order")
        self.drive = r.string(act, "drive", "actuators.drive", required=False, default="torque")
        if self.drive not in ("torque", "position"):
            r.fail("actuators.drive", self.drive, "torque or position")
        servo = r.mapping(act.get("servo"), "actuators.servo", ("bandwidth", "damping_ratio", "kp", "kd"))
        self.servo = None
        if self.drive == "position":
            self.servo = {"bandwidth": r.number(servo, "bandwidth", "actuators.servo.bandwidth", positive=True,
                                                required=False),
                          "damping_ratio": r.number(servo, "damping_ratio", "actuators.servo.damping_ratio",
                                                    positive=True, required=False, default=1.0)}
            for key in ("kp", "kd"):
                self.servo[key] = _per_actuator(r, servo.get(key), f"actuators.servo.{key}", strict=key == "kp")
            if self.servo["bandwidth"] is None and not isinstance(self.servo["kp"], float):
                r.fail("actuators.servo", servo, "bandwidth [Hz] or kp for every actuator with drive: position")
        elif servo:
            r.fail("actuators.servo", servo, "nothing with drive: torque (the servo's gains are a position drive's)")
        self.transmission = r.string(act, "transmission", "actuators.transmission", required=False, default="rigid")
        if self.transmission not in ("rigid", "flexible"):
            r.fail("actuators.transmission", self.transmission, "rigid or flexible")
        flex = r.mapping(act.get("flexible"), "actuators.flexible", ("stiffness", "damping", "backlash"))
        self.flexible = None
        if self.transmission == "flexible":
            self.flexible = {key: _per_actuator(r, flex.get(key), f"actuators.flexible.{key}", strict=key == "stiffness")
                             for key in ("stiffness", "damping", "backlash")}
            for key in ("stiffness", "damping"):
                if self.flexible[key] == {}:
                    r.fail(f"actuators.flexible.{key}", None, "a number or {actuator: value} with transmission: "
                                                            "flexible")
        elif flex:
            r.fail("actuators.flexible", flex, "nothing with transmission: rigid")

        st = r.mapping(data.get("stance"), "stance", ("joints",))
        self.stance = r.angles(st, "joints", "stance.joints")
        for j, a in self.stance.items():
            if j not in controlled:
                r.fail(f"stance.joints.{j}", a, "a controlled joint (legs, upper_body.joints)")
            lim = urdf.joints[j]
            if not lim["lower"] <= a <= lim["upper"]:
                r.fail(f"stance.joints.{j}", a, f"within the URDF's limits [{lim['lower']}, {lim['upper']}] rad")

        sensors = r.mapping(data.get("sensors"), "sensors", ("imu",))
        imu = r.mapping(sensors.get("imu"), "sensors.imu", ("gyro_bias_std", "accel_bias_std"))
        #: the IMU's calibrated bias spreads (sensors.imu), None where the file gives none (the default prior)
        self.imu_bias_std = {key: r.number(imu, key, f"sensors.imu.{key}", positive=True, required=False)
                             for key in ("gyro_bias_std", "accel_bias_std")}

        sim = r.mapping(data.get("simulation"), "simulation", ("foot_friction", "joint_damping", "joint_friction",
                                                                "armature", "meshdir", "settle_kp", "settle_kd"))
        self.foot_friction = r.number(sim, "foot_friction", "simulation.foot_friction", positive=True,
                                      required=False, default=1.0)
        self.simulation = {"foot_friction": self.foot_friction, "armature": 0.0}
        for key in ("joint_damping", "joint_friction"):
            v = r.number(sim, key, f"simulation.{key}", required=False, default=0.0)
            if v < 0:
                r.fail(f"simulation.{key}", v, "a number >= 0")
            self.simulation[key] = v
        self.simulation_armature = {}
        arm = sim.get("armature", 0.0)
        if isinstance(arm, dict):
            for j, v in arm.items():
                if j not in controlled:
                    r.fail(f"simulation.armature.{j}", v, "a controlled joint")
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0:
                    r.fail(f"simulation.armature.{j}", v, "a number >= 0 [kg·m²]")
                self.simulation_armature[str(j)] = float(v)
        elif isinstance(arm, bool) or not isinstance(arm, (int, float)) or not arm >= 0:
            r.fail("simulation.armature", arm, "a number >= 0 [kg·m²] or {joint: value}")
        else:
            self.simulation["armature"] = float(arm)
        self.settle_gains = None
        if "settle_kp" in sim or "settle_kd" in sim:
            kp = r.number(sim, "settle_kp", "simulation.settle_kp")
            kd = r.number(sim, "settle_kd", "simulation.settle_kd")
            if kp < 0 or kd < 0:
                r.fail("simulation.settle_kp", [kp, kd], "gains >= 0")
            self.settle_gains = (kp, kd)
        md = r.string(sim, "meshdir", "simulation.meshdir", required=False)
        self.meshdir = None
        if md is not None:
            self.meshdir = (self.folder / md).resolve()
            if not self.meshdir.is_dir():
                r.fail("simulation.meshdir", md, f"a folder relative to {self.folder}")
        self.controller = r.mapping(data.get("controller"), "controller", data.get("controller") or {})
        self.walking = r.mapping(data.get("walking"), "walking", data.get("walking") or {})
        self._reader = r

    # ---- pieces ---------------------------------------------------------------------------
    def _file(self, r: _Reader, data: dict, key: str, *, required: bool):
        name = r.string(data, key, key, required=required)
        if name is None:
            return None
        p = (self.folder / name).resolve()
        if not p.is_file():
            r.fail(key, name, f"a file relative to {self.folder} (not found: {p})")
        return p

    def _joint(self, r: _Reader, dotted: str, name: str):
        if name not in self.urdf.joints:
            close = difflib.get_close_matches(name, list(self.urdf.joints), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            r.fail(dotted, name, f"a joint of {self.urdf_path.name}{hint}")
        if self.urdf.joints[name]["type"] not in ("revolute", "continuous"):
            r.fail(dotted, name, f"a revolute joint (it is {self.urdf.joints[name]['type']})")

    def _link(self, r: _Reader, dotted: str, name: str):
        if name not in self.urdf.links:
            close = difflib.get_close_matches(name, list(self.urdf.links), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            r.fail(dotted, name, f"a link of {self.urdf_path.name}{hint}")

    def _leg(self, r: _Reader, side: str, data) -> Leg:
        p = f"legs.{side}"
        data = r.mapping(data, p, LEG_JOINT_ROLES + ("ankle", "sole"))
        names = {}
        for role in LEG_JOINT_ROLES:
            names[role] = r.string(data, role, f"{p}.{role}")
            self._joint(r, f"{p}.{role}", names[role])
        a = r.mapping(data.get("ankle"), f"{p}.ankle", ("kind", "pitch", "roll", "motors", "motor_torque_max",
                                                         "geometry"))
        kind = r.string(a, "kind", f"{p}.ankle.kind")
        if kind not in ANKLE_KINDS:
            r.fail(f"{p}.ankle.kind", kind, " or ".join(ANKLE_KINDS))
        pitch, roll = r.string(a, "pitch", f"{p}.ankle.pitch"), r.string(a, "roll", f"{p}.ankle.roll")
        self._joint(r, f"{p}.ankle.pitch", pitch)
        self._joint(r, f"{p}.ankle.roll", roll)
        if kind == "parallel":
            motors = r.strings(a, "motors", f"{p}.ankle.motors", length=2,
                               default=(f"{side}_ankle_crank_a", f"{side}_ankle_crank_b"))
            expected = (f"{side}_ankle_crank_a", f"{side}_ankle_crank_b")
            if motors != expected:
                r.fail(f"{p}.ankle.motors", list(motors), f"{list(expected)} (the controller's names for a parallel "
                                                          f"ankle's two motors)")
            tmax = r.number(a, "motor_torque_max", f"{p}.ankle.motor_torque_max", positive=True)
            if "geometry" not in a:
                raise RobotFileError(f"{self.path}: {p}.ankle.geometry: missing (a parallel ankle needs its linkage)")
            geometry = self._ankle_geometry(r, a["geometry"], f"{p}.ankle.geometry")
        else:
            for key in ("motors", "motor_torque_max", "geometry"):
                if key in a:
                    r.fail(f"{p}.ankle.{key}", a[key], "nothing: a serial ankle's joints are its actuators")
            motors, tmax, geometry = (), 0.0, {}
        s = r.mapping(data.get("sole"), f"{p}.sole", ("frame", "link", "offset", "toe", "heel", "inner", "outer"))
        dims = tuple(r.number(s, k, f"{p}.sole.{k}", positive=True) for k in ("toe", "heel", "inner", "outer"))
        if "frame" in s:
            if "link" in s or "offset" in s:
                r.fail(f"{p}.sole.link", s.get("link"), "nothing beside sole.frame (a frame, or a link and an offset)")
            frame = r.string(s, "frame", f"{p}.sole.frame")
            self._link(r, f"{p}.sole.frame", frame)
            sole = Sole(frame, *dims)
        else:
            link = r.string(s, "link", f"{p}.sole.link")
            self._link(r, f"{p}.sole.link", link)
            if "offset" not in s:
                raise RobotFileError(f"{self.path}: {p}.sole.offset: missing (expected [x, y, z] of the sole frame in "
                                     f"{link}'s frame [m])")
            offset = self._vector(r, s["offset"], f"{p}.sole.offset", 3)
            frame = f"{side}_sole"
            if frame in self.urdf.links:
                r.fail(f"{p}.sole.link", link, f"a sole given by its frame: the URDF has a link named {frame} already")
            sole = Sole(frame, *dims, link=link, offset=offset)
        return Leg(side, names["hip_yaw"], names["hip_roll"], names["hip_pitch"], names["knee"],
                   Ankle(kind, pitch, roll, tuple(motors), tmax, geometry), sole)

    def _ankle_geometry(self, r: _Reader, data, dotted: str) -> dict:
        chain_keys = ("axis_point", "axis_dir", "crank_zero_dir", "crank_radius", "rod_length", "ball_point_foot")
        data = r.mapping(data, dotted, ("chain_a", "chain_b", "roll_range", "pitch_range", "crank_range"))
        out = {}
        for c in ("chain_a", "chain_b"):
            ch = r.mapping(data.get(c), f"{dotted}.{c}", chain_keys)
            out[c] = {}
            for k in chain_keys:
                if k not in ch:
                    raise RobotFileError(f"{self.path}: {dotted}.{c}.{k}: missing")
                if k in ("crank_radius", "rod_length"):
                    out[c][k] = r.number(ch, k, f"{dotted}.{c}.{k}", positive=True)
                else:
                    out[c][k] = self._vector(r, ch[k], f"{dotted}.{c}.{k}", 3)
        for k in ("roll_range", "pitch_range", "crank_range"):
            if k not in data:
                raise RobotFileError(f"{self.path}: {dotted}.{k}: missing (expected [min, max] rad)")
            lo, hi = self._vector(r, data[k], f"{dotted}.{k}", 2)
            if not lo < hi:
                r.fail(f"{dotted}.{k}", data[k], "[min, max] with min < max")
            out[k] = (lo, hi)
        return out

    @staticmethod
    def _vector(r: _Reader, v, dotted: str, n: int) -> tuple:
        if not isinstance(v, list) or len(v) != n or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in v):
            r.fail(dotted, v, f"a list of {n} finite numbers")
        return tuple(float(x) for x in v)


def actuator_value(value, actuator: str):
    """A per-actuator field's value for `actuator`: the number itself, or the mapping's entry (None if absent)."""
    return value.get(actuator) if isinstance(value, dict) else value


def _per_actuator(r: _Reader, v, dotted: str, *, strict: bool):
    """A gain given as one number or {actuator: value} (> 0 if strict, else >= 0); {} when absent."""
    expected = "a number > 0" if strict else "a number >= 0"

    def ok(g):
        return not isinstance(g, bool) and isinstance(g, (int, float)) and math.isfinite(g) and (g > 0 if strict else g >= 0)

    if v is None:
        return {}
    if isinstance(v, dict):
        for a, g in v.items():
            if not ok(g):
                r.fail(f"{dotted}.{a}", g, expected)
        return {str(a): float(g) for a, g in v.items()}
    if not ok(v):
        r.fail(dotted, v, f"{expected} or {{actuator: value}}")
    return float(v)


def resolve_path(robot) -> pathlib.Path:
    """robot.yaml path of `robot`: a built-in name, a robot.yaml path, or the folder holding one."""
    p = pathlib.Path(robot)
    if p.is_dir():
        p = p / "robot.yaml"
    if p.is_file():
        return p.resolve()
    builtin = DATA / str(robot) / "robot.yaml"
    if builtin.is_file():
        return builtin
    names = ", ".join(builtin_names())
    raise RobotFileError(f"robot {robot!r}: not a robot.yaml, a folder holding one, or a built-in robot ({names})")


def builtin_names() -> list:
    return sorted(p.parent.name for p in DATA.glob("*/robot.yaml"))


def read_spec(robot) -> RobotSpec:
    """The validated RobotSpec of `robot` (see resolve_path)."""
    import yaml

    path = resolve_path(robot)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise RobotFileError(f"{path}: not valid YAML ({exc})") from None
    return RobotSpec(path, data)


def locked_urdf(spec: RobotSpec) -> str:
    """The control model's view of the URDF: a vendor's floating root joint removed (the free flyer is poise's),
    every locked joint fixed at its stated angle, and the sole frames poise adds (sole.link + sole.offset)."""
    added = [spec.legs[s].sole for s in SIDES if spec.legs[s].sole.link]
    if not spec.locked and not added and not spec.urdf.floating_joint:
        return spec.urdf_text
    root = ET.fromstring(spec.urdf_text)
    if spec.urdf.floating_joint:
        j = next(e for e in root.findall("joint") if e.get("name") == spec.urdf.floating_joint)
        parent = j.find("parent").get("link")
        root.remove(j)
        for link in root.findall("link"):
            if link.get("name") == parent:
                root.remove(link)
    for sole in added:
        ET.SubElement(root, "link", name=sole.frame)
        j = ET.SubElement(root, "joint", name=f"{sole.frame}_fixed", type="fixed")
        ET.SubElement(j, "parent", link=sole.link)
        ET.SubElement(j, "child", link=sole.frame)
        ET.SubElement(j, "origin", xyz=" ".join(f"{x:.17g}" for x in sole.offset), rpy="0 0 0")
    for j in root.findall("joint"):
        name = j.get("name")
        if name not in spec.locked:
            continue
        axis = np.array(spec.urdf.joints[name]["axis"], float)
        axis /= np.linalg.norm(axis)
        origin = j.find("origin")
        if origin is None:
            origin = ET.SubElement(j, "origin", xyz="0 0 0", rpy="0 0 0")
        rpy = [float(x) for x in origin.get("rpy", "0 0 0").split()]
        R = _rpy_matrix(rpy) @ _axis_angle(axis, spec.locked[name])
        origin.set("rpy", " ".join(f"{x:.17g}" for x in _matrix_rpy(R)))
        j.set("type", "fixed")
        for tag in ("axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
            for e in j.findall(tag):
                j.remove(e)
    return ET.tostring(root, encoding="unicode")


def _axis_angle(a, angle) -> np.ndarray:
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _rpy_matrix(rpy) -> np.ndarray:
    r, p, y = rpy
    Rx = _axis_angle(np.array([1.0, 0, 0]), r)
    Ry = _axis_angle(np.array([0, 1.0, 0]), p)
    Rz = _axis_angle(np.array([0, 0, 1.0]), y)
    return Rz @ Ry @ Rx


def _matrix_rpy(R) -> tuple:
    p = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(abs(R[2, 0]) - 1.0) < 1e-12:
        return 0.0, p, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])
