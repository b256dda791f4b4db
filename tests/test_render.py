"""The render library on hand-made trial rows: frames, windows, ground truth, storage,
determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from meansend.artifacts import VERSION_KEY, TableWriter, read_metadata, read_table
from meansend.config.render import CameraConfig, RenderConfig
from meansend.config.simulate import SimulateConfig
from meansend.errors import ArtifactError
from meansend.render import (
    STATIC,
    RenderJob,
    RobotLinks,
    render_chunk,
    render_frames,
    render_scene,
    static_background,
)
from meansend.sensor import camera_from_config, capture
from meansend.sensor.camera import Window
from meansend.sensor.frames import (
    FRAMES_OPTIONS,
    FRAMES_SCHEMA,
    DepthCodec,
    camera_from_metadata,
    codec_from_metadata,
    decode_windows,
    frames_metadata,
    frames_table,
    group_frames,
    iter_frames,
)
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


def whole(job: RenderJob) -> RenderJob:
    """`job` drawing the whole image (the region of interest off)."""
    return dataclasses.replace(job, render=dataclasses.replace(
        job.render, window=dataclasses.replace(job.render.window, enabled=False)))


def test_frames_hold_windows_of_depth_colour_and_the_true_mask(frames) -> None:
    assert [f.scene_id for f in frames] == [0, 1, 2]
    image = Window(0, 0, 160, 120)
    for frame in frames:
        assert 1 <= len(frame.windows) <= 2
        for w in frame.windows:
            h, wd = w.window.height, w.window.width
            assert w.window.clip(image) == w.window
            assert w.depth.shape == (h, wd) and w.depth.dtype == np.float32
            assert w.colour.shape == (h, wd, 3) and w.colour.dtype == np.uint8
            assert w.mask.shape == (h, wd) and w.mask.dtype == np.uint8
            depth = w.depth[np.isfinite(w.depth)]
            assert 0.8 <= depth.min() and depth.max() <= 4.0
        # the windows never overlap, and hold both objects
        if len(frame.windows) == 2:
            assert frame.windows[0].window.clip(frame.windows[1].window).empty
        pasted = frame.whole(camera_from_config(SMALL).intrinsics)
        colour, mask = pasted.colour, pasted.mask
        assert set(np.unique(mask)) == {0, 1, 2}
        # the objects are green and red: the ground truth and the colours agree
        green = colour[mask == 1].astype(int)
        red = colour[mask == 2].astype(int)
        assert (green[:, 1] > green[:, 0]).mean() > 0.99 and (red[:, 0] > red[:, 1]).mean() > 0.99
        assert sum(w.pixels for w in frame.drawn) < 0.8 * image.pixels


def test_frames_round_trip_through_parquet(frames, tmp_path) -> None:
    camera = camera_from_config(SMALL)
    codec = DepthCodec.of(JOB.render)
    path = tmp_path / "frames.parquet"
    metadata = frames_metadata(camera, codec)
    with TableWriter(path, FRAMES_SCHEMA, params={"render": 1}, metadata=metadata,
                     rows_per_group=2, options=FRAMES_OPTIONS) as w:
        w.write(frames_table(frames[:2], codec))
        w.write(frames_table(frames[2:], codec))
    meta = read_metadata(path)
    assert meta[VERSION_KEY] == "2"
    back = camera_from_metadata(meta)
    assert back.intrinsics == camera.intrinsics and codec_from_metadata(meta) == codec
    again = list(iter_frames(str(path), back.intrinsics, codec, batch_size=1))
    assert [f.scene_id for f in again] == [f.scene_id for f in frames]
    for read, frame in zip(again, frames, strict=True):
        assert [w.window for w in read.windows] == [w.window for w in frame.windows]
        for r, w in zip(read.windows, frame.windows, strict=True):
            # quantised depth is stored as its disparity level: it comes back bit for bit
            np.testing.assert_array_equal(r.depth.view(np.uint32), w.depth.view(np.uint32))
            np.testing.assert_array_equal(r.colour, w.colour)
            np.testing.assert_array_equal(r.mask, w.mask)
    table = read_table(path, FRAMES_SCHEMA)
    row = table.slice(0, 1).to_pylist()[0]
    bad = table.slice(0, 1).set_column(5, "depth", pa.array([row["depth"][:-1]],
                                                           FRAMES_SCHEMA.field("depth").type))
    with pytest.raises(ArtifactError, match="depth has"):
        decode_windows(bad, codec, back.intrinsics)
    with pytest.raises(ArtifactError, match="lacks"):
        camera_from_metadata({}, str(path))
    with pytest.raises(ArtifactError, match="schema version"):
        camera_from_metadata({**meta, VERSION_KEY: "1"}, str(path))


def test_any_parquet_reader_gets_the_images_as_typed_arrays(frames, tmp_path) -> None:
    # What the docs show: a window's arrays are plain lists with their shape in two columns.
    camera = camera_from_config(SMALL)
    codec = DepthCodec.of(JOB.render)
    path = tmp_path / "frames.parquet"
    with TableWriter(path, FRAMES_SCHEMA, params={}, metadata=frames_metadata(camera, codec),
                     options=FRAMES_OPTIONS) as w:
        w.write(frames_table(frames, codec))
    first = pq.read_table(path).slice(0, 1).to_pylist()[0]
    disparity = np.array(first["depth"], dtype=np.uint16).reshape(first["height"], first["width"])
    colour = np.array(first["colour"], dtype=np.uint8).reshape(first["height"], first["width"], 3)
    window = frames[0].windows[0]
    np.testing.assert_array_equal(colour, window.colour)
    fb, step = 145.0 * 0.075, 0.125  # f*b and the disparity step of the camera and noise model
    metres = np.where(disparity > 0, fb / (disparity.astype(np.float32) * step), np.nan)
    np.testing.assert_allclose(metres, window.depth, rtol=1e-6)
    import json

    import pandas as pd

    # the README's lines, which read f*b and the disparity step from the file
    f = pd.read_parquet(path).iloc[0]  # the first window
    k = json.loads(pq.read_schema(path).metadata[b"meansend.frames.depth"])  # fb, subpixel, unit
    d = np.asarray(f.depth, np.float32).reshape(f.height, f.width); metres = np.divide(k["fb"], d * k["subpixel"], out=np.full(d.shape, np.nan, np.float32), where=d > 0)  # noqa: E501, E702
    np.testing.assert_array_equal(metres.view(np.uint32), window.depth.view(np.uint32))
    assert (f.u0, f.v0) == (window.window.u0, window.window.v0)


def test_depth_codecs() -> None:
    cfg = RenderConfig()
    z = np.array([0.8, 1.234567, 2.5, 3.999, np.nan], dtype=np.float32)
    disparity = DepthCodec.of(cfg)
    from meansend.sensor.noise import quantise

    q = quantise(z, cfg.camera.focal_px, cfg.noise.quantisation)
    np.testing.assert_array_equal(disparity.decode(disparity.encode(q)).view(np.uint32),
                                  q.view(np.uint32))
    assert disparity.encode(q)[-1] == 0
    plain = cfg.noise.only("axial")  # no quantisation: uint16 steps of depth_storage.step_m
    metres = DepthCodec.of(dataclasses.replace(cfg, noise=plain))
    back = metres.decode(metres.encode(z))
    assert np.nanmax(np.abs(back - z)) <= cfg.depth_storage.step_m / 2 + 1e-7
    assert np.isnan(back[-1])
    assert DepthCodec.from_json(metres.to_json()) == metres


def test_render_is_deterministic_across_workers_and_scene_order(frames, monkeypatch) -> None:
    monkeypatch.setattr("meansend.render.SCENES_PER_CHUNK", 1)  # so that 2 workers share 3 scenes
    monkeypatch.setattr("meansend.render.SCENES_PER_WORKER", 1)
    codec = DepthCodec.of(JOB.render)
    one = [f for part in render_frames(TRIALS, JOB, workers=1) for f in part]
    two = [f for part in render_frames(TRIALS, JOB, workers=2) for f in part]
    with Simulator(JOB.simulate, visual=True) as sim:  # scene 2 in a client of its own
        camera = camera_from_config(JOB.render.camera)
        alone = [render_scene(sim, TRIALS[2], camera, JOB, static_background(JOB, camera))]
    table = frames_table(frames, codec)
    assert frames_table(one, codec).equals(table) and frames_table(two, codec).equals(table)
    assert frames_table(alone, codec).equals(table.slice(len(table) - len(alone[0].windows)))
    other_seed = render_chunk(dataclasses.replace(JOB, seed=4), TRIALS[:1])
    assert other_seed[0].windows[0].depth.tobytes() != frames[0].windows[0].depth.tobytes()


def test_a_frame_without_objects_in_view_is_one_empty_row() -> None:
    away = trial(7, "plate", (0.3, 2.5, 0.0), "die", (0.3, -2.5, 0.0))
    frame = render_chunk(JOB, [away])[0]
    assert frame.windows == ()
    codec = DepthCodec.of(JOB.render)
    table = frames_table([frame], codec)
    assert table.num_rows == 1 and table.column("width").to_pylist() == [0]
    read = list(group_frames(decode_windows(table, codec, camera_from_config(SMALL).intrinsics)))
    assert read == [frame.__class__(7, ())]


RAKE = {**trial(3, "T-rake", (0.7, 0.1, 0.26), "ball", (0.9, -0.1, 0.0)),
        "other_category": "rake", "robot_joints": [0.3, -0.4, -0.6, 0.1, 0.9, -0.2]}
# the arm reaching over the table, in front of part of the ball: some of its links fall in
# the window, the others are hidden while it is drawn
REACHING = [{**trial(5, "plate", (0.8, 0.3, 0.0), "ball", (0.5, 0.05, 0.0)),
             "robot_joints": [0.0, 1.0, -1.2, 0.0, 1.5, 0.0, 0.04, 0.04]},
            {**trial(6, "plate", (0.8, 0.3, 0.0), "ball", (0.6, 0.0, 0.0)),
             "robot_joints": [0.2, 0.8, -0.6, 0.0, 1.0, 0.0, 0.04, 0.04]}]


@pytest.mark.parametrize("terms", [(), ("shadow", "grazing")])
def test_noise_off_a_window_is_the_same_window_of_the_whole_frame(terms) -> None:
    # At the Kinect's own resolution; with the deterministic terms only or none at all, the
    # windows read what the whole frame reads there (to float rounding), the robot included.
    render = dataclasses.replace(RenderConfig(), noise=RenderConfig().noise.only(*terms))
    job = dataclasses.replace(JOB, render=render)
    camera = camera_from_config(render.camera)
    flipped = 0
    with Simulator(job.simulate, visual=True) as sim:
        for row in [*TRIALS, RAKE, *REACHING]:
            windows = render_scene(sim, row, camera, job)
            full = render_scene(sim, row, camera, whole(job))
            if row in REACHING:
                robot = RobotLinks.of(sim.client, sim.scenery.bodies["robot"], camera)
                assert all(0 < len(robot.outside(w)) < len(robot.links) for w in windows.drawn)
            assert sum(w.pixels for w in windows.drawn) < 0.5 * camera.intrinsics.width * 480
            image = full.whole(camera.intrinsics)
            depth, colour, mask = image.depth, image.colour, image.mask
            assert sum((w.mask > 0).sum() for w in windows.windows) == (mask > 0).sum()
            for w in windows.windows:
                d = depth[w.window.slices]
                np.testing.assert_array_equal(w.mask, mask[w.window.slices])
                assert (w.colour != colour[w.window.slices]).any(axis=-1).sum() <= 2
                both = np.isfinite(d) & np.isfinite(w.depth)
                assert np.abs(d[both] - w.depth[both]).max() < 1e-4
                # a pixel where the shadow or grazing test ties may go either way
                flipped += int((np.isfinite(d) != np.isfinite(w.depth)).sum())
    assert flipped <= (0 if not terms else 3), flipped


def test_static_background_composite_is_the_one_pass_render() -> None:
    # At the Kinect's own resolution, where the objects' contact edges cover the most pixels.
    job = whole(dataclasses.replace(JOB, render=RenderConfig()))
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    assert background is static_background(job, camera)  # made once per process
    assert set(np.unique(background.body)) <= {-1, 0, 1}  # the table and the floor alone
    differing = []
    with Simulator(job.simulate, visual=True) as one_pass, \
            Simulator(job.simulate, visual=True) as two_pass:
        for row in [*TRIALS, RAKE]:
            frame = render_scene(two_pass, row, camera, job, background)
            truth = render_scene(one_pass, row, camera, job)
            # what the second pass drew: the robot and the objects, not the table or the floor
            drawn = capture(two_pass.client, camera, job.render.light).body
            assert not np.isin(drawn, [two_pass.scenery.bodies[name] for name in STATIC]).any()
            f, t = frame.whole(camera.intrinsics), truth.whole(camera.intrinsics)
            assert {1, 2} <= set(np.unique(f.mask))
            differing.append(int((f.colour != t.colour).any(axis=-1).sum()))
            assert (f.mask != t.mask).sum() <= 2
            np.testing.assert_array_equal(np.isnan(f.depth), np.isnan(t.depth))
    # where an object stands on the table the two depths agree to float rounding: a pixel or
    # two may go either way, nothing more
    assert max(differing) <= 2, differing


def test_static_background_is_off_with_shadows() -> None:
    light = dataclasses.replace(RenderConfig().light, shadow=True)
    job = dataclasses.replace(JOB, render=dataclasses.replace(JOB.render, light=light))
    assert static_background(job, camera_from_config(SMALL)) is None


def test_bad_window_and_depth_storage_params_name_their_key() -> None:
    from meansend.config.render import DepthStorageConfig, QuantisationConfig, WindowConfig
    from meansend.errors import ConfigError

    with pytest.raises(ConfigError, match="margin_px"):
        WindowConfig(margin_px=0)
    with pytest.raises(ConfigError, match="step_m"):
        RenderConfig(depth_storage=DepthStorageConfig(step_m=1e-5))
    with pytest.raises(ConfigError, match="subpixel"):
        RenderConfig(noise=dataclasses.replace(RenderConfig().noise,
                                               quantisation=QuantisationConfig(subpixel=1e-4)))
