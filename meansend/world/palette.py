"""The known object colours (docs/SPEC.md sections 2 and 5), assigned by role.

A scene's `other` object takes a colour of `OTHER`, its toy one of `TOY`, drawn per scene;
segmentation looks for these colours only. The table, floor and robot are grey or brown,
far from every palette colour in RGB, so colour thresholds never confuse them.
Colours are (3,) uint8 RGB.
"""

from __future__ import annotations

OTHER: dict[str, tuple[int, int, int]] = {
    "blue": (30, 80, 220),
    "green": (40, 180, 60),
    "yellow": (230, 210, 30),
}
TOY: dict[str, tuple[int, int, int]] = {
    "red": (220, 30, 30),
    "orange": (240, 130, 20),
    "magenta": (210, 40, 200),
}
PALETTE: dict[str, tuple[int, int, int]] = {**OTHER, **TOY}

TABLE: tuple[int, int, int] = (150, 130, 110)
FLOOR: tuple[int, int, int] = (90, 90, 90)
ROBOT: tuple[int, int, int] = (200, 200, 200)


def rgba(colour: tuple[int, int, int]) -> tuple[float, float, float, float]:
    """A uint8 RGB colour as pybullet's float RGBA, opaque."""
    return (colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0, 1.0)
