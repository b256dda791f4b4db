"""take: grasp the toy from above, across its narrower side, and lift it."""

from __future__ import annotations

from meansend.actions.program import Outcome, Trial, finish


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
    rise = trial.lift_and_measure(cfg.lift_height, cfg.wait_steps)
    success = rise >= cfg.success_rise and trial.arm.holding(trial.toy)
    return finish(trial, success, grasp_missed=not held)

