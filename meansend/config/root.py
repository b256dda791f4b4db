"""The root of the params tree and the sections that belong to no single stage."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from meansend.config.action import ActionConfig
from meansend.config.checks import non_negative, require
from meansend.config.featurize import FeaturizeConfig
from meansend.config.learning import (
    BalanceConfig,
    CorrelateConfig,
    EvaluateConfig,
    TrainConfig,
)
from meansend.config.render import RenderConfig
from meansend.config.segment import SegmentConfig
from meansend.config.simulate import SimulateConfig


@dataclass
class PathsConfig:
    """Where each stage writes, relative to the repository root (the dvc.yaml files pass these)."""

    simulate: str = "data/simulate"
    render: str = "data/render"
    segment: str = "data/segment"
    featurize: str = "data/featurize"
    balance: str = "data/balance"
    train: str = "data/train"
    models: str = "models"
    reports: str = "reports"
    figures: str = "reports/figures"
    rerun: str = "reports/rerun"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            require(getattr(self, f.name).strip() != "", f.name,
                    "must be a path (relative to the repository root), got an empty string")


@dataclass
class RerunConfig:
    """How many sample scenes per action each stage records (scene ids 0 .. samples-1)."""

    samples: int = 3

    def __post_init__(self) -> None:
        non_negative(self.samples, "samples")


@dataclass
class Config:
    profile: str = "default"
    conf_digest: str = ""  # which conf/ this was composed from (meansend.config.digest)
    seed: int = 0
    paths: PathsConfig = field(default_factory=PathsConfig)
    rerun: RerunConfig = field(default_factory=RerunConfig)
    actions: dict[str, ActionConfig] = field(default_factory=dict)
    simulate: SimulateConfig = field(default_factory=SimulateConfig)
    render: RenderConfig = field(default_factory=RenderConfig)
    segment: SegmentConfig = field(default_factory=SegmentConfig)
    featurize: FeaturizeConfig = field(default_factory=FeaturizeConfig)
    balance: BalanceConfig = field(default_factory=BalanceConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    correlate: CorrelateConfig = field(default_factory=CorrelateConfig)

    def __post_init__(self) -> None:
        non_negative(self.seed, "seed")
        require(bool(self.actions), "actions", "at least one action must be configured")
        # checked here, not in correlate: the pipeline would train every action first
        require(self.correlate.space in self.train.spaces, "correlate.space",
                f"{self.correlate.space!r} is not one of train.spaces "
                f"({', '.join(self.train.spaces)})")

    def action(self, name: str) -> ActionConfig:
        """The config of action `name`; an unknown name is a ConfigError listing the known ones."""
        require(name in self.actions, f"actions.{name}",
                f"unknown action (known: {', '.join(self.actions)})")
        return self.actions[name]

    def trials(self, name: str) -> int:
        """Trials of action `name`: its own `trials`, else `simulate.trials`."""
        own = self.action(name).trials
        return self.simulate.trials if own is None else own
