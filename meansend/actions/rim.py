"""The rim grasp that lift and pour share: the near wall of the base between the fingers."""

from __future__ import annotations

import math

from meansend.actions.program import Trial, yaw_of


def rim_grasp(trial: Trial) -> bool:
    """Fingers opened `rim_gap` over the base's near rim, closing along the radial direction
    (so they straddle a wall), lowered `grip_depth` below the top; True if the grasp holds.
    The gap is narrow so that the inner finger does not sweep the base's inside."""
    cfg = trial.cfg
    u = trial.radial("other")
    behind, _ = trial.extent("other", u)
    target = trial.centre("other")[:2] - u * (behind - cfg.rim_inset)
    top = float(trial.corners("other")[:, 2].max())
    z = max(top - cfg.grip_depth, cfg.min_tool_height)
    trial.arm.open(steps=1, gap=cfg.rim_gap)
    # tcp y (the closing axis) along u
    trial.approach(target, yaw_of(u) + math.pi / 2, z)
    return trial.arm.close_on(trial.other)
