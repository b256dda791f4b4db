"""The rim grasp that lift and pour share: the base's nearest wall between the fingers."""

from __future__ import annotations

import math

import numpy as np

from meansend.actions.program import Trial, yaw_of
from meansend.world.objects import OBJECTS


def rim_target(trial: Trial) -> tuple[np.ndarray, np.ndarray]:
    """The (2,) grasp point on the rim nearest the robot and the (2,) closing axis.

    Round bases (a cylinder or round opening) are grasped on the radial line; rectangular
    ones at the middle of the wall that faces the robot most, closing across that wall, as
    a corner between the fingers would not be held. Metres, robot frame, from the pose.
    """
    cfg = trial.cfg
    spec = OBJECTS[trial.scene.other_name]
    centre = trial.centre("other")[:2]
    round_ = len(spec.opening) == 1 or spec.parts[0].kind == "cylinder"
    if round_:
        u = trial.radial("other")
        behind, _ = trial.extent("other", u)
        return centre - u * (behind - cfg.rim_inset), u
    lo, hi = spec.bounds
    matrix = trial.pose("other").matrix()[:2, :2]
    best = None
    for axis, half in ((0, (hi[0] - lo[0]) / 2), (1, (hi[1] - lo[1]) / 2)):
        for sign in (-1.0, 1.0):
            normal = matrix[:, axis] * sign
            point = centre + normal * (half - cfg.rim_inset)
            if best is None or np.linalg.norm(point) < np.linalg.norm(best[0]):
                best = (point, -normal)
    return best


def rim_grasp(trial: Trial) -> bool:
    """Fingers opened `rim_gap` over the rim, closing across the wall, lowered `grip_depth`
    below the top; True if the grasp holds. The gap is narrow so that the inner finger does
    not sweep the base's inside."""
    cfg = trial.cfg
    target, axis = rim_target(trial)
    top = float(trial.outline("other")[:, 2].max())
    z = max(top - cfg.grip_depth, cfg.min_tool_height)
    trial.arm.open(steps=1, gap=cfg.rim_gap)
    # the tool's closing axis (its y) is (sin yaw, -cos yaw): along `axis`
    trial.approach(target, yaw_of(axis) + math.pi / 2, z)
    return trial.arm.close_on(trial.other)
