"""The arm: pybullet_data's xArm6, scaled, with a parallel two-finger gripper or a rake mount.

The URDF is generated from `xarm/xarm6_robot.urdf`: every length scaled by `scale` (so the
reach is about 0.7 m * scale), masses by scale^3 and inertias by scale^5, mesh paths made
absolute. Its collision meshes are convex pieces (one `o` group of an OBJ file each) whose
faces name every vertex about six times; pybullet builds each piece's convex hull from every
vertex its faces name, repeats included, and that hull computation was most of the robot's
load time. So the generated URDF names compact copies (`compact_obj`): the same vertices, each
named once, hence the same hulls (their vertices may be stored in another order, which can
change which of two equally far vertices a contact query returns). The xArm gripper of
pybullet_data is a six-joint four-bar linkage held together by
mimic joints, which pybullet does not simulate; it is replaced by a parallel gripper of two
prismatic fingers of the same size class (opening 0.13 m). A `tcp` link sits between the
fingertips (or at the flange, for the rake robot): it is the point the motor programs aim.
Frame: the robot frame of docs/SPEC.md section 2 (base at the origin, x forward, z up), metres.
"""

from __future__ import annotations

import functools
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data

from meansend.world.palette import ROBOT, rgba

FINGER_TRAVEL = 0.065  # metres per finger: the gap opens to 0.13 m
FINGER_LENGTH = 0.07
PALM_HEIGHT = 0.04
ARM_JOINTS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")


_TINY_INERTIAL = ('<inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" '
                  'iyz="0" izz="1e-7"/></inertial>')


def _scale_xyz(element: ET.Element, scale: float) -> None:
    if element is not None and "xyz" in element.attrib:
        xyz = [float(v) * scale for v in element.attrib["xyz"].split()]
        element.set("xyz", " ".join(f"{v:.6g}" for v in xyz))


def _gripper_xml(colour: str, visual: bool) -> str:
    def link(name, size, xyz, mass):
        geometry = f'<geometry><box size="{size}"/></geometry><origin xyz="{xyz}" rpy="0 0 0"/>'
        vis = (f'<visual>{geometry}<material name="robot"><color rgba="{colour}"/></material>'
               "</visual>") if visual else ""
        return (f'<link name="{name}"><inertial><origin xyz="{xyz}" rpy="0 0 0"/>'
                f'<mass value="{mass}"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0"'
                f' izz="1e-4"/></inertial><collision>{geometry}</collision>{vis}</link>')

    half = FINGER_LENGTH / 2
    return "".join([
        link("gripper_base", "0.06 0.17 0.04", f"0 0 {PALM_HEIGHT / 2}", 0.4),
        '<joint name="gripper_fix" type="fixed"><parent link="link6"/>'
        '<child link="gripper_base"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>',
        link("left_finger", f"0.03 0.016 {FINGER_LENGTH}", f"0 0.008 {half}", 0.05),
        '<joint name="left_finger_joint" type="prismatic"><parent link="gripper_base"/>'
        f'<child link="left_finger"/><origin xyz="0 0 {PALM_HEIGHT}" rpy="0 0 0"/>'
        f'<axis xyz="0 1 0"/><limit lower="0" upper="{FINGER_TRAVEL}" effort="60" '
        'velocity="0.3"/></joint>',
        link("right_finger", f"0.03 0.016 {FINGER_LENGTH}", f"0 -0.008 {half}", 0.05),
        '<joint name="right_finger_joint" type="prismatic"><parent link="gripper_base"/>'
        f'<child link="right_finger"/><origin xyz="0 0 {PALM_HEIGHT}" rpy="0 0 0"/>'
        f'<axis xyz="0 -1 0"/><limit lower="0" upper="{FINGER_TRAVEL}" effort="60" '
        'velocity="0.3"/></joint>',
        f'<link name="tcp">{_TINY_INERTIAL}</link>',
        '<joint name="tcp_fix" type="fixed"><parent link="gripper_base"/>'
        f'<child link="tcp"/><origin xyz="0 0 {PALM_HEIGHT + FINGER_LENGTH}" rpy="0 0 0"/>'
        '</joint>',
    ])


def compact_obj(text: str) -> str:
    """OBJ text with the vertices of `text`, in order, and faces that name each vertex of a
    group once (the last one repeated to fill the last face). Raises ValueError for a group
    whose faces do not name exactly its own vertices: its hull would not be the same."""
    out, total = [], 0
    for group in re.split(r"^o ", text, flags=re.MULTILINE)[1:]:
        lines = group.splitlines()
        vertices = [line for line in lines if line.startswith("v ")]
        named = {int(token.split("/")[0]) for line in lines if line.startswith("f ")
                 for token in line.split()[1:]}
        own = list(range(total + 1, total + len(vertices) + 1))
        if not vertices or named != set(own):
            raise ValueError(f"OBJ group {lines[0]!r}: faces do not name exactly its vertices")
        own += own[-1:] * (-len(own) % 3)
        out += [f"o {lines[0]}", *vertices,
                *(f"f {own[i]} {own[i + 1]} {own[i + 2]}" for i in range(0, len(own), 3))]
        total += len(vertices)
    return "\n".join(out) + "\n"


@functools.cache
def _compact_file(path: str) -> str:
    """`compact_obj` of a file, once per process: every Simulator writes the same copies."""
    return compact_obj(Path(path).read_text(encoding="utf-8"))


def robot_urdf(scale: float, *, gripper: bool, visual: bool, meshes: Path | None = None) -> str:
    """The URDF text of the scaled arm, with the parallel gripper or with a bare flange.

    meshes: a folder to write compact copies of the collision meshes into (`compact_obj`),
    which the URDF then names; None keeps pybullet_data's own files."""
    data = Path(pybullet_data.getDataPath())
    tree = ET.parse(data / "xarm" / "xarm6_robot.urdf")
    root = tree.getroot()
    for tag in ("gazebo", "transmission"):
        for element in root.findall(tag):
            root.remove(element)
    colour = " ".join(f"{c:.4g}" for c in rgba(ROBOT))
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            if not visual:
                link.remove(vis)
                continue
            for material in vis.findall("material"):
                vis.remove(material)
            ET.SubElement(ET.SubElement(vis, "material", name="robot"), "color", rgba=colour)
        for element in link.iter():
            if element.tag == "origin":
                _scale_xyz(element, scale)
            if element.tag == "mesh":
                element.set("filename", element.get("filename").replace(
                    "package://xarm_description", str(data / "xarm" / "xarm_description")))
                element.set("scale", f"{scale} {scale} {scale}")
            if element.tag == "mass":
                element.set("value", f"{float(element.get('value')) * scale**3:.6g}")
            if element.tag == "inertia":
                for key, value in element.attrib.items():
                    element.set(key, f"{float(value) * scale**5:.6g}")
    if meshes is not None:
        for mesh in root.findall("link/collision/geometry/mesh"):
            source = Path(mesh.get("filename"))
            target = meshes / f"compact-{source.name}"
            if not target.exists():
                target.write_text(_compact_file(str(source)), encoding="utf-8")
            mesh.set("filename", str(target))
    for joint in root.findall("joint"):
        _scale_xyz(joint.find("origin"), scale)
        limit = joint.find("limit")
        if limit is not None:
            limit.set("effort", f"{float(limit.get('effort')) * scale**4:.6g}")
    for link in root.findall("link"):
        if link.find("inertial") is None:  # the fixed `world` link: keep pybullet quiet
            link.append(ET.fromstring(_TINY_INERTIAL))
    text = ET.tostring(root, encoding="unicode")
    extra = _gripper_xml(colour, visual) if gripper else (
        f'<link name="tcp">{_TINY_INERTIAL}</link>'
        '<joint name="tcp_fix" type="fixed"><parent link="link6"/>'
        '<child link="tcp"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>')
    return text.replace("</robot>", extra + "</robot>")


@dataclass(frozen=True)
class RobotJoints:
    """pybullet indices of the robot's joints and links, found by name after loading."""

    arm: tuple[int, ...]
    fingers: tuple[int, ...]
    movable: tuple[int, ...]  # every non-fixed joint, in pybullet order
    tcp: int
    links: dict[str, int]
    limits: tuple[list[float], list[float], list[float]]  # lower, upper, range per movable
    fixed: tuple[int, ...] = (-1,)  # the base and every link welded to it by fixed joints

    @classmethod
    def of(cls, client, body: int) -> RobotJoints:
        names, links, movable, lower, upper = {}, {"base": -1}, [], [], []
        fixed = [-1]
        for j in range(client.getNumJoints(body)):  # pybullet lists parents before children
            info = client.getJointInfo(body, j)
            names[info[1].decode()] = j
            links[info[12].decode()] = j
            if info[2] != 4:  # JOINT_FIXED
                movable.append(j)
                lower.append(info[8])
                upper.append(info[9])
            elif info[16] in fixed:
                fixed.append(j)
        ranges = [u - lo for lo, u in zip(lower, upper, strict=True)]
        return cls(tuple(names[n] for n in ARM_JOINTS),
                   tuple(names[n] for n in FINGER_JOINTS if n in names),
                   tuple(movable), links["tcp"], links, (lower, upper, ranges), tuple(fixed))


def down(yaw: float, tilt: float = 0.0) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a tool pointing down (tcp z = -world z), its x axis at
    `yaw` (radians, about world z), rolled by `tilt` about that x axis."""
    # R = Rz(yaw) Rx(tilt) Rx(pi): compose by hand to avoid a client call
    half = (math.pi + tilt) / 2
    qx = (math.sin(half), 0.0, 0.0, math.cos(half))
    qz = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    x1, y1, z1, w1 = qz
    x2, y2, z2, w2 = qx
    return (w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2)


def shoulder(scale: float) -> np.ndarray:
    """(3,) metres: the shoulder joint's position, from which reach is measured."""
    return np.array([0.0, 0.0, 0.267 * scale])
