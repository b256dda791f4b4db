"""Schemas of the nine actions (`conf/action/<name>.yaml`, composed into `actions.<name>`).

Every action shares the scene layout mixture (`placement`) and its partner category; each
motor program adds its own distances, angles and success thresholds. `ACTION_SCHEMAS` maps
the `program` name to its class, so a tenth action adds one class here and one yaml file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from meansend.config.checks import fraction, non_negative, positive, require

PARTNERS = ("base", "obstacle", "rake")


@dataclass
class PlacementConfig:
    """Mixture weights of the scene layouts the sampler draws (normalised when used).

    ontop: the toy dropped onto the other object; inside: into it (containers only);
    beside: anywhere else in the workspace; behind: the toy behind the other object as seen
    from the robot (obstacles between robot and toy, rake heads near the toy).
    """

    ontop: float = 0.0
    inside: float = 0.0
    beside: float = 1.0
    behind: float = 0.0

    def __post_init__(self) -> None:
        for name in ("ontop", "inside", "beside", "behind"):
            non_negative(getattr(self, name), name)
        require(self.ontop + self.inside + self.beside + self.behind > 0, "ontop",
                "placement weights must not all be zero")


@dataclass
class ActionConfig:
    program: str = ""
    partner: str = "base"
    placement: PlacementConfig = field(default_factory=PlacementConfig)

    def __post_init__(self) -> None:
        require(self.partner in PARTNERS, "partner",
                f"must be one of {', '.join(PARTNERS)}, got {self.partner!r}")

    @classmethod
    def schema_for(cls, data: Any) -> type:
        """The concrete schema of an action mapping, chosen by its `program` key."""
        program = data.get("program") if isinstance(data, dict) else None
        if program not in ACTION_SCHEMAS:
            from meansend.errors import ConfigError

            raise ConfigError(f"program: unknown motor program {program!r} "
                              f"(known: {', '.join(ACTION_SCHEMAS)})")
        return ACTION_SCHEMAS[program]


@dataclass
class PullConfig(ActionConfig):
    program: str = "pull"
    drag_distance: float = 0.25
    success_distance: float = 0.15

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.drag_distance, "drag_distance")
        positive(self.success_distance, "success_distance")


@dataclass
class PushConfig(ActionConfig):
    program: str = "push"
    push_distance: float = 0.25
    success_distance: float = 0.15

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.push_distance, "push_distance")
        positive(self.success_distance, "success_distance")


@dataclass
class LiftConfig(ActionConfig):
    program: str = "lift"
    lift_height: float = 0.20
    success_rise: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.lift_height, "lift_height")
        positive(self.success_rise, "success_rise")


@dataclass
class PourConfig(ActionConfig):
    program: str = "pour"
    lift_height: float = 0.15
    tilt_deg: float = 120.0
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.lift_height, "lift_height")
        require(0 < self.tilt_deg <= 180, "tilt_deg", f"must be in (0, 180], got {self.tilt_deg}")
        positive(self.success_distance, "success_distance")


@dataclass
class TakeConfig(ActionConfig):
    program: str = "take"
    lift_height: float = 0.20
    success_rise: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.lift_height, "lift_height")
        positive(self.success_rise, "success_rise")


@dataclass
class PutConfig(ActionConfig):
    program: str = "put"
    carry_height: float = 0.25

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.carry_height, "carry_height")


@dataclass
class UnobstructConfig(ActionConfig):
    program: str = "unobstruct"
    partner: str = "obstacle"
    push_distance: float = 0.30
    max_toy_motion: float = 0.05

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.push_distance, "push_distance")
        positive(self.max_toy_motion, "max_toy_motion")


@dataclass
class RakePullConfig(ActionConfig):
    program: str = "rake-pull"
    partner: str = "rake"
    drag_distance: float = 0.40
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.drag_distance, "drag_distance")
        positive(self.success_distance, "success_distance")


@dataclass
class RakePushConfig(ActionConfig):
    program: str = "rake-push"
    partner: str = "rake"
    push_distance: float = 0.30
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(self.push_distance, "push_distance")
        positive(self.success_distance, "success_distance")


ACTION_SCHEMAS: dict[str, type[ActionConfig]] = {
    "pull": PullConfig,
    "push": PushConfig,
    "lift": LiftConfig,
    "pour": PourConfig,
    "take": TakeConfig,
    "put": PutConfig,
    "unobstruct": UnobstructConfig,
    "rake-pull": RakePullConfig,
    "rake-push": RakePushConfig,
}

__all__ = ["ACTION_SCHEMAS", "ActionConfig", "PlacementConfig", "fraction"]
