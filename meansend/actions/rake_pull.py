"""rake-pull: lower the rake where it is held, drag it towards the robot."""

from __future__ import annotations

from meansend.actions.program import Outcome, Trial, finish
from meansend.actions.rake import rake_stroke


def run(trial: Trial) -> Outcome:
    moved = rake_stroke(trial, -trial.cfg.drag_distance)
    return finish(trial, moved >= trial.cfg.success_distance)
