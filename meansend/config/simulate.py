"""Schema of the `simulate` section: the world and the number of trials per action."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import positive, require


@dataclass
class SimulateConfig:
    trials: int = 300
    time_step: float = 1.0 / 240.0
    robot_scale: float = 1.7
    settle_max_steps: int = 480

    def __post_init__(self) -> None:
        require(self.trials >= 1, "trials", f"must be >= 1, got {self.trials}")
        positive(self.time_step, "time_step")
        positive(self.robot_scale, "robot_scale")
        require(self.settle_max_steps >= 1, "settle_max_steps", "must be >= 1")
