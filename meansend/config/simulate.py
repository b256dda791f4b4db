"""Schema of the `simulate` section: the world, the scene region and the trials per action."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import positive, require

# metres: the table (meansend/world/simulator.py) covers the half disc x >= 0 of this radius
TABLE_RADIUS = 1.8


@dataclass
class SimulateConfig:
    """The pybullet world (docs/SPEC.md section 2); lengths in metres, times in seconds.

    min_radius / max_radius / max_bearing_deg: where the `other` object is placed (distance
    from the robot base and bearing from its x axis); toys placed `beside` may lie anywhere
    on the table out to `beside_max_radius` (<= `workspace_radius`, the half disc of the
    workspace, which the table covers up to `TABLE_RADIUS`; beyond the arm's reach of about
    1.2 m they make unreachable failures).
    settle_speed: a scene has settled when every object moves slower than this (m/s).
    arm_speed / descend_speed: tcp speeds (m/s) of moves over the scene and of descents
    and retreats; strokes in contact with objects run at the programs' own speeds.
    """

    trials: int = 700
    time_step: float = 1.0 / 240.0
    solver_iterations: int = 20
    robot_scale: float = 1.7
    table_friction: float = 0.5
    settle_max_steps: int = 480
    settle_speed: float = 0.005
    settle_attempts: int = 4
    min_radius: float = 0.45
    max_radius: float = 1.15
    max_bearing_deg: float = 75.0
    workspace_radius: float = 1.8
    beside_max_radius: float = 1.4
    drop_height: float = 0.01
    arm_speed: float = 1.2
    descend_speed: float = 0.6
    action_max_seconds: float = 6.0

    def __post_init__(self) -> None:
        require(self.trials >= 1, "trials", f"must be >= 1, got {self.trials}")
        positive(self.time_step, "time_step")
        require(self.solver_iterations >= 1, "solver_iterations", "must be >= 1")
        positive(self.robot_scale, "robot_scale")
        positive(self.table_friction, "table_friction")
        require(self.settle_max_steps >= 1, "settle_max_steps", "must be >= 1")
        positive(self.settle_speed, "settle_speed")
        require(self.settle_attempts >= 1, "settle_attempts", "must be >= 1")
        require(0 < self.min_radius < self.max_radius <= self.workspace_radius, "min_radius",
                "must satisfy 0 < min_radius < max_radius <= workspace_radius")
        require(self.min_radius < self.beside_max_radius <= self.workspace_radius,
                "beside_max_radius", "must lie in (min_radius, workspace_radius]")
        require(self.workspace_radius <= TABLE_RADIUS, "workspace_radius",
                f"must be <= {TABLE_RADIUS} m, the half disc that the table covers")
        require(0 < self.max_bearing_deg <= 90, "max_bearing_deg", "must be in (0, 90]")
        positive(self.drop_height, "drop_height")
        positive(self.arm_speed, "arm_speed")
        positive(self.descend_speed, "descend_speed")
        positive(self.action_max_seconds, "action_max_seconds")
