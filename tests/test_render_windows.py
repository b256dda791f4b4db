"""Region-of-interest frames against whole ones, with the Kinect's noise on: the same clouds.

With noise the two draw different random numbers (a window's draws are of its own size), so
the clouds are compared by their statistics over a set of scenes, not point by point.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from meansend.config.render import RenderConfig
from meansend.config.segment import SegmentConfig
from meansend.config.simulate import SimulateConfig
from meansend.render import RenderJob, render_scene, static_background
from meansend.segmentation import frame_clouds, known_colours
from meansend.sensor import camera_from_config
from meansend.sensor.frames import ROLES
from meansend.world import palette
from meansend.world.simulator import Simulator

PAIRS = [("board", "small cube"), ("bowl", "die"), ("crate", "ball"), ("plate", "duck"),
         ("tray", "lego brick"), ("pot", "cylinder"), ("bin", "small cube")]
SCENES = 20


def scenes() -> list[dict]:
    """Bases and toys on the table, apart or side by side (some windows joined)."""
    rng = np.random.default_rng(11)
    rows = []
    others, toys = list(palette.OTHER), list(palette.TOY)
    for i in range(SCENES):
        other, toy = PAIRS[i % len(PAIRS)]
        base = rng.uniform([0.45, -0.5], [1.1, 0.5])
        beside = base + rng.uniform(0.12, 0.5) * np.array([np.cos(i), np.sin(i)])
        rows.append({"scene_id": i, "other_name": other, "other_category": "base",
                     "toy_name": toy, "other_color": list(palette.OTHER[others[i % len(others)]]),
                     "toy_color": list(palette.TOY[toys[i % len(toys)]]),
                     "other_position": [*base, 0.0], "other_orientation": [0.0, 0.0, 0.0, 1.0],
                     "toy_position": [*beside, 0.0], "toy_orientation": [0.0, 0.0, 0.0, 1.0],
                     "robot_joints": [0.0] * 8})
    return rows


@pytest.fixture(scope="module")
def clouds():
    """{mode: [(scene_id, {role: points (N, 3)})]} for windows and for whole frames."""
    job = RenderJob(seed=5, action="pull", simulate=SimulateConfig(), render=RenderConfig())
    whole = dataclasses.replace(job, render=dataclasses.replace(
        job.render, window=dataclasses.replace(job.render.window, enabled=False)))
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    out: dict[str, list] = {"windows": [], "whole": []}
    drawn = []
    with Simulator(job.simulate, visual=True) as sim:
        for row in scenes():
            targets = {role: tuple(row[f"{role}_color"]) for role in ROLES}
            positions = {role: tuple(row[f"{role}_position"]) for role in ROLES}
            for mode, j in (("windows", job), ("whole", whole)):
                frame = render_scene(sim, row, camera, j, background)
                _, found = frame_clouds(frame, camera, targets, positions, known_colours(),
                                        SegmentConfig())
                out[mode].append({c.role: c.points for c in found})
                if mode == "windows":
                    drawn.append(sum(w.pixels for w in frame.drawn) / (640 * 480))
    out["drawn"] = drawn
    return out


def test_windows_draw_a_small_part_of_the_image(clouds) -> None:
    assert np.median(clouds["drawn"]) < 0.1


def test_noisy_clouds_have_the_statistics_of_whole_frames(clouds) -> None:
    counts = {mode: np.array([[len(s[r]) for r in ROLES] for s in clouds[mode]])
              for mode in ("windows", "whole")}
    # the same objects are seen, with the same number of points up to the noise
    assert ((counts["windows"] >= 10) == (counts["whole"] >= 10)).all()
    seen = counts["whole"] >= 30
    n, m = counts["windows"][seen], counts["whole"][seen]
    # which rim and grazing pixels the noise drops differs: a few points per object (a few
    # times the square root of the count), none on average
    assert (np.abs(n - m) < 3 * np.sqrt(m) + 3).all(), np.c_[n, m]
    for j, role in enumerate(ROLES):
        total = counts["windows"][:, j].sum() / counts["whole"][:, j].sum()
        assert abs(total - 1) < 0.02, (role, total)
    for i, (w, f) in enumerate(zip(clouds["windows"], clouds["whole"], strict=True)):
        for j, role in enumerate(ROLES):
            if not seen[i, j]:
                continue
            # centroids within 5 mm, extents (5th to 95th percentile) within 1 cm
            assert np.abs(w[role].mean(0) - f[role].mean(0)).max() < 0.005, (i, role)
            spread = [np.percentile(c[role], 95, axis=0) - np.percentile(c[role], 5, axis=0)
                      for c in (w, f)]
            assert np.abs(spread[0] - spread[1]).max() < 0.01, (i, role)


def test_noise_off_clouds_back_projected_from_windows_are_the_whole_frame_clouds() -> None:
    render = dataclasses.replace(RenderConfig(), noise=RenderConfig().noise.only())
    job = RenderJob(seed=5, action="pull", simulate=SimulateConfig(), render=render)
    whole = dataclasses.replace(job, render=dataclasses.replace(
        render, window=dataclasses.replace(render.window, enabled=False)))
    camera = camera_from_config(render.camera)
    with Simulator(job.simulate, visual=True) as sim:
        for row in scenes()[:4]:
            targets = {role: tuple(row[f"{role}_color"]) for role in ROLES}
            positions = {role: tuple(row[f"{role}_position"]) for role in ROLES}
            found = [frame_clouds(render_scene(sim, row, camera, j), camera, targets, positions,
                                  known_colours(), SegmentConfig())[1] for j in (job, whole)]
            for w, f in zip(*found, strict=True):
                assert w.pixels == f.pixels and w.iou == f.iou and w.reason == f.reason
                # the same points (to the depth buffer's float rounding), one for one
                assert w.points.shape == f.points.shape
                distance, nearest = cKDTree(f.points).query(w.points)
                assert distance.max() < 1e-4 and len(set(nearest)) == len(nearest)
