"""rake-push: lower the rake where it is held, push it away from the robot."""

from __future__ import annotations

from meansend.actions.program import Outcome, Trial, finish
from meansend.actions.rake import rake_stroke


def run(trial: Trial) -> Outcome:
    moved = rake_stroke(trial, trial.cfg.push_distance)
    return finish(trial, -moved >= trial.cfg.success_distance)
