"""Kinect frames as the render stage keeps them, and their storage in frames.parquet.

A frame is the part of the Kinect's image around the objects: a list of windows, each with
its place in the image, its noisy depth and colour and the renderer's ground-truth mask.
frames.parquet holds one row per window with typed arrays and their shape, so any Parquet
reader gets the images; depth is uint16 (`DepthCodec`), the camera and the depth encoding
are in the schema metadata.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.artifacts import VERSION_KEY, check_stamp, iter_batches, read_metadata, schema_version
from meansend.config.render import RenderConfig
from meansend.errors import ArtifactError
from meansend.sensor.camera import Camera, CameraPose, Intrinsics, Window

ROLES: tuple[str, ...] = ("other", "toy")
LABELS: dict[str, int] = {"other": 1, "toy": 2}  # the mask's labels; 0: neither object

FRAMES_VERSION = "2"  # one row per window, typed arrays (1: one row per frame, raw bytes)


def _array(dtype: pa.DataType) -> pa.DataType:
    return pa.list_(pa.field("element", dtype, nullable=False))


FRAMES_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("u0", pa.int16(), nullable=False),
    pa.field("v0", pa.int16(), nullable=False),
    pa.field("height", pa.int16(), nullable=False),
    pa.field("width", pa.int16(), nullable=False),
    pa.field("depth", _array(pa.uint16()), nullable=False),
    pa.field("colour", _array(pa.uint8()), nullable=False),
    pa.field("mask", _array(pa.uint8()), nullable=False),
], metadata={VERSION_KEY: FRAMES_VERSION})
"""One row per window of a frame, a scene's rows together, in window order; a scene with no
object in view has one empty window (height and width 0). The window is rows v0 .. v0 +
height - 1 and columns u0 .. u0 + width - 1 of the camera's image; its arrays are row-major:
depth (height, width) uint16 in the encoding of the `meansend.frames.depth` metadata
(0 = no reading), colour (height, width, 3) uint8 RGB, mask (height, width) uint8 ground
truth (0 none, 1 other, 2 toy; for tests and metrics only). Pixels outside every window were
not kept."""


INTRINSICS_KEY = "meansend.camera.intrinsics"
POSE_KEY = "meansend.camera.pose"
DEPTH_KEY = "meansend.frames.depth"
LAYOUT_KEY = "meansend.frames.layout"
LAYOUT = ("one row per window of a frame: rows v0 .. v0 + height - 1, columns u0 .. u0 + width "
          "- 1 of the image; depth: uint16 (height, width), see meansend.frames.depth, 0 = no "
          "reading; colour: uint8 (height, width, 3) RGB; mask: uint8 (height, width), 0 none, "
          "1 other, 2 toy; row-major, row 0 at the top")

WINDOWS_PER_ROW_GROUP = 1024
# Noisy images compress little: their bytes, split into streams of like bytes, do best
# (the mask, mostly runs, with the dictionary); zstd's level 3 beats its default level 1.
FRAMES_OPTIONS = {"compression_level": 3,
                  "use_dictionary": ["scene_id", "u0", "v0", "height", "width", "mask.list.element"],
                  "column_encoding": {"depth.list.element": "BYTE_STREAM_SPLIT",
                                      "colour.list.element": "BYTE_STREAM_SPLIT"}}


@dataclass(frozen=True)
class FrameWindow:
    """One window of a frame: where it is in the image, depth (h, w) float32 metres (NaN = no
    reading), colour (h, w, 3) uint8 RGB, mask (h, w) uint8 ground truth (0 none, 1 other,
    2 toy)."""

    window: Window
    depth: np.ndarray
    colour: np.ndarray
    mask: np.ndarray


@dataclass(frozen=True)
class Frame:
    """One scene's Kinect frame: the windows it kept (none overlap), in order, and the
    windows TinyRenderer drew for it (for the record: not stored)."""

    scene_id: int
    windows: tuple[FrameWindow, ...]
    drawn: tuple[Window, ...] = ()

    def whole(self, k: Intrinsics) -> FrameWindow:
        """The frame as the whole image of intrinsics `k`: depth NaN, colour black and mask 0
        outside its windows."""
        depth = np.full((k.height, k.width), np.nan, dtype=np.float32)
        colour = np.zeros((k.height, k.width, 3), dtype=np.uint8)
        mask = np.zeros((k.height, k.width), dtype=np.uint8)
        for w in self.windows:
            depth[w.window.slices] = w.depth
            colour[w.window.slices] = w.colour
            mask[w.window.slices] = w.mask
        return FrameWindow(Window.image(k), depth, colour, mask)


def ground_truth_mask(body: np.ndarray, bodies: Mapping[str, int]) -> np.ndarray:
    """(H, W) uint8 labels (0 none, 1 other, 2 toy) of a body-id image (H, W) int32."""
    mask = np.zeros(body.shape, dtype=np.uint8)
    for role, label in LABELS.items():
        mask[body == bodies[role]] = label
    return mask


@dataclass(frozen=True)
class DepthCodec:
    """How frames.parquet stores depth in uint16, 0 = no reading. "disparity": the disparity
    level n of the quantisation, z = fb/(n*subpixel) metres, exactly the value the noise
    model gave (it computes the same float32 quotient); "metres": z = n*step metres, rounded
    to the nearest step."""

    unit: str
    fb: float = 0.0
    subpixel: float = 0.0
    step: float = 0.0

    @classmethod
    def of(cls, cfg: RenderConfig) -> DepthCodec:
        q = cfg.noise.quantisation
        if q.enabled:
            return cls("disparity", fb=cfg.camera.focal_px * q.baseline, subpixel=q.subpixel)
        return cls("metres", step=cfg.depth_storage.step_m)

    def encode(self, depth: np.ndarray) -> np.ndarray:
        z = np.asarray(depth, dtype=np.float32)
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.unit == "disparity":
                n = np.rint(np.float32(self.fb) / (z * np.float32(self.subpixel)))
            else:
                n = np.rint(z.astype(np.float64) / self.step)
        return np.where(np.isfinite(n), n, 0).astype(np.uint16)

    def decode(self, n: np.ndarray) -> np.ndarray:
        n = np.asarray(n)
        with np.errstate(divide="ignore"):
            if self.unit == "disparity":
                z = np.float32(self.fb) / (n.astype(np.float32) * np.float32(self.subpixel))
            else:
                z = (n.astype(np.float64) * self.step).astype(np.float32)
        return np.where(n == 0, np.float32(np.nan), z).astype(np.float32)

    def to_json(self) -> str:
        if self.unit == "disparity":
            return json.dumps({"unit": "disparity", "fb": self.fb, "subpixel": self.subpixel,
                               "metres": "fb / (depth * subpixel), float32; 0: no reading"},
                              sort_keys=True)
        return json.dumps({"unit": "metres", "step": self.step,
                           "metres": "depth * step; 0: no reading"}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> DepthCodec:
        data = json.loads(text)
        return cls(data["unit"], fb=data.get("fb", 0.0), subpixel=data.get("subpixel", 0.0),
                   step=data.get("step", 0.0))


def frames_table(frames: Sequence[Frame], codec: DepthCodec) -> pa.Table:
    """FRAMES_SCHEMA rows of `frames`, in the order given (one per window; one empty window
    for a frame without any)."""
    empty = FrameWindow(Window(0, 0, 0, 0), np.empty((0, 0), np.float32),
                        np.empty((0, 0, 3), np.uint8), np.empty((0, 0), np.uint8))
    rows = [(f.scene_id, w) for f in frames for w in (f.windows or (empty,))]

    def lists(arrays: list[np.ndarray], dtype: Any, arrow: pa.DataType) -> pa.Array:
        sizes = np.array([a.size for a in arrays], dtype=np.int32)
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32)
        values = np.concatenate([a.reshape(-1) for a in arrays]) if arrays else np.empty(0)
        return pa.ListArray.from_arrays(pa.array(offsets), pa.array(values.astype(dtype), arrow),
                                        type=_array(arrow))

    windows = [w.window for _, w in rows]
    return pa.table({
        "scene_id": pa.array([s for s, _ in rows], pa.int64()),
        "u0": pa.array([w.u0 for w in windows], pa.int16()),
        "v0": pa.array([w.v0 for w in windows], pa.int16()),
        "height": pa.array([w.height for w in windows], pa.int16()),
        "width": pa.array([w.width for w in windows], pa.int16()),
        "depth": lists([codec.encode(w.depth) for _, w in rows], np.uint16, pa.uint16()),
        "colour": lists([w.colour for _, w in rows], np.uint8, pa.uint8()),
        "mask": lists([w.mask for _, w in rows], np.uint8, pa.uint8()),
    }, schema=FRAMES_SCHEMA)


def frames_metadata(camera: Camera, codec: DepthCodec) -> dict[str, str]:
    """The schema metadata of frames.parquet: its version, the camera's intrinsics and pose,
    the depth encoding, as JSON, and the layout in words."""
    return {VERSION_KEY: FRAMES_VERSION, INTRINSICS_KEY: camera.intrinsics.to_json(),
            POSE_KEY: camera.pose.to_json(), DEPTH_KEY: codec.to_json(), LAYOUT_KEY: LAYOUT}


def _require(metadata: Mapping[str, str], path: str, *keys: str) -> None:
    for key in keys:
        if key not in metadata:
            raise ArtifactError(f"{path}: schema metadata lacks {key!r} (not written by render?)")
    if metadata.get(VERSION_KEY) != FRAMES_VERSION:
        raise ArtifactError(f"{path}: frames schema version {metadata.get(VERSION_KEY)!r}, "
                            f"expected {FRAMES_VERSION!r} (re-run render)")


def camera_from_metadata(metadata: Mapping[str, str], path: str = "frames.parquet") -> Camera:
    """The camera recorded in frames.parquet's schema metadata; ArtifactError if it is missing."""
    _require(metadata, path, INTRINSICS_KEY, POSE_KEY)
    return Camera(Intrinsics.from_json(metadata[INTRINSICS_KEY]),
                  CameraPose.from_json(metadata[POSE_KEY]))


def codec_from_metadata(metadata: Mapping[str, str], path: str = "frames.parquet") -> DepthCodec:
    """The depth encoding recorded in frames.parquet's schema metadata."""
    _require(metadata, path, DEPTH_KEY)
    return DepthCodec.from_json(metadata[DEPTH_KEY])


def decode_windows(batch: pa.RecordBatch | pa.Table, codec: DepthCodec, k: Intrinsics,
                   path: str = "frames.parquet") -> list[tuple[int, FrameWindow | None]]:
    """(scene_id, window) of each FRAMES_SCHEMA row, None for an empty window."""
    columns = {name: batch.column(name) for name in FRAMES_SCHEMA.names}
    if isinstance(batch, pa.Table):
        columns = {name: c.combine_chunks() for name, c in columns.items()}
    scalars = {name: columns[name].to_numpy() for name in ("scene_id", "u0", "v0", "height",
                                                            "width")}
    image = Window.image(k)
    out: list[tuple[int, FrameWindow | None]] = []
    values = {name: (columns[name].values.to_numpy(), columns[name].offsets.to_numpy())
              for name in ("depth", "colour", "mask")}
    for i, scene_id in enumerate(scalars["scene_id"]):
        w = Window(int(scalars["u0"][i]), int(scalars["v0"][i]), int(scalars["width"][i]),
                   int(scalars["height"][i]))
        channels = {"depth": 1, "colour": 3, "mask": 1}
        arrays = {}
        for name, (flat, offsets) in values.items():
            a = flat[offsets[i]:offsets[i + 1]]
            if len(a) != w.pixels * channels[name]:
                raise ArtifactError(f"{path}: scene {scene_id}: {name} has {len(a)} values, "
                                    f"expected {w.pixels * channels[name]} for {w.width} x "
                                    f"{w.height}")
            arrays[name] = a
        if w.empty:
            out.append((int(scene_id), None))
            continue
        if w.clip(image) != w:
            raise ArtifactError(f"{path}: scene {scene_id}: window {w} outside the "
                                f"{k.width} x {k.height} image")
        out.append((int(scene_id), FrameWindow(
            w, codec.decode(arrays["depth"]).reshape(w.height, w.width),
            arrays["colour"].reshape(w.height, w.width, 3),
            arrays["mask"].reshape(w.height, w.width))))
    return out


def group_frames(windows: Iterable[tuple[int, FrameWindow | None]]) -> Iterator[Frame]:
    """Frames of (scene_id, window) rows in file order (a scene's rows are together)."""
    for scene_id, group in itertools.groupby(windows, key=lambda row: row[0]):
        yield Frame(scene_id, tuple(w for _, w in group if w is not None))


def read_frames_metadata(path: str, *, action: str | None = None,
                         params: Mapping[str, Any] | None = None) -> dict[str, str]:
    """The schema metadata of frames.parquet at `path` (camera, depth codec), its stamp
    checked first: the frames schema version this code reads and, where given, the action
    and render's params (`meansend.artifacts.check_stamp`)."""
    metadata = read_metadata(path)
    check_stamp(path, metadata, params, schema_version(FRAMES_SCHEMA), action)
    return metadata


def iter_frames(path: str, k: Intrinsics, codec: DepthCodec, *,
                batch_size: int = 256) -> Iterator[Frame]:
    """Every frame of frames.parquet at `path`, in file order, streamed a batch at a time."""
    def rows() -> Iterator[tuple[int, FrameWindow | None]]:
        for batch in iter_batches(path, FRAMES_SCHEMA, batch_size=batch_size):
            yield from decode_windows(batch, codec, k, path)

    yield from group_frames(rows())
