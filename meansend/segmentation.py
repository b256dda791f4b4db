"""Colour segmentation of Kinect frames and back-projection to per-object point clouds.

The paper's simple method (docs/SPEC.md section 6): each object has a colour of a known palette,
so a pixel belongs to a role when its colour is nearest to that role's palette colour
among all known colours (palette, table, floor, robot) and near enough. Colours are
compared by chromaticity (r, g) = (R, G)/(R + G + B), which the renderer's lighting
(terms that scale the palette colour, summing to at most 1) leaves unchanged, so shading
does not split an object.
The renderer's ground-truth mask is never read here except by `iou`, for the metric.
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa
from scipy import ndimage

from meansend.artifacts import check_finite, unique_ids
from meansend.config.segment import SegmentConfig
from meansend.errors import ArtifactError
from meansend.parallel import imap_chunks
from meansend.render import SCENES_PER_CHUNK
from meansend.sensor.camera import Camera, Window, backproject, project
from meansend.sensor.frames import LABELS, ROLES, DepthCodec, Frame, FrameWindow, iter_frames
from meansend.world import palette

# A spawned worker's start-up costs as much as hundreds of windowed frames: fewer frames per
# worker than this run faster in this process.
FRAMES_PER_WORKER = 256

POINTS_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("role", pa.string(), nullable=False),
    pa.field("x", pa.float32(), nullable=False),
    pa.field("y", pa.float32(), nullable=False),
    pa.field("z", pa.float32(), nullable=False),
])
"""One row per point: robot frame, metres. Only scenes whose two objects were both kept."""

# Back-projected coordinates repeat (a pixel grid, quantised depth), so the dictionary
# suits them; zstd's level 6 packs them a tenth smaller than its default level 1.
POINTS_OPTIONS = {"compression_level": 6}

DROPPED_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("role", pa.string(), nullable=False),
    pa.field("reason", pa.string(), nullable=False),
    pa.field("points", pa.int64(), nullable=False),
])
"""One row per object that was dropped, with the points it had; its scene has no points."""

OUT_OF_VIEW = "out_of_view"
TOO_FEW_POINTS = "too_few_points"


def chromaticity(rgb: np.ndarray) -> np.ndarray:
    """(..., 2) float32 (r, g) chromaticity of (..., 3) uint8 RGB; black maps to (1/3, 1/3)."""
    rgb = np.asarray(rgb, dtype=np.float32)
    total = rgb.sum(axis=-1, keepdims=True)
    safe = np.where(total > 0, total, 1.0)
    return np.where(total > 0, rgb[..., :2] / safe, np.float32(1.0 / 3.0))


def segment_colours(colour: np.ndarray, targets: Mapping[str, Sequence[int]],
                    known: Sequence[Sequence[int]], cfg: SegmentConfig) -> np.ndarray:
    """Label image (H, W) uint8 (0 none, 1 other, 2 toy) of a colour image (H, W, 3) uint8.

    targets: the scene's colour per role ((3,) uint8 RGB each); known: every colour that
    may appear (palette, table, floor, robot), the targets included or not. A pixel takes
    a role's label when the nearest known colour in chromaticity is that role's, within
    `cfg.max_chroma_distance`, and the pixel is not darker than `cfg.min_brightness`.
    """
    references = [tuple(int(c) for c in rgb) for rgb in known]
    roles = {role: tuple(int(c) for c in targets[role]) for role in ROLES if role in targets}
    references.extend(rgb for rgb in roles.values() if rgb not in references)
    ref_chroma = chromaticity(np.asarray(references, dtype=np.uint8))
    # Only pixels within the threshold of a target can take a label: find those first on
    # the whole image, then compare just them with every known colour.
    rgb = colour.astype(np.float32)
    total = rgb[..., 0] + rgb[..., 1] + rgb[..., 2]  # as rgb.sum(-1), exactly, in a tenth of the time
    bright = total >= max(cfg.min_brightness, 1)
    limit = np.float32(cfg.max_chroma_distance) ** 2
    candidates = np.zeros(colour.shape[:2], dtype=bool)
    for target in roles.values():
        r0, g0 = ref_chroma[references.index(target)]
        candidates |= (rgb[..., 0] - r0 * total) ** 2 + (rgb[..., 1] - g0 * total) ** 2 \
            <= limit * total**2
    candidates &= bright
    rows, cols = np.nonzero(candidates)
    chroma = rgb[rows, cols, :2] / total[rows, cols, None]
    distance = ((chroma[:, None, :] - ref_chroma[None, :, :]) ** 2).sum(axis=-1)
    nearest = np.argmin(distance, axis=1)
    labels = np.zeros(colour.shape[:2], dtype=np.uint8)
    for role, target in roles.items():
        hit = nearest == references.index(target)
        labels[rows[hit], cols[hit]] = LABELS[role]
    return labels


def iou(predicted: np.ndarray, truth: np.ndarray) -> float:
    """Intersection over union of two boolean masks (H, W); NaN when both are empty."""
    union = np.count_nonzero(predicted | truth)
    return float(np.count_nonzero(predicted & truth) / union) if union else float("nan")


@dataclass(frozen=True)
class ObjectCloud:
    """One object's outcome in one scene: its points (N, 3) float32, metres, robot frame,
    its colour-mask pixel count, its IoU with the ground truth (NaN when neither mask has a
    pixel), and why it was dropped (None when kept)."""

    role: str
    points: np.ndarray
    pixels: int
    iou: float
    reason: str | None


def in_view(position: Sequence[float], camera: Camera) -> bool:
    """Whether a robot-frame point (3,) metres projects inside the image and the depth range."""
    uv, z = project(np.asarray(position, dtype=np.float64)[None, :], camera)
    k = camera.intrinsics
    u, v = uv[0]
    inside = -0.5 <= u <= k.width - 0.5 and -0.5 <= v <= k.height - 0.5
    return bool(inside and k.near <= z[0] <= k.far)


def consistent_rim(depth: np.ndarray, mask: np.ndarray, tolerance: float) -> np.ndarray:
    """`mask` (H, W) bool without the rim pixels whose depth is off their object's surface.

    Lateral noise moves depth across occluding edges, so a pixel on the rim of an object's
    colour mask may read the surface behind it (a "flying pixel"). A rim pixel (one with a
    pixel outside the mask among its 8 neighbours) is kept when its depth lies within
    `tolerance` metres of the depths of its interior neighbours, or when it has none.
    """
    rows, cols = np.nonzero(mask)
    top, left = max(rows.min() - 1, 0), max(cols.min() - 1, 0)
    box = (slice(top, rows.max() + 2), slice(left, cols.max() + 2))
    m, z = mask[box], depth[box]
    interior = ndimage.binary_erosion(m, np.ones((3, 3), dtype=bool))
    known = interior & np.isfinite(z)
    highest = ndimage.maximum_filter(np.where(known, z, -np.inf), size=3)
    lowest = ndimage.minimum_filter(np.where(known, z, np.inf), size=3)
    with np.errstate(invalid="ignore"):
        near = (z >= lowest - tolerance) & (z <= highest + tolerance)
    keep = interior | (m & (near | ~np.isfinite(highest) | ~np.isfinite(z)))
    out = np.zeros_like(mask)
    out[box] = keep
    return out


def object_clouds(depth: np.ndarray, colour: np.ndarray, truth: np.ndarray, camera: Camera,
                  targets: Mapping[str, Sequence[int]], positions: Mapping[str, Sequence[float]],
                  known: Sequence[Sequence[int]],
                  cfg: SegmentConfig) -> tuple[np.ndarray, list[ObjectCloud]]:
    """Segment one whole frame: the label image (H, W) uint8 and one `ObjectCloud` per role.

    depth (H, W) float32 metres (NaN = no reading), colour (H, W, 3) uint8, truth (H, W)
    uint8 ground-truth labels (for the IoU only); targets: colour per role; positions: each
    object's centre (3,) metres, robot frame, used only to name why an object was dropped.
    """
    k = camera.intrinsics
    frame = Frame(-1, (FrameWindow(Window.image(k), depth, colour, truth),))
    labels, clouds = frame_clouds(frame, camera, targets, positions, known, cfg)
    return labels[0], clouds


def frame_clouds(frame: Frame, camera: Camera, targets: Mapping[str, Sequence[int]],
                 positions: Mapping[str, Sequence[float]], known: Sequence[Sequence[int]],
                 cfg: SegmentConfig) -> tuple[list[np.ndarray], list[ObjectCloud]]:
    """Segment a frame window by window: the label image (h, w) uint8 of each window, and one
    `ObjectCloud` per role, its points those of every window in order (row-major in each),
    each window back-projected with its own intrinsics (the camera's, offset).

    `camera` is the whole image's; pixels outside the windows are neither object, in the
    colour segmentation as in the ground truth, so the IoU is that of the whole image.
    """
    labels = [segment_colours(w.colour, targets, known, cfg) for w in frame.windows]
    clouds = []
    for role in ROLES:
        parts, pixels, both, either = [], 0, 0, 0
        for window, label in zip(frame.windows, labels, strict=True):
            mask = label == LABELS[role]
            truth = window.mask == LABELS[role]
            n = int(np.count_nonzero(mask))
            pixels += n
            both += int(np.count_nonzero(mask & truth))
            either += int(np.count_nonzero(mask | truth))
            if cfg.rim_filter and n:
                mask = consistent_rim(window.depth, mask, cfg.rim_tolerance)
            parts.append(backproject(window.depth, mask, camera.window(window.window)))
        points = (np.concatenate(parts) if parts else np.empty((0, 3))).astype(np.float32)
        reason = None
        if len(points) < cfg.min_points:
            reason = TOO_FEW_POINTS if in_view(positions[role], camera) else OUT_OF_VIEW
        clouds.append(ObjectCloud(role, points, pixels, both / either if either else float("nan"),
                                  reason))
    return labels, clouds


def points_table(scenes: Sequence[tuple[int, list[ObjectCloud]]]) -> pa.Table:
    """POINTS_SCHEMA rows of the scenes whose every object was kept, in the order given."""
    ids, roles, xyz = [], [], []
    for scene_id, clouds in scenes:
        if any(c.reason is not None for c in clouds):
            continue
        for cloud in clouds:
            ids.append(np.full(len(cloud.points), scene_id, dtype=np.int64))
            roles.extend([cloud.role] * len(cloud.points))
            xyz.append(cloud.points)
    points = np.concatenate(xyz) if xyz else np.empty((0, 3), dtype=np.float32)
    return pa.table({
        "scene_id": pa.array(np.concatenate(ids) if ids else np.empty(0, np.int64), pa.int64()),
        "role": pa.array(roles, pa.string()),
        "x": pa.array(points[:, 0], pa.float32()),
        "y": pa.array(points[:, 1], pa.float32()),
        "z": pa.array(points[:, 2], pa.float32()),
    }, schema=POINTS_SCHEMA)


def dropped_table(scenes: Sequence[tuple[int, list[ObjectCloud]]]) -> pa.Table:
    """DROPPED_SCHEMA rows, one per dropped object, in the order given."""
    rows = [(scene_id, c.role, c.reason, len(c.points))
            for scene_id, clouds in scenes for c in clouds if c.reason is not None]
    return pa.table({
        "scene_id": pa.array([r[0] for r in rows], pa.int64()),
        "role": pa.array([r[1] for r in rows], pa.string()),
        "reason": pa.array([r[2] for r in rows], pa.string()),
        "points": pa.array([r[3] for r in rows], pa.int64()),
    }, schema=DROPPED_SCHEMA)


def segment_report(scenes: Sequence[tuple[int, list[ObjectCloud]]]) -> dict:
    """The metrics of `reports/segment/<a>.json`: IoU against the ground truth (median and
    5th percentile, over the objects that are in either mask, all and per role), points per
    kept object (median per role) and dropped objects by reason."""
    clouds = [c for _, scene in scenes for c in scene]

    def iou_stats(values: list[float]) -> dict:
        values = [v for v in values if v == v]
        if not values:
            return {"median": float("nan"), "p5": float("nan"), "objects": 0}
        return {"median": float(np.median(values)), "p5": float(np.percentile(values, 5)),
                "objects": len(values)}

    reasons: dict[str, int] = {}
    for c in clouds:
        if c.reason is not None:
            reasons[c.reason] = reasons.get(c.reason, 0) + 1
    kept = [scene_id for scene_id, scene in scenes if all(c.reason is None for c in scene)]
    counts = {role: [len(c.points) for c in clouds if c.role == role and c.reason is None]
              for role in ROLES}
    return {
        "scenes": len(scenes),
        "kept_scenes": len(kept),
        "iou": {"all": iou_stats([c.iou for c in clouds]),
                **{role: iou_stats([c.iou for c in clouds if c.role == role]) for role in ROLES}},
        "points": {role: {"median": float(np.median(n)) if n else float("nan"),
                          "min": int(min(n)) if n else 0} for role, n in counts.items()},
        "dropped": dict(sorted(reasons.items())),
    }


@dataclass(frozen=True)
class SegmentJob:
    """What a worker needs to segment frames: the camera (from frames.parquet's metadata),
    the `segment` params and every colour that may appear ((3,) uint8 RGB each)."""

    camera: Camera
    cfg: SegmentConfig
    known: tuple[tuple[int, int, int], ...]
    codec: DepthCodec


@dataclass(frozen=True)
class SceneInput:
    """One scene to segment: its frame (decoded from frames.parquet) and, from its trial, the
    colour ((3,) uint8 RGB) and base position ((3,) metres, robot frame) of each role."""

    frame: Frame
    targets: dict[str, tuple[int, int, int]]
    positions: dict[str, tuple[float, float, float]]

    @property
    def scene_id(self) -> int:
        return self.frame.scene_id


def known_colours() -> tuple[tuple[int, int, int], ...]:
    """Every colour a frame may show: the role palettes, the table, the floor, the robot."""
    return (*palette.PALETTE.values(), palette.TABLE, palette.FLOOR, palette.ROBOT)


def trial_inputs(trials: pa.Table, path: str = "trials.parquet") -> dict[int, dict[str, Any]]:
    """The columns segmentation needs of each trial (role colours and positions), by scene_id."""
    columns = ["scene_id", *(f"{role}_{key}" for role in ROLES for key in ("color", "position"))]
    missing = [c for c in columns if c not in trials.column_names]
    if missing:
        raise ArtifactError(f"{path}: missing column {missing[0]!r} (wrong schema)")
    unique_ids(path, trials.column("scene_id").to_pylist())
    used = trials.select(columns)
    check_finite(path, used)
    return {int(row["scene_id"]): row for row in used.to_pylist()}


def segment_scene(job: SegmentJob, item: SceneInput) -> tuple[list[np.ndarray],
                                                             list[ObjectCloud]]:
    """The label image (h, w) uint8 of each window and the clouds of one scene."""
    return frame_clouds(item.frame, job.camera, item.targets, item.positions, job.known, job.cfg)


def scene_labels(job: SegmentJob, item: SceneInput) -> np.ndarray:
    """The label image (H, W) uint8 of one scene's whole image (0 outside its windows)."""
    k = job.camera.intrinsics
    labels = np.zeros((k.height, k.width), dtype=np.uint8)
    for window in item.frame.windows:
        labels[window.window.slices] = segment_colours(window.colour, item.targets, job.known,
                                                       job.cfg)
    return labels


def segment_chunk(job: SegmentJob, items: list[SceneInput]) -> list[list[ObjectCloud]]:
    """The clouds of each scene of a chunk, in order (an `imap_chunks` worker)."""
    return [segment_scene(job, item)[1] for item in items]


def scene_input(frame: Frame, trials: Mapping[int, Mapping[str, Any]],
                path: str = "frames.parquet") -> SceneInput:
    """A frame joined with its trial row (by scene_id)."""
    trial = trials.get(frame.scene_id)
    if trial is None:
        raise ArtifactError(f"{path}: scene {frame.scene_id} is not in the trials "
                            "(frames older than trials.parquet? re-run render)")
    return SceneInput(
        frame, {role: tuple(int(c) for c in trial[f"{role}_color"]) for role in ROLES},
        {role: tuple(float(c) for c in trial[f"{role}_position"]) for role in ROLES})


def segment_frames(path: str, trials: Mapping[int, Mapping[str, Any]], job: SegmentJob, *,
                   workers: int, desc: str) -> Iterator[list[tuple[SceneInput, list[ObjectCloud]]]]:
    """(scene, clouds) of every frame of frames.parquet at `path`, in file order, a chunk at a
    time: frames stream from the file through the worker pool, so few are in memory at once."""
    seen: set[int] = set()
    sent: deque[SceneInput] = deque()  # the scenes in flight, in order, to pair with results

    def scenes() -> Iterator[SceneInput]:
        for frame in iter_frames(path, job.camera.intrinsics, job.codec):
            item = scene_input(frame, trials, path)
            if item.scene_id in seen:
                raise ArtifactError(f"{path}: duplicate scene id {item.scene_id} (two frames)")
            seen.add(item.scene_id)
            sent.append(item)
            yield item

    for clouds in imap_chunks(functools.partial(segment_chunk, job), scenes(), workers=workers,
                              desc=desc, chunk_size=SCENES_PER_CHUNK, total=len(trials),
                              min_per_worker=FRAMES_PER_WORKER):
        yield [(sent.popleft(), scene_clouds) for scene_clouds in clouds]
    unseen = sorted(set(trials) - seen)
    if unseen:
        raise ArtifactError(f"{path}: no frame of scene {unseen[0]} of the trials "
                            "(frames older than trials.parquet? re-run render)")
