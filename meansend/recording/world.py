"""Rerun layer of `simulate`: the world over the action's time, the relation, the outcome.

Entity paths (docs/CONTRACTS.md): `world/objects/{other,toy}` carries the object's pose, a
Transform3D that moves on the `sim_time` timeline; under it, static in the object's frame,
its parts as the renderer draws them: `boxes` (Boxes3D), `cylinders` (Cylinders3D), `spheres`
(Ellipsoids3D) and `mesh-<k>` (Asset3D of the part's mesh file, placed and scaled by a static
Transform3D). `world/robot/<link>` carries each link's pose over time and, under it,
`visual-<k>`: the link's visual geometry from the robot's URDF (the xArm's STL meshes, the
gripper's boxes). `scene/relation` and `scene/outcome` are static TextDocuments. Metres and
seconds, robot frame.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from meansend.recording import open_recording, recording_path
from meansend.world.bullet import pybullet
from meansend.world.objects import OBJECTS
from meansend.world.palette import ROBOT
from meansend.world.robot import robot_urdf
from meansend.world.trace import Trace


@dataclass(frozen=True)
class Visual:
    """One visual element of a robot link, in the link's URDF frame.

    kind: "mesh" (`mesh`: an absolute path, `size`: its x, y, z scale) or "box" (`size`:
    full x, y, z lengths, metres); xyz metres, rpy radians.
    """

    kind: str
    size: tuple[float, float, float]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    mesh: str = ""


def _floats(text: str | None, default: str) -> tuple[float, ...]:
    return tuple(float(v) for v in (text or default).split())


@functools.lru_cache(maxsize=4)
def robot_visuals(scale: float, gripper: bool) -> dict[str, tuple[Visual, ...]]:
    """The visual elements of every link of the arm that `simulate` loads, by link name."""
    root = ET.fromstring(robot_urdf(scale, gripper=gripper, visual=True))
    visuals: dict[str, tuple[Visual, ...]] = {}
    for link in root.findall("link"):
        found = []
        for vis in link.findall("visual"):
            origin = vis.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, "0 0 0")
            rpy = _floats(origin.get("rpy") if origin is not None else None, "0 0 0")
            mesh, box = vis.find("geometry/mesh"), vis.find("geometry/box")
            if mesh is not None:
                found.append(Visual("mesh", _floats(mesh.get("scale"), "1 1 1"), xyz, rpy,
                                    mesh.get("filename")))
            elif box is not None:
                found.append(Visual("box", _floats(box.get("size"), "0 0 0"), xyz, rpy))
        if found:
            visuals[link.get("name")] = tuple(found)
    return visuals


def _quaternion(rpy) -> tuple[float, float, float, float]:
    return tuple(pybullet.getQuaternionFromEuler(rpy))


def log_robot(rec: rr.RecordingStream, trace: Trace) -> None:
    """The links' visual geometry (static), each under its link's entity `world/robot/<link>`."""
    visuals = robot_visuals(trace.robot_scale, trace.gripper)
    for link in trace.links:
        for k, vis in enumerate(visuals.get(link, ())):
            path = f"world/robot/{link}/visual-{k}"
            if vis.kind == "mesh":
                rec.log(path, rr.Transform3D(translation=vis.xyz, quaternion=_quaternion(vis.rpy),
                                             scale=vis.size), static=True)
                rec.log(path, rr.Asset3D(path=vis.mesh, albedo_factor=list(ROBOT)), static=True)
            else:
                rec.log(path, rr.Boxes3D(centers=[vis.xyz], half_sizes=[np.array(vis.size) / 2],
                                         quaternions=[_quaternion(vis.rpy)],
                                         colors=[list(ROBOT)], fill_mode="solid"), static=True)


def log_objects(rec: rr.RecordingStream, trial: Mapping[str, Any]) -> None:
    """Both objects' parts in their role colours (static), under `world/objects/<role>`."""
    for role in ("other", "toy"):
        name, colour = trial[f"{role}_name"], list(trial[f"{role}_color"])
        parts = OBJECTS[name].parts
        entity = f"world/objects/{role}"
        boxes = [p for p in parts if p.kind == "box"]
        cylinders = [p for p in parts if p.kind == "cylinder"]
        spheres = [p for p in parts if p.kind == "sphere"]
        if boxes:
            rec.log(f"{entity}/boxes", rr.Boxes3D(
                centers=[p.xyz for p in boxes], half_sizes=[np.array(p.size) / 2 for p in boxes],
                quaternions=[_quaternion(p.rpy) for p in boxes], colors=[colour] * len(boxes),
                fill_mode="solid"), static=True)
        if cylinders:
            rec.log(f"{entity}/cylinders", rr.Cylinders3D(
                lengths=[p.size[1] for p in cylinders], radii=[p.size[0] for p in cylinders],
                centers=[p.xyz for p in cylinders],
                quaternions=[_quaternion(p.rpy) for p in cylinders],
                colors=[colour] * len(cylinders), fill_mode="solid"), static=True)
        if spheres:
            rec.log(f"{entity}/spheres", rr.Ellipsoids3D(
                radii=[p.size[0] for p in spheres], centers=[p.xyz for p in spheres],
                colors=[colour] * len(spheres), fill_mode="solid"), static=True)
        for k, part in enumerate(p for p in parts if p.kind == "mesh"):
            rec.log(f"{entity}/mesh-{k}", rr.Transform3D(
                translation=part.xyz, quaternion=_quaternion(part.rpy), scale=part.size),
                static=True)
            rec.log(f"{entity}/mesh-{k}", rr.Asset3D(path=part.mesh, albedo_factor=colour),
                    static=True)


def log_trace(rec: rr.RecordingStream, trace: Trace) -> None:
    """The poses of the objects and the robot links at every sampled time of the action."""
    for k, t in enumerate(trace.times):
        rec.set_time("sim_time", duration=t)
        for role, poses in (("other", trace.other_poses), ("toy", trace.toy_poses)):
            pose = poses[k]
            rec.log(f"world/objects/{role}", rr.Transform3D(translation=pose[:3],
                                                            quaternion=pose[3:]))
        for link, pose in zip(trace.links, trace.link_poses[k], strict=True):
            rec.log(f"world/robot/{link}", rr.Transform3D(translation=pose[:3],
                                                          quaternion=pose[3:]))


def log_outcome(rec: rr.RecordingStream, trial: Mapping[str, Any]) -> None:
    """The relation and the measured outcome as static text at `scene/relation`, `/outcome`."""
    rec.log("scene/relation", rr.TextDocument(
        f"{trial['relation']}: {trial['toy_name']} and {trial['other_name']} "
        f"(placement drawn: {trial['placement']})"), static=True)
    toy = np.round(np.asarray(trial["toy_displacement"]), 3).tolist()
    other = np.round(np.asarray(trial["other_displacement"]), 3).tolist()
    verdict = "success" if trial["success"] else f"failure: {trial['failure']}"
    rec.log("scene/outcome", rr.TextDocument(
        f"{trial['action']}: {verdict}\ntoy moved {toy} m, rose {trial['toy_rise']:.3f} m\n"
        f"{trial['other_name']} moved {other} m"), static=True)


def write_world_recording(directory: str | Path, trial: Mapping[str, Any],
                          trace: Trace) -> Path:
    """`<directory>/scene-<id>.rrd` with this layer of one sample trial."""
    path = recording_path(directory, int(trial["scene_id"]))
    with open_recording(trial["action"], int(trial["scene_id"]), path) as rec:
        log_objects(rec, trial)
        log_robot(rec, trace)
        log_trace(rec, trace)
        log_outcome(rec, trial)
    return path
