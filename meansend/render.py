"""The `render` stage's library: each scene's initial state seen by the simulated Kinect.

A scene is rebuilt from its trial row (poses, no physics) in a visual Simulator, rendered
noise-free by TinyRenderer, then read out through the Kinect noise model with the scene's
own generator `scene_rng(seed, action, scene_id, stream="render")`: a frame depends on its
scene alone, never on the worker or the order. Frames are stored as raw little-endian
bytes (row-major) with the camera in the schema metadata.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.config.render import LightConfig, RenderConfig
from meansend.config.simulate import SimulateConfig
from meansend.errors import ArtifactError
from meansend.parallel import imap_chunks
from meansend.seeding import scene_rng
from meansend.sensor.camera import Camera, CameraPose, Intrinsics, camera_from_config
from meansend.sensor.kinect import RawView, capture, composite, read_out, true_view
from meansend.world import rebuild
from meansend.world.simulator import Simulator

FRAMES_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("depth", pa.binary(), nullable=False),
    pa.field("colour", pa.binary(), nullable=False),
    pa.field("mask", pa.binary(), nullable=False),
])
"""One row per scene. depth: (H, W) float32 little-endian metres, NaN = no reading;
colour: (H, W, 3) uint8 RGB; mask: (H, W) uint8 ground truth, 0 none, 1 other, 2 toy (for
tests and metrics only). H, W and the camera are in the schema metadata."""

ROLES: tuple[str, ...] = ("other", "toy")
LABELS: dict[str, int] = {"other": 1, "toy": 2}  # the mask's labels; 0: neither object

INTRINSICS_KEY = "meansend.camera.intrinsics"
POSE_KEY = "meansend.camera.pose"
LAYOUT_KEY = "meansend.frames.layout"
LAYOUT = ("depth: float32 little-endian (height, width) metres, optical-frame z, NaN = no reading; "
          "colour: uint8 (height, width, 3) RGB; mask: uint8 (height, width), 0 none, 1 other, "
          "2 toy; row-major, row 0 at the top")

# Scenes per worker task; `imap_chunks` keeps a few chunks per worker in flight, so memory
# stays bounded (a 640 x 480 frame is a few MB). Row groups have a size of their own.
SCENES_PER_CHUNK = 8
FRAMES_PER_ROW_GROUP = 32
# A spawned worker must import, connect and build the robot before its first frame, which
# costs as much as many frames (benchmarks/render.py): fewer frames than this per worker
# stay in this process.
SCENES_PER_WORKER = 24

STATIC = ("table", "floor")  # the bodies that `static_background` draws once
_BACKGROUNDS: dict[str, RawView] = {}  # static_background's, by camera and light


@dataclass(frozen=True)
class Frame:
    """One scene's Kinect frame: depth (H, W) float32 metres (NaN = no reading), colour
    (H, W, 3) uint8 RGB, mask (H, W) uint8 ground truth (0 none, 1 other, 2 toy)."""

    scene_id: int
    depth: np.ndarray
    colour: np.ndarray
    mask: np.ndarray


@dataclass(frozen=True)
class RenderJob:
    """What a worker needs besides the trial rows (picklable; the client is made inside)."""

    seed: int
    action: str
    simulate: SimulateConfig
    render: RenderConfig


def ground_truth_mask(body: np.ndarray, bodies: Mapping[str, int]) -> np.ndarray:
    """(H, W) uint8 labels (0 none, 1 other, 2 toy) of a body-id image (H, W) int32."""
    mask = np.zeros(body.shape, dtype=np.uint8)
    for role, label in LABELS.items():
        mask[body == bodies[role]] = label
    return mask


def capture_scene(sim: Simulator, bodies: Mapping[str, int], camera: Camera, light: LightConfig,
                  background: RawView | None = None) -> RawView:
    """TinyRenderer's image of the scene just rebuilt in `sim` (`bodies` as `rebuild` returns
    them): in one pass, or with `background` (see `static_background`) only the robot and the
    two objects drawn, the table and floor hidden, and composited over it."""
    if background is None:
        return capture(sim.client, camera, light)
    for name in STATIC:
        sim.client.changeVisualShape(bodies[name], -1, rgbaColor=(0.0, 0.0, 0.0, 0.0))
    return composite(capture(sim.client, camera, light), background)


def render_scene(sim: Simulator, trial: Mapping[str, Any], camera: Camera, job: RenderJob,
                 background: RawView | None = None) -> Frame:
    """Rebuild one trial's initial state in `sim` (a visual Simulator) and read the Kinect
    (drawn over `background` if given, see `capture_scene`)."""
    scene_id = int(trial["scene_id"])
    bodies = rebuild(sim, trial)
    view = true_view(capture_scene(sim, bodies, camera, job.render.light, background), camera)
    frame = read_out(view, camera, job.render.noise, scene_rng(job.seed, job.action, scene_id,
                                                                stream="render"))
    return Frame(scene_id, frame.depth, frame.colour, ground_truth_mask(view.body, bodies))


def static_background(job: RenderJob, camera: Camera) -> RawView | None:
    """TinyRenderer's image of the table and the floor alone, made once per process.

    They never move and the camera never moves, and drawing them is most of TinyRenderer's
    time (they fill most of the image): each scene draws only its robot and objects and is
    composited over this. None with shadows on, since then the objects shade the table.
    """
    if job.render.light.shadow:
        return None
    key = repr((job.render.camera, job.render.light))
    if key not in _BACKGROUNDS:
        with Simulator(job.simulate, visual=True) as sim:
            sim.reset()
            _BACKGROUNDS[key] = capture(sim.client, camera, job.render.light)
    return _BACKGROUNDS[key]


def render_chunk(job: RenderJob, trials: list[Mapping[str, Any]]) -> list[Frame]:
    """Render a chunk of trials with one visual Simulator (one pybullet client)."""
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    with Simulator(job.simulate, visual=True) as sim:
        return [render_scene(sim, trial, camera, job, background) for trial in trials]


def render_frames(trials: Sequence[Mapping[str, Any]], job: RenderJob, *,
                  workers: int) -> Iterator[list[Frame]]:
    """The frames of `trials` (rows of trials.parquet), in order, a chunk at a time."""
    yield from imap_chunks(functools.partial(render_chunk, job), trials, workers=workers,
                           desc=f"render {job.action}", chunk_size=SCENES_PER_CHUNK,
                           min_per_worker=SCENES_PER_WORKER)


def frames_table(frames: Sequence[Frame]) -> pa.Table:
    """FRAMES_SCHEMA rows of `frames`, in the order given."""
    return pa.table({
        "scene_id": pa.array([f.scene_id for f in frames], pa.int64()),
        "depth": pa.array([np.ascontiguousarray(f.depth, dtype="<f4").tobytes() for f in frames],
                          pa.binary()),
        "colour": pa.array([np.ascontiguousarray(f.colour, dtype=np.uint8).tobytes()
                            for f in frames], pa.binary()),
        "mask": pa.array([np.ascontiguousarray(f.mask, dtype=np.uint8).tobytes() for f in frames],
                         pa.binary()),
    }, schema=FRAMES_SCHEMA)


def camera_metadata(camera: Camera) -> dict[str, str]:
    """The schema metadata of frames.parquet: the camera's intrinsics and pose, as JSON."""
    return {INTRINSICS_KEY: camera.intrinsics.to_json(), POSE_KEY: camera.pose.to_json(),
            LAYOUT_KEY: LAYOUT}


def camera_from_metadata(metadata: Mapping[str, str], path: str = "frames.parquet") -> Camera:
    """The camera recorded in frames.parquet's schema metadata; ArtifactError if it is missing."""
    for key in (INTRINSICS_KEY, POSE_KEY):
        if key not in metadata:
            raise ArtifactError(f"{path}: schema metadata lacks {key!r} (not written by render?)")
    return Camera(Intrinsics.from_json(metadata[INTRINSICS_KEY]),
                  CameraPose.from_json(metadata[POSE_KEY]))


def decode_frame(row: Mapping[str, Any], k: Intrinsics, path: str = "frames.parquet") -> Frame:
    """A Frame from one row of frames.parquet (a mapping of its columns, values as bytes)."""
    h, w = k.height, k.width
    sizes = {"depth": h * w * 4, "colour": h * w * 3, "mask": h * w}
    for name, size in sizes.items():
        if len(row[name]) != size:
            raise ArtifactError(f"{path}: scene {row['scene_id']}: {name} has {len(row[name])} "
                                f"bytes, expected {size} for {w} x {h}")
    return Frame(int(row["scene_id"]),
                 np.frombuffer(row["depth"], dtype="<f4").reshape(h, w),
                 np.frombuffer(row["colour"], dtype=np.uint8).reshape(h, w, 3),
                 np.frombuffer(row["mask"], dtype=np.uint8).reshape(h, w))
