"""URDF text for rigid objects made of primitive parts.

pybullet's `createCollisionShapeArray` silently keeps 16 sub-shapes and its visual twin
crashes at 17 or more, so every object is written as a one-link URDF with one <collision>
(and, when rendering, one <visual>) element per part: the URDF loader has no such limit.
Lengths are metres in the object's frame (origin at the centre of its footprint, on its
bottom face; x forward, z up).
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np


@dataclass(frozen=True)
class Part:
    """One primitive of an object.

    kind: "box" (size = full x, y, z), "cylinder" (size = radius, length along local z),
    "sphere" (size = radius,) or "mesh" (size = x, y, z scale of `mesh`, an absolute path).
    xyz, rpy: the part's pose in the object frame (metres, radians).
    """

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mesh: str = ""


def _fmt(values) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)


def _geometry(part: Part) -> str:
    if part.kind == "box":
        return f"<box size={quoteattr(_fmt(part.size))}/>"
    if part.kind == "cylinder":
        return f"<cylinder radius=\"{part.size[0]:.6g}\" length=\"{part.size[1]:.6g}\"/>"
    if part.kind == "sphere":
        return f"<sphere radius=\"{part.size[0]:.6g}\"/>"
    if part.kind == "mesh":
        return f"<mesh filename={quoteattr(part.mesh)} scale={quoteattr(_fmt(part.size))}/>"
    raise ValueError(f"unknown part kind {part.kind!r}")


def object_urdf(name: str, parts: tuple[Part, ...], *, mass: float,
                com: np.ndarray, inertia: np.ndarray, friction: float,
                rolling_friction: float, rgba: tuple[float, float, float, float] | None) -> str:
    """A one-link URDF; `rgba` None writes no visual elements (physics only, faster to load).

    com: (3,) metres, object frame; inertia: (3,) principal moments, kg m^2, about the com.
    """
    lines = [f'<?xml version="1.0"?>\n<robot name={quoteattr(name)}>', '<link name="base">',
             f'<contact><lateral_friction value="{friction:.6g}"/>'
             f'<rolling_friction value="{rolling_friction:.6g}"/>'
             f'<spinning_friction value="{rolling_friction:.6g}"/></contact>',
             f'<inertial><origin xyz={quoteattr(_fmt(com))} rpy="0 0 0"/>'
             f'<mass value="{mass:.6g}"/>'
             f'<inertia ixx="{inertia[0]:.6g}" ixy="0" ixz="0" iyy="{inertia[1]:.6g}" iyz="0" '
             f'izz="{inertia[2]:.6g}"/></inertial>']
    for part in parts:
        origin = f"<origin xyz={quoteattr(_fmt(part.xyz))} rpy={quoteattr(_fmt(part.rpy))}/>"
        geometry = _geometry(part)
        lines.append(f"<collision>{origin}<geometry>{geometry}</geometry></collision>")
        if rgba is not None:
            lines.append(f"<visual>{origin}<geometry>{geometry}</geometry>"
                         f"<material name=\"role\"><color rgba={quoteattr(_fmt(rgba))}/>"
                         "</material></visual>")
    lines += ["</link>", "</robot>", ""]
    return "\n".join(lines)
