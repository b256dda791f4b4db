"""Ground-truth spatial relations of a scene's toy to its other object (docs/SPEC.md section 4).

From the simulator's settled state only, never from perception; used for metrics and
`correlate`, never to decide an action's outcome. The four labels are exclusive, tested in
this order:
- inside: the toy touches a container, its centre below the rim and within the opening;
- ontop: the toy touches the other object and its centre lies above the other's top;
- behind: the toy is farther from the robot than the other object's centre, and its
  bearing lies within the other object's footprint as seen from the robot;
- beside: everything else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meansend.world.objects import OBJECTS

RELATIONS = ("inside", "ontop", "behind", "beside")
TOUCH_DISTANCE = 0.002  # metres: closer than this counts as touching


@dataclass(frozen=True)
class Pose:
    """(3,) position in metres and (4,) quaternion (x, y, z, w), robot frame."""

    position: np.ndarray
    orientation: np.ndarray

    def matrix(self) -> np.ndarray:
        x, y, z, w = self.orientation
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])

    def to_local(self, point: np.ndarray) -> np.ndarray:
        return self.matrix().T @ (np.asarray(point) - self.position)

    def to_world(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points) @ self.matrix().T + self.position


def centre(name: str, pose: Pose) -> np.ndarray:
    """(3,) metres: the centre of an object's bounds, in the robot frame."""
    lo, hi = OBJECTS[name].bounds
    return pose.to_world((lo + hi) / 2)


def outline(name: str, pose: Pose) -> np.ndarray:
    """(K, 3) metres: points on an object's outline (`ObjectSpec.footprint`), robot frame."""
    return pose.to_world(OBJECTS[name].footprint)


def classify(other: str, other_pose: Pose, toy: str, toy_pose: Pose, touching: bool) -> str:
    """The relation of `toy` to `other` given their poses and whether they touch."""
    toy_centre = centre(toy, toy_pose)
    spec = OBJECTS[other]
    if touching and spec.container:
        local = other_pose.to_local(toy_centre)
        if len(spec.opening) == 1:
            within = math.hypot(local[0], local[1]) < spec.opening[0]
        else:
            within = abs(local[0]) < spec.opening[0] and abs(local[1]) < spec.opening[1]
        if within and local[2] < spec.rim:
            return "inside"
    top = outline(other, other_pose)[:, 2].max()
    if touching and toy_centre[2] > top:
        return "ontop"
    other_centre = centre(other, other_pose)
    if math.hypot(*toy_centre[:2]) > math.hypot(*other_centre[:2]):
        ref = math.atan2(other_centre[1], other_centre[0])
        spread = [_wrap(math.atan2(c[1], c[0]) - ref) for c in outline(other, other_pose)]
        if min(spread) <= _wrap(math.atan2(toy_centre[1], toy_centre[0]) - ref) <= max(spread):
            return "behind"
    return "beside"


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def relation(sim, other_body: int, toy_body: int, other: str, toy: str) -> str:
    """The relation in a live world (`sim` a meansend.world.Simulator)."""
    touching = bool(sim.client.getClosestPoints(other_body, toy_body, TOUCH_DISTANCE))
    poses = [Pose(*sim.pose(body)) for body in (other_body, toy_body)]
    return classify(other, poses[0], toy, poses[1], touching)
