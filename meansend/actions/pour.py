"""pour: grasp the base at its rim, lift it, tilt it about the radial axis."""

from __future__ import annotations

import math

import numpy as np

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish
from meansend.actions.rim import rim_grasp


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = rim_grasp(trial)
    pos, orn = trial.arm.tcp()
    up = pos + np.array([0.0, 0.0, cfg.lift_height])
    trial.move(up, orn, speed=WORK_SPEED)
    u = trial.radial("other") if np.linalg.norm(up[:2]) < 1e-6 else up[:2] / np.linalg.norm(up[:2])
    half = math.radians(cfg.tilt_deg) / 2
    turn = (u[0] * math.sin(half), u[1] * math.sin(half), 0.0, math.cos(half))
    _, tilted = trial.sim.client.multiplyTransforms((0, 0, 0), turn, (0, 0, 0), orn)
    trial.move(up, orn, tilt_to=tilted)
    trial.arm.wait(cfg.wait_steps)
    c = trial.sim.client
    toy = trial.sim.pose(trial.toy)[0]
    moved = float(np.linalg.norm(toy - trial.scene.toy_position))
    on_table = bool(c.getContactPoints(bodyA=trial.toy, bodyB=trial.scene.bodies["table"]))
    resting = on_table and trial.sim.speed(trial.toy) < 0.05
    return finish(trial, moved >= cfg.success_distance and resting, grasp_missed=not held)
