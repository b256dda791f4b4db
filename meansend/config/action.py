"""Schemas of the nine actions (`conf/action/<name>.yaml`, composed into `actions.<name>`).

Every action shares the scene layout mixture (`placement`), its partner category and how
long the world settles after the motion before the outcome is measured; each motor program
adds its own distances, angles and success thresholds (metres, degrees). `ACTION_SCHEMAS`
maps the `program` name to its class, so a tenth action adds one class here and one yaml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from meansend.config.checks import fraction, non_negative, positive, require

PARTNERS = ("base", "obstacle", "rake")
# the partner categories that hold a container, so that a toy can be placed `inside` one
# (meansend.world.objects; a test keeps the two in step)
CONTAINER_PARTNERS = ("base",)
HEAD_SIDES = ("far", "near")


@dataclass
class PlacementConfig:
    """Mixture weights of the scene layouts the sampler draws (normalised when used).

    ontop: the toy dropped onto the other object; inside: into it (containers only);
    beside: anywhere else in the workspace; behind: the toy behind the other object as seen
    from the robot (obstacles between robot and toy, rake heads next to the toy on the side
    the stroke works from).
    near: the share of `beside` draws that put the toy right next to the other object (a
    rake's head): at a random bearing about it, its footprint a gap uniform in
    [0, near_gap] metres clear of the other's. Their centroid distances overlap those of
    `ontop` and `inside` scenes, so that balancing by COG distance can match outcomes; what
    the physics then does to such a toy decides its label, as for every scene.
    spread: `ontop` and `inside` toys are dropped at an offset from the top's (the
    opening's) centre uniform within this share of the room it leaves them (its half
    extents less the toy's footprint radius), so that some land near its edge.
    """

    ontop: float = 0.0
    inside: float = 0.0
    beside: float = 1.0
    behind: float = 0.0
    near: float = 0.5
    near_gap: float = 0.08
    spread: float = 0.9

    def __post_init__(self) -> None:
        for name in ("ontop", "inside", "beside", "behind"):
            non_negative(getattr(self, name), name)
        require(self.ontop + self.inside + self.beside + self.behind > 0, "ontop",
                "placement weights must not all be zero")
        fraction(self.near, "near")
        fraction(self.spread, "spread")
        non_negative(self.near_gap, "near_gap")


def layout(**weights: float) -> Any:
    """A `placement` default: these weights (and near), the rest of PlacementConfig's."""
    return field(default_factory=lambda: PlacementConfig(**weights))


@dataclass
class ActionConfig:
    program: str = ""
    partner: str = "base"
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    wait_steps: int = 60  # at most this many physics steps after the motion (fewer once
    # both objects rest), before the outcome is measured
    trials: int | None = None  # this action's trials; None: `simulate.trials`. The paper
    # profile sets it per action, as each action's balanced pool grows at its own rate

    def __post_init__(self) -> None:
        require(self.partner in PARTNERS, "partner",
                f"must be one of {', '.join(PARTNERS)}, got {self.partner!r}")
        # a rake is placed to be held, and only the rake programs hold one
        rake = isinstance(self, RakeConfig)
        require(rake or self.partner != "rake", "partner",
                f"must not be 'rake' for program {self.program!r}: only the rake programs hold one")
        require(not rake or self.partner == "rake", "partner",
                f"must be 'rake' for program {self.program!r}, got {self.partner!r}")
        require(self.placement.inside == 0 or self.partner in CONTAINER_PARTNERS,
                "placement.inside", f"must be 0 for partner {self.partner!r}, which has no "
                f"container (only {', '.join(CONTAINER_PARTNERS)} has)")
        require(self.wait_steps >= 0, "wait_steps", f"must be >= 0, got {self.wait_steps}")
        require(self.trials is None or self.trials >= 1, "trials",
                f"must be >= 1 (or null: simulate.trials), got {self.trials}")

    def _positive(self, *names: str) -> None:
        for name in names:
            positive(getattr(self, name), name)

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
    """The closed gripper `margin` beyond the base's far edge at `tool_height`, dragged."""

    program: str = "pull"
    placement: PlacementConfig = layout(ontop=0.35, inside=0.15, beside=0.5)
    drag_distance: float = 0.25
    success_distance: float = 0.15
    margin: float = 0.045
    tool_height: float = 0.006

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("drag_distance", "success_distance", "margin", "tool_height")


@dataclass
class PushConfig(ActionConfig):
    program: str = "push"
    placement: PlacementConfig = layout(ontop=0.35, inside=0.15, beside=0.5)
    push_distance: float = 0.25
    success_distance: float = 0.15
    margin: float = 0.045
    tool_height: float = 0.006

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("push_distance", "success_distance", "margin", "tool_height")


@dataclass
class GraspConfig(ActionConfig):
    """Where the fingertips go: `grip_depth` below the object's top, never lower than
    `min_tool_height` above the table."""

    grip_depth: float = 0.03
    min_tool_height: float = 0.008

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("grip_depth", "min_tool_height")


@dataclass
class RimGraspConfig(GraspConfig):
    """A grasp of the base's near wall, aimed `rim_inset` inside its near edge, the fingers
    opened `rim_gap` apart."""

    rim_inset: float = 0.006
    rim_gap: float = 0.05

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("rim_inset", "rim_gap")


@dataclass
class LiftConfig(RimGraspConfig):
    program: str = "lift"
    placement: PlacementConfig = layout(ontop=0.3, inside=0.35, beside=0.35)
    lift_height: float = 0.20
    success_rise: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("lift_height", "success_rise")


@dataclass
class PourConfig(RimGraspConfig):
    program: str = "pour"
    wait_steps: int = 180
    placement: PlacementConfig = layout(ontop=0.3, inside=0.35, beside=0.35)
    lift_height: float = 0.15
    tilt_deg: float = 120.0
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("lift_height", "success_distance")
        require(0 < self.tilt_deg <= 180, "tilt_deg", f"must be in (0, 180], got {self.tilt_deg}")


@dataclass
class TakeConfig(GraspConfig):
    program: str = "take"
    placement: PlacementConfig = layout(ontop=0.3, inside=0.3, beside=0.4)
    grip_depth: float = 0.04
    lift_height: float = 0.20
    success_rise: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("lift_height", "success_rise")


@dataclass
class PutConfig(GraspConfig):
    """Carry `carry_height` above the base's top, release the toy `release_height` above it."""

    program: str = "put"
    placement: PlacementConfig = layout(ontop=0.2, inside=0.2, beside=0.6)
    grip_depth: float = 0.04
    carry_height: float = 0.25
    release_height: float = 0.03

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("carry_height", "release_height")


@dataclass
class UnobstructConfig(ActionConfig):
    program: str = "unobstruct"
    placement: PlacementConfig = layout(beside=0.5, behind=0.5, near=0.8)
    partner: str = "obstacle"
    push_distance: float = 0.30
    max_toy_motion: float = 0.05
    margin: float = 0.03
    tool_height: float = 0.04

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("push_distance", "max_toy_motion", "margin", "tool_height")


@dataclass
class RakeConfig(ActionConfig):
    """The rake is held with its tines `hold_height` above the table; a `behind` scene puts
    the head on the toy's `head_side` (far: beyond it, near: between robot and toy); the
    stroke runs with the tines `tine_clearance` above the table."""

    partner: str = "rake"
    placement: PlacementConfig = layout(beside=0.5, behind=0.5, near=0.8)
    hold_height: float = 0.12
    head_side: str = "far"
    tine_clearance: float = 0.005

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("hold_height", "tine_clearance")
        require(self.head_side in HEAD_SIDES, "head_side",
                f"must be one of {', '.join(HEAD_SIDES)}, got {self.head_side!r}")


@dataclass
class RakePullConfig(RakeConfig):
    program: str = "rake-pull"
    drag_distance: float = 0.40
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("drag_distance", "success_distance")


@dataclass
class RakePushConfig(RakeConfig):
    program: str = "rake-push"
    head_side: str = "near"
    push_distance: float = 0.30
    success_distance: float = 0.10

    def __post_init__(self) -> None:
        super().__post_init__()
        self._positive("push_distance", "success_distance")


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
