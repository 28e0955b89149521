"""A small kinematic-tree description, the one source of truth of a robot.

A robot is a tree of `Link`s joined by `Joint`s (hinge or fixed), plus loop
closures (`BallClosure`: two sites that must coincide) for closed chains. The
same tree is written as MuJoCo MJCF (`to_mjcf`) and, for the links flagged
`in_control_model`, as URDF for Pinocchio (`to_urdf`).

Conventions: SI units; every link frame is placed relative to its parent with
a translation only (all frames are aligned with the world when every joint is
at zero — the nominal stance), so a tree's zero configuration is also its
nominal pose. Inertia is given about the link's centre of mass in link axes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional
from xml.sax.saxutils import quoteattr

import numpy as np


def box_inertia(mass: float, size_xyz) -> np.ndarray:
    """Inertia tensor [kg·m²] of a solid box of full edge lengths size_xyz about its centre."""
    x, y, z = size_xyz
    return mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


def rod_inertia(mass: float, length: float, radius: float, axis) -> np.ndarray:
    """Inertia [kg·m²] of a solid cylinder of given length along unit `axis`, about its centre."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    i_axial = 0.5 * mass * radius**2
    i_perp = mass * (3.0 * radius**2 + length**2) / 12.0
    return i_perp * np.eye(3) + (i_axial - i_perp) * np.outer(a, a)


@dataclass
class Inertial:
    mass: float                       # [kg]
    com: np.ndarray                   # centre of mass in the link frame [m]
    inertia: np.ndarray               # 3×3 about the CoM, link axes [kg·m²]

    def __post_init__(self):
        self.com = np.asarray(self.com, dtype=float)
        self.inertia = np.asarray(self.inertia, dtype=float)


def combine_inertials(parts) -> Inertial:
    """Lump rigidly attached (mass, com, inertia) parts, all in one frame."""
    mass = sum(p.mass for p in parts)
    com = sum(p.mass * p.com for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - com
        inertia += p.inertia + p.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return Inertial(mass, com, inertia)


@dataclass
class Joint:
    """A hinge (or fixed) joint placing a child link in its parent."""
    name: str
    type: str = "hinge"               # "hinge" | "fixed"
    axis: tuple = (0.0, 0.0, 1.0)     # in the child frame (= parent axes at zero)
    range: tuple = (-np.pi, np.pi)    # [rad]
    effort: float = 0.0               # actuator peak torque [N·m]; 0 = passive
    velocity: float = 0.0             # actuator velocity limit [rad/s]
    armature: float = 0.0             # reflected rotor inertia [kg·m²]
    damping: float = 0.0              # viscous [N·m·s/rad] (simulation only)
    frictionloss: float = 0.0         # dry friction [N·m] (simulation only)
    encoder: bool = False             # has an encoder (jointpos/jointvel sensors)
    truth: bool = False               # ground-truth angle sensor (evaluation only)


@dataclass
class Geom:
    """Shape for MuJoCo: 'box' (size = half extents), 'capsule' (fromto, radius), 'sphere'."""
    type: str
    size: tuple = ()
    pos: tuple = (0.0, 0.0, 0.0)
    fromto: Optional[tuple] = None
    collide: bool = False             # collides with the floor
    friction: Optional[float] = None  # sliding friction coefficient
    name: Optional[str] = None
    rgba: str = "0.7 0.7 0.75 1"


@dataclass
class Link:
    name: str
    pos_in_parent: np.ndarray         # origin of this link's frame in the parent frame [m]
    inertial: Optional[Inertial]
    joint: Optional[Joint] = None     # joint to the parent (None: root)
    children: list = field(default_factory=list)
    geoms: list = field(default_factory=list)
    sites: dict = field(default_factory=dict)    # name → position in the link frame
    in_control_model: bool = True

    def add(self, child: "Link") -> "Link":
        self.children.append(child)
        return child

    def walk(self, origin=np.zeros(3)):
        """Yield (link, origin of its frame in the root frame at zero configuration)."""
        here = origin + np.asarray(self.pos_in_parent, dtype=float)
        yield self, here
        for c in self.children:
            yield from c.walk(here)


@dataclass
class BallClosure:
    """Loop closure: site_a (on one body) and site_b (on another) coincide."""
    name: str
    site_a: str
    site_b: str


@dataclass
class Sensor:
    type: str                         # MJCF sensor element name (gyro, force, jointpos, …)
    name: str
    target: str                       # site / joint / body name
    objtype: Optional[str] = None     # for frame sensors: "site", "body"
    noise: float = 0.0


@dataclass
class RobotTree:
    name: str
    root: Link
    closures: list = field(default_factory=list)
    sensors: list = field(default_factory=list)
    root_height: float = 1.0          # root origin above the ground at the nominal stance [m]
    timestep: float = 0.001

    def links(self):
        return [l for l, _ in self.root.walk()]

    def joints(self):
        return [l.joint for l in self.links() if l.joint is not None and l.joint.type == "hinge"]

    def mass(self, control_only: bool = False) -> float:
        return sum(l.inertial.mass for l in self.links()
                   if l.inertial is not None and (l.in_control_model or not control_only))

    def com_at_zero(self) -> np.ndarray:
        """Whole-body CoM at the zero configuration, in the root frame [m]."""
        m, s = 0.0, np.zeros(3)
        for l, o in self.root.walk():
            if l.inertial is not None:
                m += l.inertial.mass
                s += l.inertial.mass * (o + l.inertial.com)
        return s / m


# ----------------------------------------------------------------------------- writers

def _v(x) -> str:
    return " ".join(f"{float(c):.10g}" for c in np.atleast_1d(x))


def _fullinertia(i: np.ndarray) -> str:
    return _v([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])


def to_mjcf(tree: RobotTree, *, fixed_base: bool = False, floor_friction: float = 1.0) -> str:
    """MuJoCo XML of the whole tree (every link, closures as `connect` equalities)."""
    out = []
    w = out.append
    w(f'<mujoco model={quoteattr(tree.name)}>')
    w('  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>')
    # Solver options chosen for cost at equal physics (bench sim.mj_step; tests/python/test_sim_robot.py):
    #  * Euler, explicit in damping: the joint damping is far inside the explicit stability
    #    bound (at 1 ms max eig(h·M⁻¹·D) is of order 0.01 ≪ 2), so implicitfast's second
    #    factorization of M − h·∂f/∂v (damping only: the motors have no velocity terms) bought
    #    nothing but cost;
    #  * elliptic friction cones: the true Coulomb cone, and 3 rows per sole contact instead of
    #    the pyramid's 4;
    #  * no constraint islands: the robot is one kinematic tree, so it is always one island and
    #    the island search is pure overhead.
    w(f'  <option timestep="{tree.timestep:g}" integrator="Euler" cone="elliptic">')
    w('    <flag eulerdamp="disable" island="disable"/>')
    w('  </option>')
    w('  <size memory="20M"/>')
    w('  <visual><global offwidth="1280" offheight="720"/></visual>')
    w('  <default>')
    w('    <geom contype="2" conaffinity="1" condim="3"/>')
    w('    <equality solref="0.004 1" solimp="0.99 0.999 0.0001"/>')
    w('  </default>')
    w('  <asset>')
    w('    <texture name="grid" type="2d" builtin="checker" rgb1=".25 .3 .35" rgb2=".3 .35 .4" width="256" height="256"/>')
    w('    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>')
    w('  </asset>')
    w('  <worldbody>')
    w('    <light pos="0 -2 3" dir="0 0.5 -1" directional="true"/>')
    w(f'    <geom name="floor" type="plane" size="20 20 0.1" material="grid" contype="1" conaffinity="2" '
      f'friction="{floor_friction:g} 0.005 0.0001"/>')

    def body(link: Link, depth: int, is_root: bool):
        ind = "  " * depth
        pos = np.array([0.0, 0.0, tree.root_height]) if is_root else link.pos_in_parent
        w(f'{ind}<body name={quoteattr(link.name)} pos="{_v(pos)}">')
        if is_root and not fixed_base:
            w(f'{ind}  <freejoint name="floating_base"/>')
        j = link.joint
        if j is not None and j.type == "hinge":
            attrs = (f'name={quoteattr(j.name)} type="hinge" axis="{_v(j.axis)}" range="{_v(j.range)}" '
                     f'armature="{j.armature:.12g}" damping="{j.damping:g}" frictionloss="{j.frictionloss:g}"')
            w(f'{ind}  <joint {attrs}/>')
        if link.inertial is not None:
            w(f'{ind}  <inertial pos="{_v(link.inertial.com)}" mass="{link.inertial.mass:.10g}" '
              f'fullinertia="{_fullinertia(link.inertial.inertia)}"/>')
        for g in link.geoms:
            a = [f'type="{g.type}"', f'rgba="{g.rgba}"']
            if g.name:
                a.insert(0, f'name={quoteattr(g.name)}')
            if g.fromto is not None:
                a.append(f'fromto="{_v(g.fromto)}"')
            else:
                a.append(f'pos="{_v(g.pos)}"')
            a.append(f'size="{_v(g.size)}"')
            if g.collide:
                if g.friction is not None:
                    a.append(f'friction="{g.friction:g} 0.005 0.0001"')
            else:
                a.append('contype="0" conaffinity="0"')
            w(f'{ind}  <geom {" ".join(a)}/>')
        for sname, spos in link.sites.items():
            w(f'{ind}  <site name={quoteattr(sname)} pos="{_v(spos)}" size="0.005"/>')
        for c in link.children:
            body(c, depth + 1, False)
        w(f'{ind}</body>')

    body(tree.root, 2, True)
    w('  </worldbody>')
    if tree.closures:
        w('  <equality>')
        for c in tree.closures:
            w(f'    <connect name={quoteattr(c.name)} site1={quoteattr(c.site_a)} site2={quoteattr(c.site_b)}/>')
        w('  </equality>')
    actuated = [j for j in tree.joints() if j.effort > 0]
    if actuated:
        w('  <actuator>')
        for j in actuated:
            w(f'    <motor name={quoteattr(j.name)} joint={quoteattr(j.name)} ctrlrange="{-j.effort:g} {j.effort:g}"/>')
        w('  </actuator>')
    if tree.sensors:
        w('  <sensor>')
        for s in tree.sensors:
            noise = f' noise="{s.noise:g}"' if s.noise else ""
            if s.objtype is not None:
                w(f'    <{s.type} name={quoteattr(s.name)} objtype="{s.objtype}" objname={quoteattr(s.target)}{noise}/>')
            elif s.type in ("jointpos", "jointvel"):
                w(f'    <{s.type} name={quoteattr(s.name)} joint={quoteattr(s.target)}{noise}/>')
            elif s.type == "subtreecom":
                w(f'    <{s.type} name={quoteattr(s.name)} body={quoteattr(s.target)}/>')
            else:
                w(f'    <{s.type} name={quoteattr(s.name)} site={quoteattr(s.target)}{noise}/>')
        w('  </sensor>')
    w('</mujoco>')
    return "\n".join(out) + "\n"


def to_urdf(tree: RobotTree) -> str:
    """URDF of the control-model links (the root is the free-flyer body).

    Sites become massless links on fixed joints so that Pinocchio has a frame
    of the same name (e.g. the sole contact frames).
    """
    out = [f'<?xml version="1.0"?>', f'<robot name={quoteattr(tree.name)}>']
    w = out.append

    def link_xml(link: Link):
        w(f'  <link name={quoteattr(link.name)}>')
        if link.inertial is not None:
            i = link.inertial.inertia
            w(f'    <inertial><origin xyz="{_v(link.inertial.com)}" rpy="0 0 0"/><mass value="{link.inertial.mass:.10g}"/>'
              f'<inertia ixx="{i[0,0]:.10g}" ixy="{i[0,1]:.10g}" ixz="{i[0,2]:.10g}" iyy="{i[1,1]:.10g}" '
              f'iyz="{i[1,2]:.10g}" izz="{i[2,2]:.10g}"/></inertial>')
        w('  </link>')
        for sname, spos in link.sites.items():
            w(f'  <link name={quoteattr(sname)}/>')
            w(f'  <joint name={quoteattr(sname + "_fixed")} type="fixed"><parent link={quoteattr(link.name)}/>'
              f'<child link={quoteattr(sname)}/><origin xyz="{_v(spos)}" rpy="0 0 0"/></joint>')
        for c in link.children:
            if not c.in_control_model:
                continue
            j = c.joint
            jtype = "revolute" if j.type == "hinge" else "fixed"
            w(f'  <joint name={quoteattr(j.name)} type="{jtype}"><parent link={quoteattr(link.name)}/>'
              f'<child link={quoteattr(c.name)}/><origin xyz="{_v(c.pos_in_parent)}" rpy="0 0 0"/>')
            if jtype == "revolute":
                w(f'    <axis xyz="{_v(j.axis)}"/><limit lower="{j.range[0]:.10g}" upper="{j.range[1]:.10g}" '
                  f'effort="{j.effort:g}" velocity="{j.velocity:g}"/>')
            w('  </joint>')
            link_xml(c)

    link_xml(tree.root)
    w('</robot>')
    return "\n".join(out) + "\n"
