"""Rebuild a scene's settled initial state from its row of trials.parquet, with no physics.

The render stage uses this to see each scene as the simulate stage left it before the
action: the settled poses of both objects, the robot at its recorded joint positions (with
the rake at its recorded pose, for the rake actions), every object in its role colour.

Loading the robot (its visual meshes above all) costs more than the rest of a rebuild, and
the table, the floor and the robot are the same in every scene of an action. So the first
rebuild in a Simulator builds the world from nothing and records what it built
(`Scenery`); the next ones keep the table, floor and robot, set the robot's joints, and
replace only the two objects. A world that anything else has touched since (a `reset()`,
another body, a constraint) is built from nothing again. Either way the world holds the
same bodies at the same poses, so the camera sees the same image (a test compares them).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from meansend.errors import ArtifactError
from meansend.world.robot import RobotJoints
from meansend.world.simulator import Simulator

NEEDED = ("other_name", "other_category", "toy_name", "other_color", "toy_color",
          "other_position", "other_orientation", "toy_position", "toy_orientation",
          "robot_joints")


@dataclass(frozen=True)
class Scenery:
    """What the last rebuild left in a Simulator's world: the body ids of "table", "floor",
    "robot", "other" and "toy", and the robot's joints."""

    bodies: dict[str, int]
    joints: RobotJoints

    @property
    def gripper(self) -> bool:
        """The robot carries the gripper (False: the bare flange of the rake actions)."""
        return bool(self.joints.fingers)


def rebuild(sim: Simulator, trial: Mapping[str, Any]) -> dict[str, int]:
    """Build the scene of `trial` (a dict of one row's columns) in `sim`, reusing the table,
    floor and robot that the previous rebuild in `sim` left there when it can.

    Returns body ids keyed "robot", "table", "floor", "other", "toy".
    """
    missing = [key for key in NEEDED if key not in trial]
    if missing:
        raise ArtifactError(f"trial row: missing column {missing[0]!r} needed to rebuild a scene")
    gripper = trial["other_category"] != "rake"
    scenery = sim.scenery if _intact(sim, sim.scenery, gripper) else None
    if scenery is None:
        bodies = sim.reset()
        bodies["robot"], joints = sim.load_robot(gripper=gripper)
    else:
        bodies, joints = {k: scenery.bodies[k] for k in ("table", "floor", "robot")}, \
            scenery.joints
        for role in ("other", "toy"):
            sim.remove_body(scenery.bodies[role])
        sim.time = 0.0
    _set_joints(sim, bodies["robot"], joints, trial["robot_joints"])
    for role in ("other", "toy"):
        colour = tuple(int(c) for c in trial[f"{role}_color"])
        bodies[role] = sim.load_object(trial[f"{role}_name"], colour,
                                       np.asarray(trial[f"{role}_position"], dtype=np.float64),
                                       np.asarray(trial[f"{role}_orientation"], dtype=np.float64))
    sim.scenery = Scenery(dict(bodies), joints)
    return bodies


def _intact(sim: Simulator, scenery: Scenery | None, gripper: bool) -> bool:
    """The world still holds exactly what `scenery` records, with the right robot."""
    if scenery is None or scenery.gripper != gripper:
        return False
    c = sim.client
    ids = sorted(c.getBodyUniqueId(i) for i in range(c.getNumBodies()))
    return ids == sorted(scenery.bodies.values()) and c.getNumConstraints() == 0


def _set_joints(sim: Simulator, robot: int, joints: RobotJoints, values) -> None:
    values = list(values)
    if len(values) != len(joints.movable):
        raise ArtifactError(f"trial row: robot_joints has {len(values)} values, the robot has "
                            f"{len(joints.movable)} movable joints")
    for j, value in zip(joints.movable, values, strict=True):
        sim.client.resetJointState(robot, j, float(value))
