"""The Kinect model on scenes rendered by pybullet's TinyRenderer (plain primitives, own client)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet
import pytest

from meansend.config.render import CameraConfig, LightConfig, NoiseConfig, RenderConfig
from meansend.sensor import backproject, camera_from_config, read_out, render_view
from meansend.world.bullet import BulletClient, connect_direct

LIGHT = LightConfig()


@pytest.fixture
def client():
    c = connect_direct()
    yield c
    c.disconnect()


def add_box(c: BulletClient, half, position, rgb=(220, 30, 30)) -> int:
    visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=list(half),
                                 rgbaColor=[v / 255 for v in rgb] + [1.0])
    return c.createMultiBody(0.0, -1, visual, basePosition=list(position))


def box_distance(points: np.ndarray, centre, half) -> np.ndarray:
    """Unsigned distance (N,) metres of points (N, 3) to the surface of an axis-aligned box."""
    q = np.abs(points - np.asarray(centre)) - np.asarray(half)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    return np.abs(outside + np.minimum(q.max(axis=1), 0.0))


def test_noise_off_box_points_lie_on_its_surface(client) -> None:
    camera = camera_from_config(dataclasses.replace(RenderConfig().camera, width=320, height=240,
                                                    focal_px=290.0))
    add_box(client, (1.0, 1.0, 0.01), (0.8, 0.0, -0.01), rgb=(150, 130, 110))  # the table
    half, centre = (0.06, 0.1, 0.05), (0.7, 0.15, 0.05)
    box = add_box(client, half, centre)
    view = render_view(client, camera, LIGHT)
    frame = read_out(view, camera, NoiseConfig().only(), np.random.default_rng(0))
    points = backproject(frame.depth, view.body == box, camera)
    assert len(points) > 300
    assert box_distance(points, centre, half).max() < 0.005
    # the table's points lie on z = 0, also at the image's edges
    table = backproject(frame.depth, view.body == 0, camera)
    assert np.abs(table[:, 2]).max() < 0.005


@pytest.mark.parametrize("distance", [1.0, 2.0])
def test_rendered_plane_residual_within_20_percent_of_the_axial_formula(client, distance) -> None:
    # The Kinect looks along +x at a wall facing it: every pixel's depth is `distance`.
    cfg = CameraConfig(position=[0.0, 0.0, 0.5], target=[1.0, 0.0, 0.5], width=160, height=120,
                       focal_px=145.0)
    camera = camera_from_config(cfg)
    add_box(client, (0.01, 3.0, 3.0), (distance + 0.01, 0.0, 0.5))
    view = render_view(client, camera, LIGHT)
    np.testing.assert_allclose(view.depth, distance, rtol=1e-4)
    frame = read_out(view, camera, NoiseConfig().only("axial"), np.random.default_rng(11))
    residual = frame.depth - view.depth
    expected = 0.0012 + 0.0019 * (distance - 0.4) ** 2
    assert np.isfinite(residual).all()
    assert abs(np.std(residual) / expected - 1.0) < 0.2


def test_rendered_box_casts_a_projector_shadow_and_loses_its_edges(client) -> None:
    cfg = CameraConfig(position=[0.0, 0.0, 0.5], target=[1.0, 0.0, 0.5], width=160, height=120,
                       focal_px=145.0)
    camera = camera_from_config(cfg)
    add_box(client, (0.01, 3.0, 3.0), (2.01, 0.0, 0.5))
    box = add_box(client, (0.05, 0.15, 0.15), (1.2, 0.0, 0.5))
    view = render_view(client, camera, LIGHT)
    noise = NoiseConfig().only("shadow", "grazing")
    frame = read_out(view, camera, noise, np.random.default_rng(0))
    lost = np.isnan(frame.depth)
    columns = np.nonzero(view.body[60] == box)[0]
    left, right = columns.min(), columns.max()
    # the wall left of the box is in the projector's shadow (image x points to +y: left is -y)
    gap = camera.intrinsics.fx * 0.075 * (1 / 1.15 - 1 / 2.0)
    assert lost[60, left - int(gap) + 1: left].all()
    assert not lost[60, right + 3: right + 10].any()
    assert lost[60, [left, right]].all() and not lost[60, left + 2: right - 1].any()
