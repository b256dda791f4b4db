"""lift: grasp the base at its near rim or side, fingers closing radially, and lift it."""

from __future__ import annotations

from meansend.actions.program import Outcome, Trial, finish
from meansend.actions.rim import rim_grasp


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    held = rim_grasp(trial)
    rise = trial.lift_and_measure(cfg.lift_height, cfg.wait_steps)
    return finish(trial, rise >= cfg.success_rise, grasp_missed=not held)
