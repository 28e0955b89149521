"""A perturbed robot: a robot file generated from a base robot whose simulation model (MJCF) differs from the
base's, while its control model (the URDF) and everything the controller derives from the file stay the base's.

That is the point of a robustness sweep: the controller runs on the model it was built for, the simulated robot
is heavier, lighter, slipperier or weaker than that model. The robot file written here (`robot.yaml` beside
`robot.xml`) is an ordinary robot file: `poise sim stand --robot FOLDER` replays a sweep's run on it.

Perturbations (each applied to the simulation model only):

    mass_scale          factor on the mass of the perturbed links; their rotational inertia scales with it
    com_offset          (x, y, z) [m] added to the perturbed links' centre of mass, in each link's frame
    inertia_scale       factor on the perturbed links' rotational inertia, beyond the mass scaling
    friction            sliding friction of the soles on the floor (the soles' contacts take it over the floor's)
    torque_limit_scale  factor on every actuator's torque limit (its control range and force range)
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pathlib
import tempfile
from dataclasses import asdict, dataclass

import numpy as np

from ..robots import Robot, load_robot
from ..robots.robot_file import SIDES


@dataclass(frozen=True)
class Perturbation:
    """How the simulated robot differs from its base. links: the MJCF bodies the mass, CoM and inertia
    perturbations apply to (empty: every body with mass)."""
    mass_scale: float = 1.0
    com_offset: tuple = (0.0, 0.0, 0.0)
    inertia_scale: float = 1.0
    friction: float | None = None          # None: the base's
    torque_limit_scale: float = 1.0
    links: tuple = ()

    def changes_inertials(self) -> bool:
        return self.mass_scale != 1.0 or any(c != 0.0 for c in self.com_offset) or self.inertia_scale != 1.0

    def is_identity(self, base: Robot) -> bool:
        """True if the perturbed robot would be the base robot itself."""
        same_friction = self.friction is None or self.friction == sole_friction(base)
        return not self.changes_inertials() and same_friction and self.torque_limit_scale == 1.0

    def key(self) -> str:
        """A short, stable name of the perturbation (the robot file's folder)."""
        text = json.dumps(asdict(self), sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()[:12]


def sole_friction(robot: Robot) -> float:
    """The sliding friction of the base's sole–floor contact: the left sole geom's (the simulation contract's
    `<side>_sole_geom`)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(robot.mjcf())
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "left_sole_geom")
    return float(m.geom_friction[g][0])


def massive_bodies(robot: Robot) -> list:
    """Names of the simulation model's bodies with mass (what `links` may name)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(robot.mjcf())
    return [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, m.nbody) if m.body_mass[b] > 0]


def perturbed_mjcf(base: Robot, p: Perturbation) -> str:
    """The base's simulation model (MJCF text) with the perturbation applied. The base's XML is edited in place
    (every other number keeps its digits); what it changes is written explicitly, from the values MuJoCo
    compiled (inertias computed from geoms, ranges set by default classes), at full precision."""
    import xml.etree.ElementTree as ET

    import mujoco

    root = ET.fromstring(base.mjcf())
    m = mujoco.MjModel.from_xml_string(base.mjcf())
    if p.changes_inertials():
        names = set(p.links) if p.links else set(massive_bodies(base))
        for compiler in root.iter("compiler"):  # "true" would ignore the explicit inertials written below
            if compiler.get("inertiafromgeom") == "true":
                compiler.set("inertiafromgeom", "auto")
        for body in root.iter("body"):
            name = body.get("name")
            b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name) if name in names else -1
            if b < 0:
                continue
            for old in body.findall("inertial"):
                body.remove(old)
            inertial = ET.Element("inertial", {
                "pos": _numbers(np.asarray(m.body_ipos[b]) + np.asarray(p.com_offset, float)),
                "quat": _numbers(m.body_iquat[b]),
                "mass": _numbers([m.body_mass[b] * p.mass_scale]),
                "diaginertia": _numbers(np.asarray(m.body_inertia[b]) * p.mass_scale * p.inertia_scale)})
            body.insert(0, inertial)
    if p.friction is not None:
        floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        soles = {f"{s}_sole_geom" for s in SIDES}
        for geom in root.iter("geom"):
            if geom.get("name") in soles:
                g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, geom.get("name"))
                friction = np.array(m.geom_friction[g])
                friction[0] = p.friction
                geom.set("friction", _numbers(friction))
                # the sole's friction decides its contacts with the floor
                geom.set("priority", str(max(int(m.geom_priority[g]), int(m.geom_priority[floor]) + 1)))
    if p.torque_limit_scale != 1.0:
        elements = [a for section in root.iter("actuator") for a in section]
        for i, a in enumerate(elements):  # compiled actuators are in document order
            if m.actuator_ctrllimited[i]:
                a.set("ctrllimited", "true")
                a.set("ctrlrange", _numbers(np.asarray(m.actuator_ctrlrange[i]) * p.torque_limit_scale))
            if m.actuator_forcelimited[i]:
                a.set("forcelimited", "true")
                a.set("forcerange", _numbers(np.asarray(m.actuator_forcerange[i]) * p.torque_limit_scale))
    text = ET.tostring(root, encoding="unicode")
    mujoco.MjModel.from_xml_string(text)  # still a valid model
    return text


def _numbers(values) -> str:
    """An MJCF number list at full precision (repr of each float)."""
    return " ".join(repr(float(v)) for v in values)


def write_robot_file(base: Robot, p: Perturbation, folder: pathlib.Path) -> pathlib.Path:
    """Writes folder/robot.yaml and folder/robot.xml: the base's robot file with the perturbed MJCF and the
    base's URDF (absolute paths, so the folder can live anywhere). Returns the robot.yaml path."""
    import yaml

    data = yaml.safe_load(base.path.read_text()) or {}
    data["name"] = f"{base.name}-{p.key()}"
    data["description"] = f"{base.name} perturbed in simulation only: " + json.dumps(asdict(p))
    data["urdf"] = str(base.spec.urdf_path)
    data["mjcf"] = "robot.xml"
    if base.spec.meshdir is not None:
        data.setdefault("simulation", {})["meshdir"] = str(base.spec.meshdir)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "robot.xml").write_text(perturbed_mjcf(base, p))
    header = (f"# Generated by poise sweep from {base.path}: the simulation model (robot.xml) is perturbed,\n"
              f"# the control model is the base's URDF. Do not edit: edit the sweep.\n")
    (folder / "robot.yaml").write_text(header + yaml.safe_dump(data, sort_keys=False))
    return folder / "robot.yaml"


def robot_for(base, p: Perturbation, root: pathlib.Path):
    """The robot a run simulates: the base itself when nothing is perturbed, else root/<key>/robot.yaml, written
    once (runs that share a perturbation share the file; concurrent writers race harmlessly: the first rename
    wins)."""
    base = load_robot(base)
    if p.is_identity(base):
        return base
    target = root / p.key()
    if not (target / "robot.yaml").is_file():
        root.mkdir(parents=True, exist_ok=True)
        tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{p.key()}-", dir=root))
        write_robot_file(base, p, tmp)
        try:
            os.rename(tmp, target)
        except OSError:  # another worker wrote it first
            for f in tmp.iterdir():
                f.unlink()
            tmp.rmdir()
    return load_robot(target / "robot.yaml")
