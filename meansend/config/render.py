"""Schema of the `render` section: the simulated Kinect v1 and its noise model."""

from __future__ import annotations

from dataclasses import dataclass, field

from meansend.config.checks import positive, require


@dataclass
class CameraConfig:
    position: list[float] = field(default_factory=lambda: [2.3, 0.0, 1.6])
    target: list[float] = field(default_factory=lambda: [0.7, 0.0, 0.0])
    width: int = 640
    height: int = 480
    focal_px: float = 580.0
    near: float = 0.8
    far: float = 4.0

    def __post_init__(self) -> None:
        require(len(self.position) == 3, "position", "must have 3 values")
        require(len(self.target) == 3, "target", "must have 3 values")
        require(self.width >= 8 and self.height >= 8, "width", "image must be at least 8 x 8")
        positive(self.focal_px, "focal_px")
        require(0 < self.near < self.far, "near", "must satisfy 0 < near < far")


@dataclass
class RenderConfig:
    camera: CameraConfig = field(default_factory=CameraConfig)
