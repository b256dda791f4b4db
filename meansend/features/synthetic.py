"""Synthetic object-pair clouds for testing and benchmarking the features without a simulator.

Sampled surfaces (uniform by area) of boxes, cylinders and spheres with Gaussian noise, in
the robot frame, metres: a toy `inside` an open container, `ontop` of a plate, board or box,
or `beside` any of them on the table (z = 0). Bottom faces, which rest on the table or the
container's floor and a camera above never sees, are left out. All draws come from the
`numpy.random.Generator` passed in.
"""

from __future__ import annotations

import numpy as np

RELATIONS = ("inside", "ontop", "beside")
NOISE = 0.002
"""Metres: standard deviation of the noise added to every coordinate."""


def box_surface(rng: np.random.Generator, n: int, size: np.ndarray, *,
                top: bool = True) -> np.ndarray:
    """(n, 3) points on a box of `size` (3,) metres centred at the origin, no bottom face."""
    sx, sy, sz = size
    faces = [(sy * sz, 0), (sy * sz, 0), (sx * sz, 1), (sx * sz, 1)]
    faces += [(sx * sy, 2)] if top else []
    areas = np.array([f[0] for f in faces])
    face = rng.choice(len(faces), size=n, p=areas / areas.sum())
    points = (rng.random((n, 3)) - 0.5) * size
    for k, (_, axis) in enumerate(faces):
        sign = 1.0 if axis == 2 or k % 2 == 0 else -1.0
        points[face == k, axis] = sign * size[axis] / 2
    return points


def cylinder_surface(rng: np.random.Generator, n: int, radius: float, height: float, *,
                     top: bool = True) -> np.ndarray:
    """(n, 3) points on an upright cylinder centred at the origin, no bottom disc."""
    side, cap = 2 * np.pi * radius * height, (np.pi * radius ** 2 if top else 0.0)
    on_side = rng.random(n) < side / (side + cap)
    angle = rng.random(n) * 2 * np.pi
    r = np.where(on_side, radius, radius * np.sqrt(rng.random(n)))
    z = np.where(on_side, (rng.random(n) - 0.5) * height, height / 2)
    return np.stack([r * np.cos(angle), r * np.sin(angle), z], axis=1)


def container_surface(rng: np.random.Generator, n: int, radius: float,
                      height: float) -> np.ndarray:
    """(n, 3) points of an open cylindrical container (wall and inner floor), base at z = 0."""
    wall, floor = 2 * np.pi * radius * height, np.pi * radius ** 2
    on_wall = rng.random(n) < wall / (wall + floor)
    angle = rng.random(n) * 2 * np.pi
    r = np.where(on_wall, radius, radius * np.sqrt(rng.random(n)))
    z = np.where(on_wall, rng.random(n) * height, 0.005)
    return np.stack([r * np.cos(angle), r * np.sin(angle), z], axis=1)


def sphere_surface(rng: np.random.Generator, n: int, radius: float) -> np.ndarray:
    """(n, 3) points on a sphere centred at the origin."""
    v = rng.normal(size=(n, 3))
    return radius * v / np.linalg.norm(v, axis=1, keepdims=True)


def toy_cloud(rng: np.random.Generator, n: int) -> tuple[np.ndarray, float]:
    """A random toy centred at the origin and its height: (n, 3) metres, float metres."""
    kind = rng.integers(3)
    if kind == 0:
        size = rng.uniform(0.03, 0.06, 3)
        return box_surface(rng, n, size), size[2]
    if kind == 1:
        height = rng.uniform(0.03, 0.08)
        return cylinder_surface(rng, n, rng.uniform(0.015, 0.03), height), height
    radius = rng.uniform(0.02, 0.035)
    return sphere_surface(rng, n, radius), 2 * radius


def synthetic_scene(rng: np.random.Generator, relation: str, n_other: int = 1000,
                    n_toy: int = 500) -> tuple[np.ndarray, np.ndarray]:
    """Clouds (a, b) of the other object and a toy in `relation`, robot frame, metres."""
    toy, toy_height = toy_cloud(rng, n_toy)
    if relation == "inside":
        radius, height = rng.uniform(0.07, 0.13), rng.uniform(0.06, 0.12)
        other = container_surface(rng, n_other, radius, height)
        reach = radius - 0.035
        toy_at = np.array([*rng.uniform(-reach, reach, 2) / np.sqrt(2), 0.005 + toy_height / 2])
    else:
        if rng.random() < 0.5:
            size = np.array([rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.3), rng.uniform(0.01, 0.08)])
            other = box_surface(rng, n_other, size) + [0, 0, size[2] / 2]
            half, height = size[:2] / 2, size[2]
        else:
            radius, height = rng.uniform(0.07, 0.15), rng.uniform(0.01, 0.04)
            other = cylinder_surface(rng, n_other, radius, height) + [0, 0, height / 2]
            half = np.array([radius, radius]) / np.sqrt(2)
        if relation == "ontop":
            xy = rng.uniform(-1, 1, 2) * np.maximum(half - 0.03, 0.0)
            toy_at = np.array([*xy, height + toy_height / 2])
        elif relation == "beside":
            angle = rng.uniform(0, 2 * np.pi)
            gap = np.linalg.norm(half) + rng.uniform(0.05, 0.3)
            toy_at = np.array([gap * np.cos(angle), gap * np.sin(angle), toy_height / 2])
        else:
            raise ValueError(f"unknown relation {relation!r} (known: {', '.join(RELATIONS)})")
    yaw = rng.uniform(-np.pi, np.pi)
    rot = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    place = np.array([rng.uniform(0.3, 1.0), rng.uniform(-0.5, 0.5), 0.0])
    a = other @ rot.T + place + rng.normal(0, NOISE, other.shape)
    b = (toy + toy_at) @ rot.T + place + rng.normal(0, NOISE, toy.shape)
    return a, b
