"""Rerun layer of `simulate`: the world over the action's time, the relation, the outcome.

Entity paths (CONTRACTS.md): `world/objects/{other,toy}` (the parts as boxes in the
object's frame, static, under a Transform3D that moves on the `sim_time` timeline),
`world/robot/<link>` (each link's collision bounds as a box, moving), `scene/relation` and
`scene/outcome` (static TextDocuments). Metres and seconds, robot frame. The robot's links
are drawn as their world-aligned collision bounds, enough to see where the arm went.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from meansend.recording import open_recording, recording_path
from meansend.world.bullet import pybullet
from meansend.world.objects import OBJECTS
from meansend.world.palette import ROBOT
from meansend.world.trace import Trace


def _part_boxes(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres (P, 3), half sizes (P, 3) and quaternions (P, 4) of an object's parts
    (cylinders, spheres and meshes by their bounding boxes), in the object's frame."""
    centres, halves, quats = [], [], []
    for part in OBJECTS[name].parts:
        if part.kind == "box":
            half = np.array(part.size) / 2
        elif part.kind == "cylinder":
            half = np.array([part.size[0], part.size[0], part.size[1] / 2])
        elif part.kind == "sphere":
            half = np.full(3, part.size[0])
        else:
            lo, hi = OBJECTS[name].bounds
            centres.append((lo + hi) / 2)
            halves.append((hi - lo) / 2)
            quats.append((0.0, 0.0, 0.0, 1.0))
            continue
        centres.append(part.xyz)
        halves.append(half)
        quats.append(pybullet.getQuaternionFromEuler(part.rpy))
    return np.array(centres), np.array(halves), np.array(quats)


def log_objects(rec: rr.RecordingStream, trial: Mapping[str, Any]) -> None:
    """Both objects' shapes in their role colours (static) at `world/objects/<role>`."""
    for role in ("other", "toy"):
        centres, halves, quats = _part_boxes(trial[f"{role}_name"])
        rec.log(f"world/objects/{role}", rr.Boxes3D(
            centers=centres, half_sizes=halves, quaternions=quats,
            colors=[list(trial[f"{role}_color"])] * len(centres), fill_mode="solid",
            labels=[trial[f"{role}_name"]] + [""] * (len(centres) - 1)), static=True)


def log_trace(rec: rr.RecordingStream, trace: Trace) -> None:
    """The poses of the objects and the robot links at every sampled time of the action."""
    for k, t in enumerate(trace.times):
        rec.set_time("sim_time", duration=t)
        for role, poses in (("other", trace.other_poses), ("toy", trace.toy_poses)):
            pose = poses[k]
            rec.log(f"world/objects/{role}", rr.Transform3D(translation=pose[:3],
                                                            quaternion=pose[3:]))
        for link, (lo, hi) in zip(trace.links, trace.robot_boxes[k], strict=True):
            rec.log(f"world/robot/{link}", rr.Boxes3D(centers=[(lo + hi) / 2],
                                                      half_sizes=[(hi - lo) / 2],
                                                      colors=[list(ROBOT)]))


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
        log_trace(rec, trace)
        log_outcome(rec, trial)
    return path
