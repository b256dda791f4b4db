"""An RGB-D capture in files: depth and colour images, the camera in YAML, the two objects'
colours; turned into the two point clouds by the project's own segmentation and
back-projection, as the `segment` stage does.

Files. Depth: a 16-bit PNG in millimetres (0 = no reading) or a `.npy` (H, W) float array
in metres (NaN or 0 = no reading); colour: an 8-bit RGB PNG of the same size. The camera
YAML holds `intrinsics` (width, height, fx, fy, cx, cy in pixels, and optionally the
sensor's depth range near, far in metres), `pose` (`position` (3,) metres and `rotation`
(3, 3), whose columns are the optical frame's x right, y down, z forward in the robot
frame) and optionally `colours` (`other`, `toy`: RGB 0..255 each).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from meansend.artifacts import atomic_path, write_text
from meansend.clouds import CloudError, missing_file
from meansend.config.segment import SegmentConfig
from meansend.segmentation import consistent_rim, known_colours, segment_colours
from meansend.sensor.camera import Camera, CameraPose, Intrinsics, backproject
from meansend.sensor.frames import LABELS, ROLES

INTRINSIC_KEYS = ("width", "height", "fx", "fy", "cx", "cy")
MAX_FIELD_OF_VIEW = 170.0  # degrees: a pinhole camera's, whose focal length is in pixels
MILLIMETRES = 1000.0


@dataclass(frozen=True)
class CaptureClouds:
    """The clouds of a capture: role -> (N, 3) float32 metres, robot frame; and the label
    image (H, W) uint8 (0 none, 1 other, 2 toy), the images and camera they came from."""

    clouds: dict[str, np.ndarray]
    labels: np.ndarray
    depth: np.ndarray
    colour: np.ndarray
    camera: Camera


def _number(data: Mapping[str, Any], key: str, source: str, where: str) -> float:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CloudError(f"{source}: {where}.{key}: expected a finite number, got {value!r}")
    return float(value)


def _matrix(value: Any, shape: tuple[int, ...], source: str, key: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        array = np.zeros(0)
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise CloudError(f"{source}: {key}: expected {' x '.join(map(str, shape))} finite numbers")
    return array


def read_pose(data: Any, source: str) -> CameraPose:
    """The `pose` of a camera YAML mapping; a rotation that is not one is a CloudError."""
    if not isinstance(data, Mapping) or not isinstance(data.get("pose"), Mapping):
        raise CloudError(f"{source}: pose: missing (position and rotation of the camera)")
    pose = data["pose"]
    position = _matrix(pose.get("position"), (3,), source, "pose.position")
    rotation = _matrix(pose.get("rotation"), (3, 3), source, "pose.rotation")
    if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
        raise CloudError(f"{source}: pose.rotation: not a rotation matrix (orthonormal, det +1)")
    forward = position + rotation[:, 2]
    return CameraPose(position, rotation, forward, -rotation[:, 1])


def read_camera_yaml(path: str | Path) -> dict[str, Any]:
    """The mapping of a camera YAML file; unreadable or not a mapping is a CloudError."""
    path = Path(path)
    if not path.is_file():
        raise CloudError(f"{path}: {missing_file(path)}")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise CloudError(f"{path}: not valid YAML ({type(exc).__name__})") from None
    if not isinstance(data, Mapping):
        raise CloudError(f"{path}: expected a mapping with intrinsics and pose")
    return dict(data)


def read_camera(path: str | Path) -> Camera:
    """The Camera of a camera YAML file (intrinsics and pose)."""
    data = read_camera_yaml(path)
    source = str(path)
    k = data.get("intrinsics")
    if not isinstance(k, Mapping):
        raise CloudError(f"{source}: intrinsics: missing (width, height, fx, fy, cx, cy)")
    values = {key: _number(k, key, source, "intrinsics") for key in INTRINSIC_KEYS}
    for key in ("width", "height"):
        if values[key] != int(values[key]) or values[key] < 1:
            raise CloudError(f"{source}: intrinsics.{key}: expected a positive whole number")
    for key, size in (("fx", "width"), ("fy", "height")):  # back-projection divides by them
        if values[key] <= 0:
            raise CloudError(f"{source}: intrinsics.{key}: expected a positive focal length in "
                             f"pixels, got {values[key]:g}")
        fov = math.degrees(2 * math.atan(values[size] / (2 * values[key])))
        if fov > MAX_FIELD_OF_VIEW:  # no pinhole camera: millimetres, or metres?
            raise CloudError(f"{source}: intrinsics.{key}: {values[key]:g} gives a field of view "
                             f"of {fov:.1f} degrees across the {values[size]:g} pixels of the "
                             f"{size} (over {MAX_FIELD_OF_VIEW:g}): expected a focal length in "
                             "pixels")
    near = _number(k, "near", source, "intrinsics") if "near" in k else 0.0
    far = _number(k, "far", source, "intrinsics") if "far" in k else math.inf
    if near < 0:
        raise CloudError(f"{source}: intrinsics.near: expected a distance >= 0 metres, got {near:g}")
    if far <= near:  # every reading would be dropped as out of range
        raise CloudError(f"{source}: intrinsics.far: expected more than near ({near:g} m), "
                         f"got {far:g}")
    intrinsics = Intrinsics(width=int(values["width"]), height=int(values["height"]),
                            fx=values["fx"], fy=values["fy"], cx=values["cx"], cy=values["cy"],
                            near=near, far=far, clip_near=near, clip_far=far)
    return Camera(intrinsics, read_pose(data, source))


def read_colours(path: str | Path) -> dict[str, tuple[int, int, int]]:
    """The `colours` of a camera YAML file (role -> RGB), empty when it has none."""
    colours = read_camera_yaml(path).get("colours") or {}
    if not isinstance(colours, Mapping):
        raise CloudError(f"{path}: colours: expected a mapping of other and toy to RGB")
    return {role: parse_colour(colours[role], f"{path}: colours.{role}")
            for role in ROLES if role in colours}


def parse_colour(value: Any, source: str) -> tuple[int, int, int]:
    """An RGB colour from [r, g, b] or 'r,g,b' (0..255 each)."""
    parts = value.split(",") if isinstance(value, str) else value
    try:
        rgb = tuple(int(p) for p in parts)
    except (TypeError, ValueError):
        rgb = ()
    if len(rgb) != 3 or not all(0 <= c <= 255 for c in rgb):
        raise CloudError(f"{source}: expected an RGB colour, three whole numbers 0..255, "
                         f"got {value!r}")
    return rgb  # type: ignore[return-value]


def read_depth(path: str | Path, k: Intrinsics) -> np.ndarray:
    """Depth (H, W) float32 metres, NaN = no reading (0, or outside near..far)."""
    path = Path(path)
    if not path.is_file():
        raise CloudError(f"{path}: {missing_file(path)}")
    if path.suffix.lower() == ".npy":
        try:
            depth = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise CloudError(f"{path}: not a readable .npy array ({type(exc).__name__})") from None
        if depth.ndim != 2 or not np.issubdtype(depth.dtype, np.floating):
            raise CloudError(f"{path}: expected an (H, W) float array of metres, got "
                             f"{depth.shape} {depth.dtype}")
        depth = depth.astype(np.float32)
    elif path.suffix.lower() == ".png":
        image = _read_png(path)
        if image.ndim != 2 or image.dtype != np.uint16:
            raise CloudError(f"{path}: expected a 16-bit single-channel PNG of millimetres")
        depth = (image.astype(np.float64) / MILLIMETRES).astype(np.float32)
    else:
        raise CloudError(f"{path}: unknown depth format {path.suffix!r} (.png in mm, .npy in m)")
    _check_size(path, depth.shape, k)
    depth = depth.copy()
    with np.errstate(invalid="ignore"):
        depth[(depth <= 0) | (depth < k.near) | (depth > k.far)] = np.nan
    if np.isnan(depth).all():
        hint = " (millimetres? a .npy depth is in metres)" if path.suffix.lower() == ".npy" else ""
        raise CloudError(f"{path}: no depth reading within the camera's near..far "
                         f"({k.near:g}..{k.far:g} m){hint}")
    return depth


def read_colour(path: str | Path, k: Intrinsics) -> np.ndarray:
    """Colour (H, W, 3) uint8 RGB of a PNG file."""
    path = Path(path)
    if not path.is_file():
        raise CloudError(f"{path}: {missing_file(path)}")
    image = _read_png(path, mode="RGB")
    _check_size(path, image.shape[:2], k)
    return image


def _read_png(path: Path, mode: str | None = None) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            if image.format != "PNG":
                raise CloudError(f"{path}: a {image.format} image, expected PNG")
            image = image.convert(mode) if mode else image
            array = np.asarray(image)
    except (UnidentifiedImageError, OSError) as exc:
        raise CloudError(f"{path}: not a readable PNG image ({type(exc).__name__})") from None
    return array.astype(np.uint16) if array.dtype in (np.int32, np.uint16) and not mode else array


def _check_size(path: Path, shape: Sequence[int], k: Intrinsics) -> None:
    if tuple(shape) != (k.height, k.width):
        raise CloudError(f"{path}: {shape[1]} x {shape[0]} pixels, the camera's intrinsics say "
                         f"{k.width} x {k.height}")


def capture_clouds(depth: np.ndarray, colour: np.ndarray, camera: Camera,
                   colours: Mapping[str, Sequence[int]], cfg: SegmentConfig,
                   source: str = "capture") -> CaptureClouds:
    """Each role's cloud from depth (H, W) float32 metres (NaN none) and colour (H, W, 3)
    uint8, as `segment` does: colour segmentation against every known colour, the rim filter,
    back-projection. A role with fewer than `cfg.min_points` points is a CloudError."""
    labels = segment_colours(colour, colours, known_colours(), cfg)
    clouds = {}
    for role in ROLES:
        mask = labels == LABELS[role]
        if cfg.rim_filter and mask.any():
            mask = consistent_rim(depth, mask, cfg.rim_tolerance)
        points = backproject(depth, mask, camera).astype(np.float32)
        if len(points) < cfg.min_points:
            raise CloudError(f"{source}: {len(points)} points of the {role} (colour "
                             f"{tuple(colours[role])}), fewer than segment.min_points = "
                             f"{cfg.min_points}: wrong colour, or out of view?")
        clouds[role] = points
    return CaptureClouds(clouds, labels, depth, colour, camera)


def write_capture(directory: str | Path, depth: np.ndarray, colour: np.ndarray, camera: Camera,
                  colours: Mapping[str, Sequence[int]]) -> dict[str, Path]:
    """Write depth.npy (float32 metres, NaN none), depth.png (uint16 millimetres, 0 none),
    colour.png and camera.yaml (intrinsics, pose, colours) under `directory`; their paths."""
    from PIL import Image

    directory = Path(directory)
    paths = {name: directory / name for name in
             ("depth.npy", "depth.png", "colour.png", "camera.yaml")}
    with atomic_path(paths["depth.npy"]) as tmp, open(tmp, "wb") as f:
        np.save(f, np.asarray(depth, dtype=np.float32))
    millimetres = np.nan_to_num(np.round(depth.astype(np.float64) * MILLIMETRES), nan=0.0)
    with atomic_path(paths["depth.png"]) as tmp:
        Image.fromarray(np.clip(millimetres, 0, 65535).astype(np.uint16)).save(tmp, format="PNG")
    with atomic_path(paths["colour.png"]) as tmp:
        Image.fromarray(np.asarray(colour, dtype=np.uint8)).save(tmp, format="PNG")
    k = camera.intrinsics
    document = {
        "intrinsics": {"width": k.width, "height": k.height, "fx": k.fx, "fy": k.fy,
                       "cx": k.cx, "cy": k.cy, "near": k.near, "far": k.far},
        "pose": {"position": camera.pose.position.tolist(),
                 "rotation": camera.pose.rotation.tolist()},
        "colours": {role: [int(c) for c in colours[role]] for role in ROLES},
    }
    write_text(paths["camera.yaml"], yaml.safe_dump(document, sort_keys=False))
    return paths
