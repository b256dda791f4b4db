"""Schemas of the learning sections: `balance`, `train`, `evaluate`, `correlate`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from meansend.config.checks import require

# The state spaces of meansend.learning.spaces (a test checks that the two agree).
SPACES = ("pca", "1d", "2d", "3d", "hist1d", "hist2d", "hist3d", "distance", "relation")
# One object of each category held out (see conf/balance/default.yaml for why these).
UNSEEN_OBJECTS = ("pot", "duck", "fence", "L-hook")
CALIBRATIONS = ("sigmoid", "isotonic", "none")


@dataclass
class BalanceConfig:
    test_fraction: float = 0.25
    caliper: float = 0.0
    unseen_objects: list[str] = field(default_factory=lambda: list(UNSEEN_OBJECTS))

    def __post_init__(self) -> None:
        require(0 < self.test_fraction < 1, "test_fraction", "must be in (0, 1)")
        require(self.caliper >= 0, "caliper", f"must be >= 0 metres, got {self.caliper!r}")
        # The names are checked against the 29 objects by the balance stage, the one reader
        # (meansend.learning.balance.check_objects): importing the world here would cost
        # every stage's params check a quarter of a second.
        require(len(set(self.unseen_objects)) == len(self.unseen_objects), "unseen_objects",
                "must not repeat an object")


@dataclass
class TrainConfig:
    spaces: list[str] = field(default_factory=lambda: list(SPACES))
    min_size: int = 10
    max_size: int = 3000
    sizes: int = 6
    repeats: int = 4
    estimator: dict[str, Any] = field(default_factory=lambda: {
        "_target_": "sklearn.ensemble.RandomForestClassifier", "n_estimators": 50})
    calibration: str = "sigmoid"
    calibration_folds: int = 5
    calibration_fraction: float = 0.25

    def __post_init__(self) -> None:
        require(self.calibration in CALIBRATIONS, "calibration",
                f"unknown method {self.calibration!r} (known: {CALIBRATIONS})")
        require(self.calibration_folds == 0 or self.calibration_folds >= 2, "calibration_folds",
                f"must be 0 (one held-out part) or >= 2, got {self.calibration_folds!r}")
        require(0 < self.calibration_fraction < 1, "calibration_fraction",
                f"must be in (0, 1), got {self.calibration_fraction!r}")
        require(len(self.spaces) > 0, "spaces", "must name at least one state space")
        require(len(set(self.spaces)) == len(self.spaces), "spaces", "must not repeat a space")
        for i, space in enumerate(self.spaces):
            require(space in SPACES, f"spaces[{i}]", f"unknown space {space!r} (known: {SPACES})")
        require(2 <= self.min_size <= self.max_size, "min_size", "must satisfy 2 <= min_size <= max_size")
        require(self.sizes >= 1, "sizes", "must be >= 1")
        require(self.repeats >= 1, "repeats", "must be >= 1")
        require("_target_" in self.estimator, "estimator._target_", "missing estimator class")


@dataclass
class EvaluateConfig:
    ci: float = 0.95
    bootstrap: int = 1000
    margin: float = 0.02
    ece_bins: int = 10

    def __post_init__(self) -> None:
        require(0 < self.ci < 1, "ci", f"must be in (0, 1), got {self.ci!r}")
        require(self.bootstrap >= 100, "bootstrap", f"must be >= 100, got {self.bootstrap!r}")
        require(0 < self.margin < 0.5, "margin", f"must be in (0, 0.5), got {self.margin!r}")
        require(self.ece_bins >= 2, "ece_bins", f"must be >= 2, got {self.ece_bins!r}")


@dataclass
class CorrelateConfig:
    space: str = "1d"
    threshold: float = 0.5

    def __post_init__(self) -> None:
        require(self.space in SPACES, "space", f"unknown space {self.space!r} (known: {SPACES})")
        require(0 < self.threshold < 1, "threshold", f"must be in (0, 1), got {self.threshold!r}")
