"""What the nine motor programs share: the trial context, scene geometry, the outcome.

Geometry is read from the settled poses of the scene (metres, robot frame), the way a
robot would aim from what it sees: nothing here reads the relation label. The outcome is
measured from the physics after the motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meansend.config.action import ActionConfig
from meansend.relations import Pose, centre, outline
from meansend.world.arm import Arm, Motion
from meansend.world.objects import OBJECTS
from meansend.world.robot import down
from meansend.world.scene import Scene
from meansend.world.simulator import Simulator

SAFE_CLEARANCE = 0.15  # metres above the taller object for moves over the scene
PLACE_CLEARANCE = 0.03  # metres above the taller object: where a placed approach ends
WORK_SPEED = 0.4  # m/s for strokes in contact
IK_MIN = 8  # steps: the least a motion may be given
MOVE_MAX_STEPS = 900  # 3.75 s: the most one straight-line motion may take


@dataclass
class Outcome:
    """The result of one trial. Vectors (3,) float64 metres, robot frame."""

    success: bool
    failure: str  # "none" when it succeeded
    toy_displacement: np.ndarray
    toy_rise: float
    other_displacement: np.ndarray
    tool_position: np.ndarray
    tool_orientation: np.ndarray


@dataclass
class Trial:
    """A running trial: the world, its scene, the arm and the action's config."""

    sim: Simulator
    scene: Scene
    cfg: ActionConfig
    arm: Arm
    motions: list[Motion] = field(default_factory=list)
    tool_pose: tuple[np.ndarray, np.ndarray] | None = None

    def __post_init__(self) -> None:
        # motions report arm links (not the tool) that touch either object
        self.arm.watched = (self.other, self.toy)

    @property
    def other(self) -> int:
        return self.scene.bodies["other"]

    @property
    def toy(self) -> int:
        return self.scene.bodies["toy"]

    def pose(self, role: str) -> Pose:
        pos, orn = self.sim.pose(self.scene.bodies[role])
        return Pose(pos, orn)

    def centre(self, role: str) -> np.ndarray:
        name = self.scene.other_name if role == "other" else self.scene.toy_name
        return centre(name, self.pose(role))

    def outline(self, role: str) -> np.ndarray:
        """(K, 3) metres: points on the object's outline, robot frame."""
        name = self.scene.other_name if role == "other" else self.scene.toy_name
        return outline(name, self.pose(role))

    def radial(self, role: str = "other") -> np.ndarray:
        """(2,) unit vector from the robot base towards the object's centre."""
        xy = self.centre(role)[:2]
        return xy / max(float(np.linalg.norm(xy)), 1e-9)

    def extent(self, role: str, direction: np.ndarray) -> tuple[float, float]:
        """How far the footprint reaches behind and ahead of the centre along `direction`."""
        proj = (self.outline(role)[:, :2] - self.centre(role)[:2]) @ direction
        return float(-proj.min()), float(proj.max())

    def toy_grasp_yaw(self) -> float:
        """Tool yaw that closes the fingers across the toy's narrower horizontal side."""
        matrix = self.pose("toy").matrix()
        toy_yaw = math.atan2(matrix[1, 0], matrix[0, 0])
        lo, hi = OBJECTS[self.scene.toy_name].bounds
        narrow_x = (hi[0] - lo[0]) <= (hi[1] - lo[1])
        # the tool's closing axis (its y) points along (sin yaw, -cos yaw)
        return toy_yaw + math.pi / 2 if narrow_x else toy_yaw

    def safe_z(self) -> float:
        """Height (m) for moves over the scene: SAFE_CLEARANCE above the taller object."""
        top = max(self.outline("other")[:, 2].max(), self.outline("toy")[:, 2].max())
        return float(top + SAFE_CLEARANCE)

    def move(self, position, orientation, speed: float | None = None, **kw) -> Motion:
        """`Arm.move` within what is left of the trial's `action_max_seconds`."""
        steps = int(self.sim.cfg.action_max_seconds / self.sim.cfg.time_step)
        used = sum(m.steps for m in self.motions)
        motion = self.arm.move(position, orientation, speed=speed,
                               max_steps=max(IK_MIN, min(MOVE_MAX_STEPS, steps - used)), **kw)
        self.motions.append(motion)
        return motion

    def approach(self, xy: np.ndarray, yaw: float, z: float) -> Motion:
        """Over the scene at the safe height, then straight down to `z`; the tool pose there
        is the trial's recorded tool pose.

        From home, high above the scene, down to PLACE_CLEARANCE above the taller object is
        free space: the arm is placed there (`Arm.place`) rather than driven, unless it would
        touch an object there; then it is driven the whole way, over the scene at the safe
        height and down. The rest of the descent is driven."""
        orn = down(yaw)
        above = (xy[0], xy[1], self.safe_z())
        home = self.arm.joint_positions()
        hover = self.safe_z() - SAFE_CLEARANCE + PLACE_CLEARANCE
        transit = self.arm.place((xy[0], xy[1], hover), orn)
        if transit.arm_contact:
            self.arm.reset_joints(home)
            self.move(above, orn)
        else:
            self.motions.append(transit)
        motion = self.move((xy[0], xy[1], z), orn, speed=self.sim.cfg.descend_speed)
        self.tool_pose = self.arm.tcp()
        return motion

    def rise(self, dz: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Straight up by `dz` metres from where the tool is, at `speed` m/s; returns the
        tool pose aimed at (position (3,), quaternion (4,))."""
        pos, orn = self.arm.tcp()
        up = pos + np.array([0.0, 0.0, dz])
        self.move(up, orn, speed=speed)
        return up, orn

    def lift_and_measure(self, height: float, wait_steps: int) -> float:
        """Raise the held object straight up by `height` metres at work speed, let the scene
        rest `wait_steps` steps, and return how far the toy rose (metres) since the start."""
        self.rise(height, WORK_SPEED)
        self.rest(wait_steps)
        return float(self.sim.pose(self.toy)[0][2] - self.scene.toy_position[2])

    def rest(self, max_steps: int) -> None:
        """Let the world run after the motion, before the outcome is measured: `max_steps`
        steps, or fewer once both objects are at rest (`Simulator.rest`)."""
        self.sim.rest((self.other, self.toy), max_steps)

    def retreat(self, dz: float = 0.1) -> None:
        """Straight up by `dz` metres from where the tool is."""
        self.rise(dz, self.sim.cfg.descend_speed)


def yaw_of(direction: np.ndarray) -> float:
    return math.atan2(float(direction[1]), float(direction[0]))


def toward_robot(trial: Trial, displacement: np.ndarray) -> float:
    """Metres the toy moved towards the robot base (negative: away), in the table plane."""
    start = trial.scene.toy_position[:2]
    unit = start / max(float(np.linalg.norm(start)), 1e-9)
    return float(-np.dot(displacement[:2], unit))


def finish(trial: Trial, success: bool, *, grasp_missed: bool = False) -> Outcome:
    """The outcome from the world as it is now, and why the trial failed if it did."""
    toy = trial.sim.pose(trial.toy)[0] - trial.scene.toy_position
    other = trial.sim.pose(trial.other)[0] - trial.scene.other_position
    if success:
        failure = "none"
    elif trial.sim.pose(trial.toy)[0][2] < -0.05:
        failure = "fell"
    elif trial.motions and trial.motions[0].error > 0.03:
        failure = "unreachable"
    elif any(m.arm_contact for m in trial.motions):
        failure = "collision"
    elif grasp_missed:
        failure = "missed_grasp"
    elif any(m.error > 0.03 for m in trial.motions[1:]):
        failure = "blocked"
    else:
        failure = "no_effect"
    tool = trial.tool_pose or trial.arm.tcp()
    return Outcome(bool(success), failure, toy, float(toy[2]), other,
                   np.asarray(tool[0], dtype=np.float64), np.asarray(tool[1], dtype=np.float64))
