"""The 29 objects of docs/SPEC.md section 2, as parts in their own frame, with sizes and masses.

Frame of every object except the rakes: origin at the centre of its footprint on its bottom
face, z up, so an upright object rests at z = 0. A rake's frame is its mount on the robot's
flange: the handle runs along +x, its head is at the far end, tines hang down (-z).
Containers carry their opening (inner half extents in x, y, or an inner radius) and rim
height, which the `inside` relation and the sampler use. Lengths in metres, masses in kg.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet_data

from meansend.world.urdf import Part

# Containers are glazed or smooth plastic: bullet multiplies the two frictions of a contact,
# so a toy (0.6) slides in them at 0.24, out of a container tipped past about 15 degrees.
GLAZE_FRICTION = 0.4


@dataclass(frozen=True)
class ObjectSpec:
    """One object: parts, mass, surface friction and, for containers, the opening.

    opening: () for no opening, (r,) an inner radius, (hx, hy) inner half extents (metres).
    rim: height of the rim above the bottom (metres); 0 for non-containers.
    """

    name: str
    parts: tuple[Part, ...]
    mass: float
    friction: float = 0.6
    rolling_friction: float = 0.001
    opening: tuple[float, ...] = ()
    rim: float = 0.0
    head_x: float = 0.0  # rakes: x of the head in the mount frame
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def container(self) -> bool:
        return bool(self.opening)

    @functools.cached_property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64, metres, object frame: the min and max corner of all parts."""
        return _bounds(self.footprint)

    @functools.cached_property
    def footprint(self) -> np.ndarray:
        """(K, 3) float64, metres, object frame: points on the parts' outlines (box
        corners, 16 points round each cylinder's rims, mesh vertices)."""
        return np.concatenate([_part_points(p) for p in self.parts])

    @property
    def com(self) -> np.ndarray:
        """(3,) float64: centre of mass, taken at the bounds' centre, lowered for containers."""
        lo, hi = self.bounds
        centre = (lo + hi) / 2
        if self.container:
            centre[2] = lo[2] + 0.3 * (hi[2] - lo[2])
        return centre

    @property
    def inertia(self) -> np.ndarray:
        """(3,) principal moments of the bounding box of uniform density, kg m^2."""
        e = self.bounds[1] - self.bounds[0]
        return self.mass / 12.0 * np.array([e[1]**2 + e[2]**2, e[0]**2 + e[2]**2,
                                            e[0]**2 + e[1]**2])


def _rot(rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@functools.cache
def _mesh_vertices(path: str) -> np.ndarray:
    rows = [line.split()[1:4] for line in Path(path).read_text().splitlines()
            if line.startswith("v ")]
    return np.array(rows, dtype=np.float64)


def _part_points(part: Part) -> np.ndarray:
    if part.kind == "box":
        h = np.array(part.size) / 2
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    elif part.kind == "cylinder":
        r, half = part.size[0], part.size[1] / 2
        ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        ring = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
        local = np.concatenate([np.c_[ring, np.full(16, -half)], np.c_[ring, np.full(16, half)]])
    elif part.kind == "sphere":
        r = part.size[0]
        local = np.array([[sx, sy, sz] for sx in (-r, r) for sy in (-r, r) for sz in (-r, r)])
    else:
        local = _mesh_vertices(part.mesh) * np.array(part.size)
    return local @ _rot(part.rpy).T + np.array(part.xyz)


def _bounds(points: np.ndarray) -> np.ndarray:
    """(2, 3): the min and max corner of `points` (K, 3)."""
    return np.stack([points.min(axis=0), points.max(axis=0)])


def _box(sx, sy, sz, x=0.0, y=0.0, z=None, yaw=0.0) -> Part:
    """A box resting on z = 0 unless `z` (its centre height) is given."""
    return Part("box", (sx, sy, sz), (x, y, sz / 2 if z is None else z), (0.0, 0.0, yaw))


def _cyl(r, h, x=0.0, y=0.0, z=None) -> Part:
    return Part("cylinder", (r, h), (x, y, h / 2 if z is None else z))


def _round_container(name, radius, height, wall, floor, mass, segments, handles=0, **kw):
    """A floor disc and `segments` wall staves on a circle (a polygonal bowl, pot or cup)."""
    parts = [_cyl(radius, floor)]
    stave = 2 * radius * math.tan(math.pi / segments) + 0.002
    for k in range(segments):
        a = 2 * math.pi * k / segments
        rc = radius - wall / 2
        parts.append(Part("box", (wall, stave, height - floor),
                          (rc * math.cos(a), rc * math.sin(a), floor + (height - floor) / 2),
                          (0.0, 0.0, a)))
    for k in range(handles):
        side = 1 if k == 0 else -1
        parts.append(_box(0.03, 0.02, 0.015, x=0.0, y=side * (radius + 0.012), z=height * 0.8))
    return ObjectSpec(name, tuple(parts), mass, opening=(radius - wall,), rim=height,
                      friction=GLAZE_FRICTION, **kw)


def _box_container(name, sx, sy, height, wall, floor, mass, slats=1, posts=False, **kw):
    """A floor and four walls; `slats` > 1 splits each wall into spaced boards (a crate)."""
    parts = [_box(sx, sy, floor)]
    board = (height - floor) / (2 * slats - 1) if slats > 1 else height - floor
    for s in range(slats):
        z = floor + board / 2 + 2 * s * board
        parts += [_box(sx, wall, board, y=(sy - wall) / 2, z=z),
                  _box(sx, wall, board, y=-(sy - wall) / 2, z=z),
                  _box(wall, sy - 2 * wall, board, x=(sx - wall) / 2, z=z),
                  _box(wall, sy - 2 * wall, board, x=-(sx - wall) / 2, z=z)]
    if posts:
        for px in (-1, 1):
            for py in (-1, 1):
                parts.append(_box(wall * 1.5, wall * 1.5, height,
                                  x=px * (sx / 2 - wall), y=py * (sy / 2 - wall)))
    return ObjectSpec(name, tuple(parts), mass, opening=(sx / 2 - wall, sy / 2 - wall),
                      rim=height, friction=GLAZE_FRICTION, **kw)


def _mesh(file: str, scale: float, rpy=(math.pi / 2, 0.0, 0.0)) -> Part:
    """A pybullet_data mesh, shifted so that its footprint is centred and its bottom at z = 0."""
    path = str(Path(pybullet_data.getDataPath()) / file)
    part = Part("mesh", (scale, scale, scale), (0.0, 0.0, 0.0), rpy, path)
    lo, hi = _bounds(_part_points(part))
    shift = (-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2])
    return Part("mesh", part.size, shift, rpy, path)


def _prism(side: float, length: float) -> tuple[Part, ...]:
    """A triangular prism lying on a face, ridge up, along y: a flat box and, on it, a box
    turned 45 degrees about y whose lower half sinks into the flat one (no mesh file)."""
    h = side * math.sqrt(3) / 2
    ridge = side / math.sqrt(2)
    return (_box(side, length, h * 0.35),
            Part("box", (ridge * 0.8, length, ridge * 0.8), (0.0, 0.0, h * 0.45),
                 (0.0, math.pi / 4, 0.0)))


def _rake(name, handle, head_width, tine=0.07, head_offset=0.0, mass=0.4) -> ObjectSpec:
    """Mount at the origin; a short shaft down, the handle along +x, the head across it."""
    shaft = 0.06
    parts = [_box(0.03, 0.03, shaft, x=0.0, z=-shaft / 2),
             _box(handle, 0.025, 0.025, x=handle / 2, z=-shaft - 0.0125)]
    if head_width > 0:
        parts.append(_box(0.03, head_width, tine, x=handle, y=head_offset,
                          z=-shaft - 0.025 - tine / 2 + 0.0125))
    return ObjectSpec(name, tuple(parts), mass, friction=0.8, head_x=handle)


def _build() -> dict[str, ObjectSpec]:
    objects = [
        # bases, supports and containers
        ObjectSpec("plate", (_cyl(0.12, 0.015),), 0.35),
        ObjectSpec("saucer", (_cyl(0.08, 0.012),), 0.15),
        ObjectSpec("board", (_box(0.32, 0.22, 0.02),), 0.6),
        ObjectSpec("tray", (_box(0.36, 0.26, 0.008),
                            _box(0.36, 0.012, 0.025, y=0.124), _box(0.36, 0.012, 0.025, y=-0.124),
                            _box(0.012, 0.236, 0.025, x=0.174),
                            _box(0.012, 0.236, 0.025, x=-0.174)), 0.5),
        _round_container("bowl", 0.09, 0.075, 0.008, 0.01, 0.35, 12),
        _box_container("bin", 0.26, 0.20, 0.17, 0.01, 0.01, 0.7),
        _box_container("crate", 0.36, 0.26, 0.15, 0.012, 0.012, 0.9, slats=3),
        _round_container("pot", 0.11, 0.12, 0.01, 0.012, 1.0, 16, handles=2),
        _round_container("cup", 0.045, 0.095, 0.006, 0.008, 0.15, 10, handles=1),
        # toys
        ObjectSpec("die", (_box(0.03, 0.03, 0.03),), 0.03),
        ObjectSpec("small cube", (_box(0.05, 0.05, 0.05),), 0.08),
        ObjectSpec("ball", (Part("sphere", (0.032,), (0.0, 0.0, 0.032)),), 0.06,
                   rolling_friction=0.0005),
        ObjectSpec("cylinder", (_cyl(0.025, 0.09),), 0.1),
        ObjectSpec("prism", _prism(0.06, 0.07), 0.07),
        ObjectSpec("lego brick", (_box(0.064, 0.032, 0.0192),
                                  *[_cyl(0.0048, 0.0034, x=-0.024 + 0.016 * i, y=0.008 * s,
                                         z=0.0209) for i in range(4) for s in (-1, 1)]), 0.03),
        ObjectSpec("jenga block", (_box(0.075, 0.025, 0.015),), 0.02),
        ObjectSpec("duck", (_mesh("duck_vhacd.obj", 0.06),), 0.08, friction=0.8),
        ObjectSpec("teddy", (_mesh("teddy2_VHACD_CHs.obj", 0.1),), 0.1, friction=0.9),
        # obstacles
        ObjectSpec("wall", (_box(0.05, 0.40, 0.20),), 2.0),
        ObjectSpec("block", (_box(0.15, 0.15, 0.15),), 1.5),
        ObjectSpec("column", (_cyl(0.05, 0.30),), 1.0),
        ObjectSpec("fence", (*[_box(0.03, 0.03, 0.16, y=-0.21 + 0.105 * i) for i in range(5)],
                             _box(0.02, 0.45, 0.03, z=0.06), _box(0.02, 0.45, 0.03, z=0.13)), 0.8),
        ObjectSpec("L-barrier", (_box(0.05, 0.32, 0.15), _box(0.18, 0.05, 0.15, x=0.065, y=0.135)),
                   1.6),
        ObjectSpec("cone", tuple(_cyl(0.08 * (1 - k / 6) + 0.01, 0.04, z=0.02 + 0.04 * k)
                                 for k in range(6)), 0.5),
        # rakes
        _rake("T-rake", 0.40, 0.30),
        _rake("wide rake", 0.40, 0.48, mass=0.5),
        _rake("short rake", 0.24, 0.24, mass=0.3),
        _rake("L-hook", 0.42, 0.16, head_offset=0.065),
        _rake("stick", 0.46, 0.0, mass=0.25),
    ]
    return {spec.name: spec for spec in objects}


OBJECTS: dict[str, ObjectSpec] = _build()

#: names by the category a scene's `other` object is drawn from, and the toys
CATEGORIES: dict[str, tuple[str, ...]] = {
    "base": ("plate", "saucer", "board", "tray", "bowl", "bin", "crate", "pot", "cup"),
    "toy": ("die", "small cube", "ball", "cylinder", "prism", "lego brick", "jenga block",
            "duck", "teddy", "cup"),
    "obstacle": ("wall", "block", "column", "fence", "L-barrier", "cone"),
    "rake": ("T-rake", "wide rake", "short rake", "L-hook", "stick"),
}
