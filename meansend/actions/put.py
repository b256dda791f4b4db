"""put: take the toy, carry it above the base, open the gripper."""

from __future__ import annotations

import numpy as np

from meansend.actions.program import Outcome, Trial, finish
from meansend.actions.take import grasp_toy


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = grasp_toy(trial)
    pos, orn = trial.arm.tcp()
    base_top = float(trial.outline("other")[:, 2].max())
    carry = max(pos[2], base_top) + cfg.carry_height
    trial.move((pos[0], pos[1], carry), orn)
    goal = trial.centre("other")
    trial.move((goal[0], goal[1], carry), orn)
    # release with the toy's bottom `release_height` above the base's top
    toy_bottom = float(trial.outline("toy")[:, 2].min())
    tcp_over_bottom = trial.arm.tcp()[0][2] - toy_bottom
    trial.move((goal[0], goal[1], base_top + cfg.release_height + tcp_over_bottom), orn)
    trial.arm.open()
    trial.retreat()
    trial.rest(cfg.wait_steps)
    c = trial.sim.client
    on_base = bool(c.getContactPoints(bodyA=trial.toy, bodyB=trial.other))
    on_table = bool(c.getContactPoints(bodyA=trial.toy, bodyB=trial.scene.bodies["table"]))
    resting = trial.sim.speed(trial.toy) < 0.05
    moved = float(np.linalg.norm(trial.sim.pose(trial.toy)[0] - trial.scene.toy_position))
    success = on_base and not on_table and resting and moved > 0.0
    return finish(trial, success, grasp_missed=not held)
