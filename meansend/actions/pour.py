"""pour: grasp the base at its rim, lift it, tilt it about the grasp's (radial) axis."""

from __future__ import annotations

import math

import numpy as np

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish
from meansend.actions.rim import rim_grasp


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = rim_grasp(trial)
    up, orn = trial.rise(cfg.lift_height, WORK_SPEED)
    # the grasp's closing axis: radial for round bases, across the gripped wall otherwise
    axis = trial.arm.closing_axis(orn)
    half = math.radians(cfg.tilt_deg) / 2
    turn = (*(axis * math.sin(half)), math.cos(half))
    _, tilted = trial.sim.client.multiplyTransforms((0, 0, 0), turn, (0, 0, 0), orn)
    trial.move(up, orn, tilt_to=tilted)
    trial.rest(cfg.wait_steps)
    c = trial.sim.client
    toy = trial.sim.pose(trial.toy)[0]
    moved = float(np.linalg.norm(toy - trial.scene.toy_position))
    bodies = trial.scene.bodies
    # out on the table, clear of the base and the arm (a toy may still roll: it counts)
    on_table = bool(c.getContactPoints(bodyA=trial.toy, bodyB=bodies["table"]))
    clear = not any(c.getContactPoints(bodyA=trial.toy, bodyB=bodies[k])
                    for k in ("other", "robot"))
    return finish(trial, moved >= cfg.success_distance and on_table and clear,
                  grasp_missed=not held)
