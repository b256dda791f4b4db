"""Colour segmentation and back-projection, on synthetic images and on a rendered scene."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from meansend.config.render import CameraConfig, LightConfig, NoiseConfig
from meansend.config.segment import SegmentConfig
from meansend.errors import ConfigError
from meansend.segmentation import (
    DROPPED_SCHEMA,
    OUT_OF_VIEW,
    POINTS_SCHEMA,
    TOO_FEW_POINTS,
    chromaticity,
    dropped_table,
    iou,
    object_clouds,
    points_table,
    segment_colours,
    segment_report,
)
from meansend.sensor import camera_from_config, read_out, render_view
from meansend.world import palette
from meansend.world.bullet import BulletClient, connect_direct

KNOWN = [*palette.PALETTE.values(), palette.TABLE, palette.FLOOR, palette.ROBOT]
TARGETS = {"other": palette.OTHER["blue"], "toy": palette.TOY["red"]}
SMALL = CameraConfig(width=160, height=120, focal_px=145.0)


def shaded(rgb, brightness: np.ndarray) -> np.ndarray:
    """(..., 3) uint8: colour `rgb` scaled by `brightness` (...,) as diffuse light does."""
    return np.clip(np.rint(np.asarray(rgb, float) * brightness[..., None]), 0, 255).astype(np.uint8)


def synthetic_image() -> tuple[np.ndarray, np.ndarray]:
    """A 60 x 80 table with a shaded blue base and a red toy: (colour, true labels)."""
    rng = np.random.default_rng(0)
    light = rng.uniform(0.6, 1.0, size=(60, 80))
    colour = shaded(palette.TABLE, light)
    truth = np.zeros((60, 80), dtype=np.uint8)
    truth[10:40, 5:45] = 1
    truth[20:30, 50:60] = 2
    truth[45:55, 10:20] = 0  # a robot-grey patch and a toy-palette colour of no role here
    colour[truth == 1] = shaded(TARGETS["other"], light[truth == 1])
    colour[truth == 2] = shaded(TARGETS["toy"], light[truth == 2])
    colour[45:55, 10:20] = shaded(palette.ROBOT, light[45:55, 10:20])
    colour[45:55, 60:70] = shaded(palette.TOY["orange"], light[45:55, 60:70])
    noisy = np.clip(colour + rng.normal(0.0, 2.0, colour.shape), 0, 255).astype(np.uint8)
    return noisy, truth


def test_chromaticity_ignores_brightness() -> None:
    rgb = np.array([[200, 100, 50], [100, 50, 25], [0, 0, 0]], dtype=np.uint8)
    chroma = chromaticity(rgb)
    np.testing.assert_allclose(chroma[0], chroma[1], atol=1e-6)
    np.testing.assert_allclose(chroma[2], [1 / 3, 1 / 3])


def test_segment_colours_finds_both_roles_under_shading_and_noise() -> None:
    colour, truth = synthetic_image()
    labels = segment_colours(colour, TARGETS, KNOWN, SegmentConfig())
    assert labels.dtype == np.uint8 and labels.shape == truth.shape
    np.testing.assert_array_equal(labels, truth)


def test_palette_colours_are_far_apart_in_chromaticity() -> None:
    # the threshold must be well below the distance from a palette colour to any other colour
    roles = chromaticity(np.asarray(list(palette.PALETTE.values()), dtype=np.uint8))
    chroma = chromaticity(np.asarray(KNOWN, dtype=np.uint8))
    gaps = np.linalg.norm(roles[:, None] - chroma[None, :], axis=2)
    assert np.sort(gaps, axis=1)[:, 1].min() > 2 * SegmentConfig().max_chroma_distance


def test_dark_pixels_are_never_objects() -> None:
    colour = shaded(TARGETS["toy"], np.full((4, 4), 0.1))
    labels = segment_colours(colour, TARGETS, KNOWN, SegmentConfig())
    assert not labels.any()


def test_iou() -> None:
    a = np.zeros((4, 4), dtype=bool)
    b = a.copy()
    assert np.isnan(iou(a, b))
    a[0, :2] = True
    b[0, 1:3] = True
    assert iou(a, b) == pytest.approx(1 / 3)


def test_bad_segment_config_names_the_key() -> None:
    with pytest.raises(ConfigError, match="max_chroma_distance"):
        SegmentConfig(max_chroma_distance=0.0)


@pytest.fixture
def client():
    c = connect_direct()
    yield c
    c.disconnect()


def add_box(c: BulletClient, half, position, rgb) -> int:
    visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=list(half),
                                 rgbaColor=[v / 255 for v in rgb] + [1.0])
    return c.createMultiBody(0.0, -1, visual, basePosition=list(position))


def render_scene(c: BulletClient, toy_position):
    """A table, a blue board and a red 8 cm cube at `toy_position`, seen by a small Kinect."""
    camera = camera_from_config(SMALL)
    add_box(c, (1.1, 1.9, 0.025), (0.8, 0.0, -0.025), palette.TABLE)
    bodies = {"other": add_box(c, (0.16, 0.11, 0.01), (0.7, -0.1, 0.01), TARGETS["other"]),
              "toy": add_box(c, (0.04, 0.04, 0.04), toy_position, TARGETS["toy"])}
    view = render_view(c, camera, LightConfig())
    frame = read_out(view, camera, NoiseConfig(), np.random.default_rng(5))
    truth = np.zeros(view.body.shape, dtype=np.uint8)
    truth[view.body == bodies["other"]] = 1
    truth[view.body == bodies["toy"]] = 2
    positions = {"other": (0.7, -0.1, 0.01), "toy": toy_position}
    return camera, frame, truth, positions


def test_rendered_scene_segments_with_high_iou_and_clouds_in_place(client) -> None:
    camera, frame, truth, positions = render_scene(client, (0.6, 0.25, 0.04))
    labels, clouds = object_clouds(frame.depth, frame.colour, truth, camera, TARGETS, positions,
                                   KNOWN, SegmentConfig())
    assert [c.role for c in clouds] == ["other", "toy"]
    for cloud in clouds:
        assert cloud.reason is None and cloud.iou > 0.95
        assert cloud.points.dtype == np.float32 and cloud.points.shape[1] == 3
    board, cube = clouds[0].points, clouds[1].points
    # noisy clouds, but where the objects are (the cube's visible faces: top and front)
    assert np.abs(np.median(board, axis=0) - [0.7, -0.1, 0.02]).max() < 0.03
    assert np.abs(np.median(cube, axis=0) - [0.6 + 0.02, 0.25, 0.06]).max() < 0.03
    table = points_table([(0, clouds), (1, clouds)])
    assert table.schema.equals(POINTS_SCHEMA)
    assert table.num_rows == 2 * (len(board) + len(cube))
    assert table.column("role").to_pylist()[:1] == ["other"]


def test_hidden_and_out_of_view_objects_are_recorded_drops(client) -> None:
    camera, frame, truth, _ = render_scene(client, (0.7, -0.1, -0.2))  # the die under the table
    cfg = SegmentConfig()
    _, hidden = object_clouds(frame.depth, frame.colour, truth, camera, TARGETS,
                              {"other": (0.7, -0.1, 0.01), "toy": (0.7, -0.1, -0.2)}, KNOWN, cfg)
    _, away = object_clouds(frame.depth, frame.colour, truth, camera, TARGETS,
                            {"other": (0.7, -0.1, 0.01), "toy": (0.7, 3.0, 0.0)}, KNOWN, cfg)
    assert hidden[0].reason is None and hidden[1].reason == TOO_FEW_POINTS
    assert away[1].reason == OUT_OF_VIEW
    scenes = [(0, hidden), (1, away)]
    assert points_table(scenes).num_rows == 0  # a scene with a dropped object has no points
    dropped = dropped_table(scenes)
    assert dropped.schema.equals(DROPPED_SCHEMA)
    assert dropped.to_pylist() == [
        {"scene_id": 0, "role": "toy", "reason": TOO_FEW_POINTS, "points": 0},
        {"scene_id": 1, "role": "toy", "reason": OUT_OF_VIEW, "points": 0}]
    report = segment_report(scenes)
    assert report["dropped"] == {OUT_OF_VIEW: 1, TOO_FEW_POINTS: 1}
    assert report["kept_scenes"] == 0 and report["iou"]["other"]["median"] > 0.95


def test_rim_pixels_reading_the_surface_behind_are_dropped() -> None:
    from meansend.segmentation import consistent_rim

    depth = np.full((20, 20), 2.0, dtype=np.float32)  # the table behind
    mask = np.zeros((20, 20), dtype=bool)
    mask[5:12, 5:12] = True
    depth[5:12, 5:12] = 1.9  # the object
    depth[5, 7] = 2.0  # lateral noise moved the table's depth onto two rim pixels
    depth[11, 6] = 2.0
    depth[5, 5] = np.nan  # no reading: nothing to judge, it stays (back-projection skips it)
    kept = consistent_rim(depth, mask, tolerance=0.02)
    assert not kept[5, 7] and not kept[11, 6]
    assert kept.sum() == mask.sum() - 2 and not (kept & ~mask).any()
    line = np.zeros((20, 20), dtype=bool)
    line[10, 3:15] = True  # one pixel wide: all rim, no interior to compare with
    np.testing.assert_array_equal(consistent_rim(depth, line, 0.02), line)
