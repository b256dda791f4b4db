"""take: grasp the toy from above, across its narrower side, and lift it."""

from __future__ import annotations

import numpy as np

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish


def grasp_toy(trial: Trial) -> bool:
    """Open fingers over the toy, down to its middle (not below the table), closed across
    its narrower side; True if the grasp holds."""
    cfg = trial.cfg
    c = trial.centre("toy")
    top = float(trial.outline("toy")[:, 2].max())
    z = max(c[2] - 0.5 * (top - c[2]), top - cfg.grip_depth, cfg.min_tool_height)
    trial.arm.open(steps=1)
    trial.approach(c[:2], trial.toy_grasp_yaw(), z)
    return trial.arm.close_on(trial.toy)


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = grasp_toy(trial)
    pos, orn = trial.arm.tcp()
    trial.move(pos + np.array([0.0, 0.0, cfg.lift_height]), orn, speed=WORK_SPEED)
    trial.arm.wait(cfg.wait_steps)
    rise = float(trial.sim.pose(trial.toy)[0][2] - trial.scene.toy_position[2])
    success = rise >= cfg.success_rise and trial.arm.holding(trial.toy)
    return finish(trial, success, grasp_missed=not held)

