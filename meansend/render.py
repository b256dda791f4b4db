"""The `render` stage's library: each scene's initial state seen by the simulated Kinect.

A scene is rebuilt from its trial row (poses, no physics) in a visual Simulator, rendered
noise-free by TinyRenderer, then read out through the Kinect noise model with the scene's
own generator `scene_rng(seed, action, scene_id, stream="render")`: a frame depends on its
scene alone, never on the worker or the order.

Region of interest. TinyRenderer's cost follows the pixels it fills, and the objects cover a
few percent of the image, so it draws only a window around each object's projected bounds
(one window around both when that costs fewer pixels than a second drawing saves), each
with an off-axis projection of the same camera and every body in the world, so occlusions
are those of the whole frame. A window reaches past the object far enough that the noise
model (lateral displacement, surface angle, the projector's shadow) reads there exactly the
depths it reads in the whole frame, and the frame keeps only the part around the objects'
pixels (`window_margins`). A frame is a list of such windows, each with its offset.
"""

from __future__ import annotations

import functools
import itertools
import json
import logging
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.artifacts import VERSION_KEY, iter_batches
from meansend.config.render import LightConfig, NoiseConfig, RenderConfig
from meansend.config.simulate import SimulateConfig
from meansend.errors import ArtifactError
from meansend.parallel import imap_chunks
from meansend.seeding import scene_rng
from meansend.sensor.camera import (
    Camera,
    CameraPose,
    Intrinsics,
    Window,
    camera_from_config,
    project,
)
from meansend.sensor.kinect import RawView, capture, composite, read_out, true_view
from meansend.world import rebuild
from meansend.world.simulator import Simulator

log = logging.getLogger("render")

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
])
"""One row per window of a frame, a scene's rows together, in window order; a scene with no
object in view has one empty window (height and width 0). The window is rows v0 .. v0 +
height - 1 and columns u0 .. u0 + width - 1 of the camera's image; its arrays are row-major:
depth (height, width) uint16 in the encoding of the `meansend.frames.depth` metadata
(0 = no reading), colour (height, width, 3) uint8 RGB, mask (height, width) uint8 ground
truth (0 none, 1 other, 2 toy; for tests and metrics only). Pixels outside every window were
not kept."""

ROLES: tuple[str, ...] = ("other", "toy")
LABELS: dict[str, int] = {"other": 1, "toy": 2}  # the mask's labels; 0: neither object

INTRINSICS_KEY = "meansend.camera.intrinsics"
POSE_KEY = "meansend.camera.pose"
DEPTH_KEY = "meansend.frames.depth"
LAYOUT_KEY = "meansend.frames.layout"
LAYOUT = ("one row per window of a frame: rows v0 .. v0 + height - 1, columns u0 .. u0 + width "
          "- 1 of the image; depth: uint16 (height, width), see meansend.frames.depth, 0 = no "
          "reading; colour: uint8 (height, width, 3) RGB; mask: uint8 (height, width), 0 none, "
          "1 other, 2 toy; row-major, row 0 at the top")

# Noisy images compress little: their bytes, split into streams of like bytes, do best
# (the mask, mostly runs, with the dictionary); zstd's level 3 beats its default level 1.
FRAMES_OPTIONS = {"compression_level": 3,
                  "use_dictionary": ["scene_id", "u0", "v0", "height", "width", "mask.list.element"],
                  "column_encoding": {"depth.list.element": "BYTE_STREAM_SPLIT",
                                      "colour.list.element": "BYTE_STREAM_SPLIT"}}

# Scenes per worker task; `imap_chunks` keeps a few chunks per worker in flight.
SCENES_PER_CHUNK = 16
WINDOWS_PER_ROW_GROUP = 1024
# A spawned worker takes about a second to import, connect and build the robot, and draws
# the table and floor once, against about a hundredth of a core-second a frame
# (benchmarks/render.py): fewer frames per worker stay in this process.
SCENES_PER_WORKER = 128

STATIC = ("table", "floor")  # the bodies that `static_background` draws once
_BACKGROUNDS: dict[str, RawView] = {}  # static_background's, by camera and light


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

    def full(self, k: Intrinsics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The whole image (depth NaN, colour black, mask 0 outside the windows): depth
        (H, W) float32, colour (H, W, 3) uint8, mask (H, W) uint8."""
        depth = np.full((k.height, k.width), np.nan, dtype=np.float32)
        colour = np.zeros((k.height, k.width, 3), dtype=np.uint8)
        mask = np.zeros((k.height, k.width), dtype=np.uint8)
        for w in self.windows:
            depth[w.window.slices] = w.depth
            colour[w.window.slices] = w.colour
            mask[w.window.slices] = w.mask
        return depth, colour, mask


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


def window_margins(noise: NoiseConfig, k: Intrinsics) -> tuple[int, int]:
    """(side, right): how many pixels beyond a pixel the noise model reads, on the left, top
    and bottom (side) and on the right (right), so that a window grown by these reads, at the
    pixels it was grown from, what the whole frame reads.

    Lateral noise reads a neighbour up to `max_px` away, whose surface angle needs its own
    neighbours (one pixel); the projector's shadow on a pixel is cast by a nearer surface to
    its right, less than f*b*(1/near - 1/far) pixels away for depths in the sensor's range.
    """
    reach = int(noise.lateral.max_px) if noise.lateral.enabled else 0
    side = reach + 1
    shadow = 0
    if noise.shadow.enabled:
        fb = k.fx * noise.quantisation.baseline
        shadow = math.ceil(fb / k.near - fb / k.far)
    return side, side + shadow


def _project_box(lo: Sequence[float], hi: Sequence[float], camera: Camera) -> Window:
    """The window holding the projection of an axis-aligned box (robot frame, metres), one
    pixel to spare, clipped to the image; the whole image when part of the box is behind
    the camera's near plane."""
    k = camera.intrinsics
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))), dtype=np.float64)
    uv, z = project(corners, camera)
    image = Window.image(k)
    if (z <= k.clip_near).any():
        return image
    u0, v0 = np.floor(uv.min(axis=0)).astype(int) - 1
    u1, v1 = np.ceil(uv.max(axis=0)).astype(int) + 2
    return Window(int(u0), int(v0), int(u1 - u0), int(v1 - v0)).clip(image)


def projected_bounds(client: Any, body: int, camera: Camera) -> Window:
    """The window holding every pixel of `body`: its links' axis-aligned boxes projected (see
    `_project_box`)."""
    boxes = [client.getAABB(body, link) for link in range(-1, client.getNumJoints(body))]
    return _project_box(np.min([b[0] for b in boxes], axis=0),
                        np.max([b[1] for b in boxes], axis=0), camera)


@dataclass(frozen=True)
class RobotLinks:
    """The robot's links that a window may leave out: body id, and for each link with both
    a visual and a collision shape, its index, its projected bounds (`_project_box`) and
    its colour (to restore it)."""

    robot: int
    links: tuple[tuple[int, Window, tuple[float, ...]], ...]

    @classmethod
    def of(cls, client: Any, robot: int, camera: Camera) -> RobotLinks:
        colours: dict[int, tuple[float, ...]] = {}
        for shape in client.getVisualShapeData(robot):
            colours.setdefault(int(shape[1]), tuple(shape[7]))
        links = []
        for link, rgba in sorted(colours.items()):
            if client.getCollisionShapeData(robot, link):  # a box that holds the link's mesh
                lo, hi = client.getAABB(robot, link)
                links.append((link, _project_box(lo, hi, camera), rgba))
        return cls(robot, tuple(links))

    def outside(self, window: Window) -> list[tuple[int, tuple[float, ...]]]:
        """(link, colour) of the links no pixel of which can fall in `window`."""
        return [(link, rgba) for link, box, rgba in self.links
                if box.grow(1, 1, 1, 1).clip(window).empty]


def drawn_windows(bounds: Sequence[Window], k: Intrinsics, cfg: RenderConfig) -> list[Window]:
    """The windows to draw for objects with these projected bounds: each grown by the kept
    margin and `window_margins`, clipped to the image; two that overlap, or whose joint
    window costs at most `cfg.window.join_px` pixels more, drawn as one."""
    side, right = window_margins(cfg.noise, k)
    m = cfg.window.margin_px
    image = Window.image(k)
    grown = [b.grow(side + m, side + m, right + m, side + m).clip(image)
             for b in bounds if not b.empty]
    grown = [g for g in grown if not g.empty]
    if len(grown) == 2:
        a, b = grown
        joint = a.union(b)
        if not a.clip(b).empty or joint.pixels <= a.pixels + b.pixels + cfg.window.join_px:
            grown = [joint]
    return grown


def kept_region(drawn: Window, k: Intrinsics, noise: NoiseConfig) -> Window:
    """The part of a drawn window where the noise model read what it reads in the whole
    frame: all of it but `window_margins` on each side that is not the image's border."""
    side, right = window_margins(noise, k)
    return drawn.grow(-side if drawn.u0 > 0 else 0, -side if drawn.v0 > 0 else 0,
                      -right if drawn.u0 + drawn.width < k.width else 0,
                      -side if drawn.v0 + drawn.height < k.height else 0)


def capture_window(sim: Simulator, bodies: Mapping[str, int], camera: Camera, window: Window,
                   light: LightConfig, background: RawView | None = None,
                   robot: RobotLinks | None = None) -> RawView:
    """TinyRenderer's image of `window` of the scene just rebuilt in `sim` (`bodies` as
    `rebuild` returns them): in one pass, or with `background` (see `static_background`) only
    the robot and the two objects drawn, the table and floor hidden, and composited over it.

    With `robot`, the robot's links that cannot reach into the window are hidden while it is
    drawn: its meshes are most of TinyRenderer's time in a small window, wherever they fall.
    Without shadows a hidden body changes no other pixel, so the image is the same.
    """
    view = camera.window(window)
    client = sim.client
    hidden = robot.outside(window) if robot is not None and not light.shadow else []
    for link, _ in hidden:
        client.changeVisualShape(robot.robot, link, rgbaColor=(0.0, 0.0, 0.0, 0.0))
    try:
        if background is None:
            return capture(client, view, light)
        for name in STATIC:
            client.changeVisualShape(bodies[name], -1, rgbaColor=(0.0, 0.0, 0.0, 0.0))
        rows, cols = window.slices
        back = RawView(background.colour[rows, cols], background.zbuffer[rows, cols],
                       background.body[rows, cols])
        return composite(capture(client, view, light), back)
    finally:
        for link, rgba in hidden:
            client.changeVisualShape(robot.robot, link, rgbaColor=rgba)


def _inside(body: np.ndarray, drawn: Window, bounds: Mapping[str, Window],
            bodies: Mapping[str, int]) -> bool:
    """Whether every pixel of each object in a drawn window's body image lies in its bounds."""
    for role, window in bounds.items():
        rows, cols = np.nonzero(body == bodies[role])
        if len(rows) == 0:
            continue
        inner = window.within(drawn)
        if (rows.min() < inner.v0 or cols.min() < inner.u0 or rows.max() >= inner.v0 + inner.height
                or cols.max() >= inner.u0 + inner.width):
            return False
    return True


def render_scene(sim: Simulator, trial: Mapping[str, Any], camera: Camera, job: RenderJob,
                 background: RawView | None = None) -> Frame:
    """Rebuild one trial's initial state in `sim` (a visual Simulator) and read the Kinect,
    window by window (drawn over `background` if given, see `capture_window`)."""
    scene_id = int(trial["scene_id"])
    cfg = job.render
    k = camera.intrinsics
    bodies = rebuild(sim, trial)
    image = Window.image(k)
    bounds = {role: projected_bounds(sim.client, bodies[role], camera) for role in ROLES}
    drawn = drawn_windows(list(bounds.values()), k, cfg) if cfg.window.enabled else [image]
    robot = RobotLinks.of(sim.client, bodies["robot"], camera) if cfg.window.enabled else None
    raws = [capture_window(sim, bodies, camera, w, cfg.light, background, robot) for w in drawn]
    if drawn != [image] and not all(_inside(raw.body, w, bounds, bodies)
                                    for w, raw in zip(drawn, raws, strict=True)):
        # an object reaches past its projected bounds (they should hold it): draw it all
        log.warning("scene %d: an object outside its projected bounds; drawn whole", scene_id)
        drawn = [image]
        raws = [capture_window(sim, bodies, camera, image, cfg.light, background)]
    rng = scene_rng(job.seed, job.action, scene_id, stream="render")
    kept = []
    for window, raw in zip(drawn, raws, strict=True):
        rows, cols = np.nonzero((raw.body == bodies["other"]) | (raw.body == bodies["toy"]))
        if len(rows) == 0:
            continue  # both objects hidden here: nothing to keep, nothing to draw from rng
        view = camera.window(window)
        reading = read_out(true_view(raw, view), view, cfg.noise, rng)
        m = cfg.window.margin_px
        objects = Window(int(cols.min()), int(rows.min()), int(cols.max() - cols.min() + 1),
                         int(rows.max() - rows.min() + 1))
        crop = objects.grow(m, m, m, m).clip(kept_region(window, k, cfg.noise).within(window))
        r, c = crop.slices
        kept.append(FrameWindow(Window(crop.u0 + window.u0, crop.v0 + window.v0, crop.width,
                                       crop.height),
                                reading.depth[r, c], reading.colour[r, c],
                                ground_truth_mask(raw.body[r, c], bodies)))
    return Frame(scene_id, tuple(kept), tuple(drawn))


def static_background(job: RenderJob, camera: Camera) -> RawView | None:
    """TinyRenderer's image of the table and the floor alone, made once per process.

    They never move and the camera never moves: each window draws only the robot and the
    objects over its part of this. None with shadows on, since then the objects shade the
    table, and None when `use` is false (the render stage's choice, see `render_chunk`).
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


# -- storage ------------------------------------------------------------------------------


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


def iter_frames(path: str, k: Intrinsics, codec: DepthCodec, *,
                batch_size: int = 256) -> Iterator[Frame]:
    """Every frame of frames.parquet at `path`, in file order, streamed a batch at a time."""
    def rows() -> Iterator[tuple[int, FrameWindow | None]]:
        for batch in iter_batches(path, FRAMES_SCHEMA, batch_size=batch_size):
            yield from decode_windows(batch, codec, k, path)

    yield from group_frames(rows())
