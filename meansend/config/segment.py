"""Schema of the `segment` section: colour segmentation and back-projection."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import require


@dataclass
class SegmentConfig:
    min_points: int = 50

    def __post_init__(self) -> None:
        require(self.min_points >= 1, "min_points", f"must be >= 1, got {self.min_points}")
