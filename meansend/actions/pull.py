"""pull: the closed gripper behind the base's far side, dragged towards the robot."""

from __future__ import annotations

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish, toward_robot, yaw_of


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    u = trial.radial("other")
    _, ahead = trial.extent("other", u)
    start = trial.centre("other")[:2] + u * (ahead + cfg.margin)
    trial.arm.close_fingers()
    trial.approach(start, yaw_of(u), cfg.tool_height)
    pos, orn = trial.arm.tcp()
    end = pos.copy()
    end[:2] -= u * cfg.drag_distance
    end[2] = cfg.tool_height
    trial.move(end, orn, speed=WORK_SPEED)
    trial.retreat()
    trial.rest(cfg.wait_steps)
    moved = toward_robot(trial, trial.sim.pose(trial.toy)[0] - trial.scene.toy_position)
    return finish(trial, moved >= cfg.success_distance)
