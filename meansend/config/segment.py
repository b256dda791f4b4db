"""Schema of the `segment` section: colour segmentation and back-projection (DESIGN section 4)."""

from __future__ import annotations

from dataclasses import dataclass

from meansend.config.checks import non_negative, require


@dataclass
class SegmentConfig:
    """min_points: an object with fewer depth points is dropped, with its reason.
    max_chroma_distance: how far (in (r, g) chromaticity) a pixel may be from its palette colour.
    min_brightness: darker pixels (R + G + B, 0..765) have no reliable chromaticity: never objects.
    erode_px: the colour mask is eroded by this many pixels before back-projection, to keep
    the depth of neighbours that lateral noise moved onto the object's rim out of its cloud."""

    min_points: int = 20
    max_chroma_distance: float = 0.06
    min_brightness: int = 60
    erode_px: int = 0

    def __post_init__(self) -> None:
        require(self.min_points >= 1, "min_points", f"must be >= 1, got {self.min_points}")
        require(0.0 < self.max_chroma_distance <= 1.0, "max_chroma_distance", "must be in (0, 1]")
        require(0 <= self.min_brightness <= 765, "min_brightness", "must be in [0, 765]")
        non_negative(self.erode_px, "erode_px")
