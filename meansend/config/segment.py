"""Schema of the `segment` section: colour segmentation and back-projection (docs/SPEC.md section 6)."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import positive, require


@dataclass
class SegmentConfig:
    """min_points: an object with fewer depth points is dropped, with its reason.
    max_chroma_distance: how far (in (r, g) chromaticity) a pixel may be from its palette colour.
    min_brightness: darker pixels (R + G + B, 0..765) have no reliable chromaticity: never objects.
    rim_filter, rim_tolerance: drop the mask's rim pixels whose depth is more than
    `rim_tolerance` metres off that of their interior neighbours (the depth of the surface
    behind, moved onto the rim by lateral noise)."""

    min_points: int = 10
    max_chroma_distance: float = 0.06
    min_brightness: int = 60
    rim_filter: bool = True
    rim_tolerance: float = 0.02

    def __post_init__(self) -> None:
        require(self.min_points >= 1, "min_points", f"must be >= 1, got {self.min_points}")
        require(0.0 < self.max_chroma_distance <= 1.0, "max_chroma_distance", "must be in (0, 1]")
        require(0 <= self.min_brightness <= 765, "min_brightness", "must be in [0, 765]")
        positive(self.rim_tolerance, "rim_tolerance")
