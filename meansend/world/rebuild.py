"""Rebuild a scene's settled initial state from its row of trials.parquet, with no physics.

The render stage uses this to see each scene as the simulate stage left it before the
action: the settled poses of both objects, the robot at its recorded joint positions (with
the rake at its recorded pose, for the rake actions), every object in its role colour.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from meansend.errors import ArtifactError
from meansend.world.robot import RobotJoints
from meansend.world.simulator import Simulator

NEEDED = ("other_name", "other_category", "toy_name", "other_color", "toy_color",
          "other_position", "other_orientation", "toy_position", "toy_orientation",
          "robot_joints")


def rebuild(sim: Simulator, trial: Mapping[str, Any]) -> dict[str, int]:
    """Reset `sim` and build the scene of `trial` (a dict of one row's columns).

    Returns body ids keyed "robot", "table", "floor", "other", "toy".
    """
    missing = [key for key in NEEDED if key not in trial]
    if missing:
        raise ArtifactError(f"trial row: missing column {missing[0]!r} needed to rebuild a scene")
    bodies = sim.reset()
    rake = trial["other_category"] == "rake"
    robot, joints = sim.load_robot(gripper=not rake)
    _set_joints(sim, robot, joints, trial["robot_joints"])
    bodies["robot"] = robot
    for role in ("other", "toy"):
        colour = tuple(int(c) for c in trial[f"{role}_color"])
        bodies[role] = sim.load_object(trial[f"{role}_name"], colour,
                                       np.asarray(trial[f"{role}_position"], dtype=np.float64),
                                       np.asarray(trial[f"{role}_orientation"], dtype=np.float64))
    return bodies


def _set_joints(sim: Simulator, robot: int, joints: RobotJoints, values) -> None:
    values = list(values)
    if len(values) != len(joints.movable):
        raise ArtifactError(f"trial row: robot_joints has {len(values)} values, the robot has "
                            f"{len(joints.movable)} movable joints")
    for j, value in zip(joints.movable, values, strict=True):
        sim.client.resetJointState(robot, j, float(value))
