"""Schemas of the learning sections: `balance`, `train`, `evaluate`, `correlate`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from meansend.config.checks import require

SPACES = ("pca", "1d", "2d", "3d")


@dataclass
class BalanceConfig:
    test_fraction: float = 0.25

    def __post_init__(self) -> None:
        require(0 < self.test_fraction < 1, "test_fraction", "must be in (0, 1)")


@dataclass
class TrainConfig:
    spaces: list[str] = field(default_factory=lambda: list(SPACES))
    min_size: int = 10
    max_size: int = 3000
    sizes: int = 8
    repeats: int = 5
    estimator: dict[str, Any] = field(default_factory=lambda: {
        "_target_": "sklearn.ensemble.RandomForestClassifier", "n_estimators": 100})

    def __post_init__(self) -> None:
        for i, space in enumerate(self.spaces):
            require(space in SPACES, f"spaces[{i}]", f"unknown space {space!r} (known: {SPACES})")
        require(2 <= self.min_size <= self.max_size, "min_size", "must satisfy 2 <= min_size <= max_size")
        require(self.sizes >= 1, "sizes", "must be >= 1")
        require(self.repeats >= 1, "repeats", "must be >= 1")
        require("_target_" in self.estimator, "estimator._target_", "missing estimator class")


@dataclass
class EvaluateConfig:
    ci: float = 0.95


@dataclass
class CorrelateConfig:
    space: str = "2d"

    def __post_init__(self) -> None:
        require(self.space in SPACES, "space", f"unknown space {self.space!r} (known: {SPACES})")
