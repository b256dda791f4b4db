"""The render library on hand-made trial rows: frames, ground truth, storage, determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyarrow.parquet as pq
import pytest

from meansend.artifacts import TableWriter, read_metadata, read_table
from meansend.config.render import CameraConfig, RenderConfig
from meansend.config.simulate import SimulateConfig
from meansend.errors import ArtifactError
from meansend.render import (
    FRAMES_SCHEMA,
    STATIC,
    RenderJob,
    camera_from_metadata,
    camera_metadata,
    decode_frame,
    frames_table,
    render_chunk,
    render_frames,
    render_scene,
    static_background,
)
from meansend.sensor import camera_from_config, capture
from meansend.world import palette
from meansend.world.simulator import Simulator

SMALL = CameraConfig(width=160, height=120, focal_px=145.0)
JOB = RenderJob(seed=3, action="pull", simulate=SimulateConfig(),
                render=dataclasses.replace(RenderConfig(), camera=SMALL))


def trial(scene_id: int, other: str, other_xyz, toy: str, toy_xyz) -> dict:
    """A trial row as trials.parquet holds it (the columns `rebuild` reads)."""
    return {"scene_id": scene_id, "other_name": other, "other_category": "base", "toy_name": toy,
            "other_color": list(palette.OTHER["green"]), "toy_color": list(palette.TOY["red"]),
            "other_position": list(other_xyz), "other_orientation": [0.0, 0.0, 0.0, 1.0],
            "toy_position": list(toy_xyz), "toy_orientation": [0.0, 0.0, 0.0, 1.0],
            "robot_joints": [0.0] * 8}


TRIALS = [trial(0, "board", (0.7, 0.0, 0.0), "small cube", (0.7, 0.0, 0.02)),
          trial(1, "plate", (0.6, -0.3, 0.0), "ball", (0.8, 0.3, 0.0)),
          trial(2, "bowl", (0.9, 0.2, 0.0), "die", (0.6, 0.0, 0.0))]


@pytest.fixture(scope="module")
def frames():
    return render_chunk(JOB, TRIALS)


def test_frames_hold_depth_colour_and_the_true_mask(frames) -> None:
    assert [f.scene_id for f in frames] == [0, 1, 2]
    for frame in frames:
        assert frame.depth.shape == (120, 160) and frame.depth.dtype == np.float32
        assert frame.colour.shape == (120, 160, 3) and frame.colour.dtype == np.uint8
        assert frame.mask.dtype == np.uint8 and set(np.unique(frame.mask)) == {0, 1, 2}
        depth = frame.depth[np.isfinite(frame.depth)]
        assert 0.8 <= depth.min() and depth.max() <= 4.0
        # the objects are green and red: the ground truth and the colours agree
        green = frame.colour[frame.mask == 1].astype(int)
        red = frame.colour[frame.mask == 2].astype(int)
        assert (green[:, 1] > green[:, 0]).mean() > 0.99 and (red[:, 0] > red[:, 1]).mean() > 0.99


def test_frames_round_trip_through_parquet(frames, tmp_path) -> None:
    camera = camera_from_config(SMALL)
    path = tmp_path / "frames.parquet"
    metadata = camera_metadata(camera)
    with TableWriter(path, FRAMES_SCHEMA, params={"render": 1}, metadata=metadata,
                     rows_per_group=2) as w:
        w.write(frames_table(frames[:2]))
        w.write(frames_table(frames[2:]))
    assert pq.ParquetFile(path).num_row_groups == 2
    back = camera_from_metadata(read_metadata(path))
    assert back.intrinsics == camera.intrinsics
    rows = read_table(path, FRAMES_SCHEMA).to_pylist()
    for row, frame in zip(rows, frames, strict=True):
        again = decode_frame(row, back.intrinsics)
        np.testing.assert_array_equal(again.depth, frame.depth)
        np.testing.assert_array_equal(again.colour, frame.colour)
        np.testing.assert_array_equal(again.mask, frame.mask)
    with pytest.raises(ArtifactError, match="depth has"):
        decode_frame({**rows[0], "depth": rows[0]["depth"][:-4]}, back.intrinsics)
    with pytest.raises(ArtifactError, match="lacks"):
        camera_from_metadata({}, str(path))


def test_render_is_deterministic_across_workers_and_scene_order(frames, monkeypatch) -> None:
    monkeypatch.setattr("meansend.render.SCENES_PER_CHUNK", 1)  # so that 2 workers share 3 scenes
    monkeypatch.setattr("meansend.render.SCENES_PER_WORKER", 1)
    one = [f for part in render_frames(TRIALS, JOB, workers=1) for f in part]
    two = [f for part in render_frames(TRIALS, JOB, workers=2) for f in part]
    alone = render_chunk(JOB, TRIALS[2:])  # scene 2 rendered without the scenes before it
    table = frames_table(frames)
    assert frames_table(one).equals(table) and frames_table(two).equals(table)
    assert frames_table(alone).equals(table.slice(2))
    other_seed = render_chunk(dataclasses.replace(JOB, seed=4), TRIALS[:1])
    assert other_seed[0].depth.tobytes() != frames[0].depth.tobytes()


def test_static_background_composite_is_the_one_pass_render() -> None:
    # At the Kinect's own resolution, where the objects' contact edges cover the most pixels.
    job = dataclasses.replace(JOB, render=RenderConfig())
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    assert background is static_background(job, camera)  # made once per process
    assert set(np.unique(background.body)) <= {-1, 0, 1}  # the table and the floor alone
    rake = {**trial(3, "T-rake", (0.7, 0.1, 0.26), "ball", (0.9, -0.1, 0.0)),
            "other_category": "rake", "robot_joints": [0.3, -0.4, -0.6, 0.1, 0.9, -0.2]}
    differing = []
    with Simulator(job.simulate, visual=True) as one_pass, \
            Simulator(job.simulate, visual=True) as two_pass:
        for row in [*TRIALS, rake]:
            frame = render_scene(two_pass, row, camera, job, background)
            truth = render_scene(one_pass, row, camera, job)
            # what the second pass drew: the robot and the objects, not the table or the floor
            drawn = capture(two_pass.client, camera, job.render.light).body
            assert not np.isin(drawn, [two_pass.scenery.bodies[name] for name in STATIC]).any()
            assert {1, 2} <= set(np.unique(frame.mask))
            differing.append(int((frame.colour != truth.colour).any(axis=-1).sum()))
            assert (frame.mask != truth.mask).sum() <= 2
            np.testing.assert_array_equal(np.isnan(frame.depth), np.isnan(truth.depth))
    # where an object stands on the table the two depths agree to float rounding: a pixel or
    # two may go either way, nothing more
    assert max(differing) <= 2, differing


def test_static_background_is_off_with_shadows() -> None:
    light = dataclasses.replace(RenderConfig().light, shadow=True)
    job = dataclasses.replace(JOB, render=dataclasses.replace(JOB.render, light=light))
    assert static_background(job, camera_from_config(SMALL)) is None
