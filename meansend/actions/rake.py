"""The stroke that rake-pull and rake-push share: lower the held rake, drag it radially."""

from __future__ import annotations

import numpy as np

from meansend.actions.program import WORK_SPEED, Trial, toward_robot
from meansend.world.arm import rake_head_depth


def rake_stroke(trial: Trial, distance: float) -> float:
    """Lower the rake where it is held until its tines are `tine_clearance` above the
    table, move it `distance` metres along its handle (negative: towards the robot), raise
    it; returns how far the toy moved towards the robot (metres)."""
    cfg = trial.cfg
    pos, orn = trial.arm.tcp()
    trial.tool_pose = (pos, orn)
    low = pos.copy()
    low[2] = rake_head_depth(trial.scene.other_name) + cfg.tine_clearance
    trial.move(low, orn, speed=WORK_SPEED)
    matrix = np.array(trial.sim.client.getMatrixFromQuaternion(orn)).reshape(3, 3)
    handle = matrix[:, 0]
    handle[2] = 0.0
    handle /= max(float(np.linalg.norm(handle)), 1e-9)
    end = low.copy()
    end[:2] += handle[:2] * distance
    trial.move(end, orn, speed=WORK_SPEED)
    trial.retreat()
    trial.rest(cfg.wait_steps)
    return toward_robot(trial, trial.sim.pose(trial.toy)[0] - trial.scene.toy_position)
