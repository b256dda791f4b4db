"""lift: grasp the base at its near rim or side, fingers closing radially, and lift it."""

from __future__ import annotations

import numpy as np

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish
from meansend.actions.rim import rim_grasp


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = rim_grasp(trial)
    pos, orn = trial.arm.tcp()
    trial.move(pos + np.array([0.0, 0.0, cfg.lift_height]), orn, speed=WORK_SPEED)
    trial.arm.wait(cfg.wait_steps)
    rise = float(trial.sim.pose(trial.toy)[0][2] - trial.scene.toy_position[2])
    return finish(trial, rise >= cfg.success_rise, grasp_missed=not held)
