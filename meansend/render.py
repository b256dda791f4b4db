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
pixels (`window_margins`). A frame is a list of such windows, each with its offset
(`meansend.sensor.frames`, which also stores them).
"""

from __future__ import annotations

import functools
import itertools
import logging
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from meansend.config.render import LightConfig, NoiseConfig, RenderConfig
from meansend.config.simulate import SimulateConfig
from meansend.parallel import imap_chunks
from meansend.seeding import scene_rng
from meansend.sensor.camera import Camera, Intrinsics, Window, camera_from_config, project
from meansend.sensor.frames import ROLES, Frame, FrameWindow, ground_truth_mask
from meansend.sensor.kinect import RawView, capture, composite, read_out, true_view
from meansend.world import rebuild
from meansend.world.simulator import Simulator, shared_simulator

log = logging.getLogger("render")

# Scenes per worker task; `imap_chunks` keeps a few chunks per worker in flight.
SCENES_PER_CHUNK = 16
# A spawned worker must import, connect, build the robot and draw the table and floor once
# before its first frame, which costs as much as many windowed frames (benchmarks/render.py):
# fewer frames than this per worker stay in this process.
SCENES_PER_WORKER = 128

STATIC = ("table", "floor")  # the bodies that `static_background` draws once
_BACKGROUNDS: dict[str, RawView] = {}  # static_background's, by camera and light


@dataclass(frozen=True)
class RenderJob:
    """What a worker needs besides the trial rows (picklable; the client is made inside)."""

    seed: int
    action: str
    simulate: SimulateConfig
    render: RenderConfig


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
class RobotLink:
    """One robot link that a window may leave out: its index, its projected bounds
    (`_project_box` of its axis-aligned box) and its colour (RGBA 0..1, to restore it)."""

    index: int
    bounds: Window
    colour: tuple[float, ...]


@dataclass(frozen=True)
class RobotLinks:
    """The robot's body id and its links that have both a visual and a collision shape (the
    collision shape's box holds the mesh), as the camera sees them in the scene."""

    robot: int
    links: tuple[RobotLink, ...]

    @classmethod
    def of(cls, client: Any, robot: int, camera: Camera) -> RobotLinks:
        colours: dict[int, tuple[float, ...]] = {}
        for shape in client.getVisualShapeData(robot):
            colours.setdefault(int(shape[1]), tuple(shape[7]))
        links = []
        for link, rgba in sorted(colours.items()):
            if client.getCollisionShapeData(robot, link):
                lo, hi = client.getAABB(robot, link)
                links.append(RobotLink(link, _project_box(lo, hi, camera), rgba))
        return cls(robot, tuple(links))

    def outside(self, window: Window) -> list[RobotLink]:
        """The links no pixel of which can fall in `window`."""
        return [link for link in self.links if link.bounds.grow(1, 1, 1, 1).clip(window).empty]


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
    for link in hidden:
        client.changeVisualShape(robot.robot, link.index, rgbaColor=(0.0, 0.0, 0.0, 0.0))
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
        for link in hidden:
            client.changeVisualShape(robot.robot, link.index, rgbaColor=link.colour)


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
    """Render a chunk of trials with this process's visual Simulator (one pybullet client)."""
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    with shared_simulator(job.simulate, visual=True) as sim:
        return [render_scene(sim, trial, camera, job, background) for trial in trials]


def render_frames(trials: Sequence[Mapping[str, Any]], job: RenderJob, *,
                  workers: int) -> Iterator[list[Frame]]:
    """The frames of `trials` (rows of trials.parquet), in order, a chunk at a time."""
    yield from imap_chunks(functools.partial(render_chunk, job), trials, workers=workers,
                           desc=f"render {job.action}", chunk_size=SCENES_PER_CHUNK,
                           min_per_worker=SCENES_PER_WORKER)
