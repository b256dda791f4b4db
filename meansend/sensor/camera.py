"""The Kinect's pinhole geometry: intrinsics, pose, pybullet matrices, depth, back-projection.

Conventions. Pixel (u, v) is column u, row v, row 0 at the top; its centre is at integer
coordinates, so the principal point of a W x H image is ((W - 1)/2, (H - 1)/2). The camera
frame is the optical one (x right, y down, z forward, as Rerun's RDF); depth is z in that
frame, in metres, not the distance along the ray.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import asdict, dataclass

import numpy as np

from meansend.config.render import CameraConfig


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics: image size (pixels), focal lengths and principal point (pixels),
    the sensor's depth range and the renderer's clip planes (metres)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    near: float
    far: float
    clip_near: float
    clip_far: float

    @property
    def matrix(self) -> np.ndarray:
        """(3, 3) float64 K, pixels."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> Intrinsics:
        return cls(**json.loads(text))


@dataclass(frozen=True, order=True)
class Window:
    """A rectangle of the image: columns u0 .. u0 + width - 1, rows v0 .. v0 + height - 1."""

    u0: int
    v0: int
    width: int
    height: int

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, columns) of this window in a full image."""
        return slice(self.v0, self.v0 + self.height), slice(self.u0, self.u0 + self.width)

    @property
    def pixels(self) -> int:
        return self.width * self.height

    @property
    def empty(self) -> bool:
        return self.width <= 0 or self.height <= 0

    def intrinsics(self, k: Intrinsics) -> Intrinsics:
        """The intrinsics of this window of an image of intrinsics `k`: the same camera, its
        principal point moved by the window's offset (an off-axis view)."""
        return dataclasses.replace(k, width=self.width, height=self.height,
                                   cx=k.cx - self.u0, cy=k.cy - self.v0)

    def grow(self, left: int, top: int, right: int, bottom: int) -> Window:
        """This window with that many pixels more on each side (fewer, where negative)."""
        return Window(self.u0 - left, self.v0 - top, self.width + left + right,
                      self.height + top + bottom)

    def clip(self, other: Window) -> Window:
        """The part of this window inside `other` (empty: width or height 0)."""
        u0, v0 = max(self.u0, other.u0), max(self.v0, other.v0)
        u1 = min(self.u0 + self.width, other.u0 + other.width)
        v1 = min(self.v0 + self.height, other.v0 + other.height)
        return Window(u0, v0, max(u1 - u0, 0), max(v1 - v0, 0))

    def union(self, other: Window) -> Window:
        """The smallest window holding both."""
        u0, v0 = min(self.u0, other.u0), min(self.v0, other.v0)
        u1 = max(self.u0 + self.width, other.u0 + other.width)
        v1 = max(self.v0 + self.height, other.v0 + other.height)
        return Window(u0, v0, u1 - u0, v1 - v0)

    def within(self, other: Window) -> Window:
        """This window's coordinates relative to `other`'s corner."""
        return Window(self.u0 - other.u0, self.v0 - other.v0, self.width, self.height)

    @classmethod
    def image(cls, k: Intrinsics) -> Window:
        """The whole image of intrinsics `k`."""
        return cls(0, 0, k.width, k.height)


@dataclass(frozen=True)
class CameraPose:
    """The camera in the robot frame: `rotation` (3, 3) float64 maps optical-frame vectors to
    robot-frame vectors (its columns are the camera's x right, y down, z forward); `position`
    (3,) float64 metres. Also kept: the `target` and `up` it was built from (for pybullet)."""

    position: np.ndarray
    rotation: np.ndarray
    target: np.ndarray
    up: np.ndarray

    def to_robot(self, points: np.ndarray) -> np.ndarray:
        """Optical-frame points (N, 3) metres as robot-frame points (N, 3)."""
        return points @ self.rotation.T + self.position

    def to_json(self) -> str:
        return json.dumps({"position": self.position.tolist(), "rotation": self.rotation.tolist(),
                           "target": self.target.tolist(), "up": self.up.tolist()}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> CameraPose:
        data = json.loads(text)
        return cls(**{k: np.asarray(data[k], dtype=np.float64)
                      for k in ("position", "rotation", "target", "up")})


@dataclass(frozen=True)
class Camera:
    intrinsics: Intrinsics
    pose: CameraPose

    def window(self, window: Window) -> Camera:
        """The same camera seeing only `window` of its image (see `Window.intrinsics`)."""
        return Camera(window.intrinsics(self.intrinsics), self.pose)


def camera_from_config(cfg: CameraConfig) -> Camera:
    """The Kinect of `render.camera`: square pixels, principal point at the image centre."""
    intrinsics = Intrinsics(
        width=cfg.width, height=cfg.height, fx=cfg.focal_px, fy=cfg.focal_px,
        cx=(cfg.width - 1) / 2.0, cy=(cfg.height - 1) / 2.0,
        near=cfg.near, far=cfg.far, clip_near=cfg.clip_near, clip_far=cfg.clip_far)
    return Camera(intrinsics, look_at(cfg.position, cfg.target, cfg.up))


def look_at(position, target, up) -> CameraPose:
    """The pose of a camera at `position` looking at `target`, image up towards `up`
    (robot frame, metres)."""
    position = np.asarray(position, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    up = np.asarray(up, dtype=np.float64)
    forward = target - position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    return CameraPose(position, np.stack([right, down, forward], axis=1), target, up)


def view_matrix(pose: CameraPose) -> list[float]:
    """pybullet's view matrix (OpenGL, column-major 16 floats) of `pose`."""
    # OpenGL's camera looks down -z with y up: flip the optical frame's y and z.
    gl_from_robot = np.diag([1.0, -1.0, -1.0]) @ pose.rotation.T
    view = np.eye(4)
    view[:3, :3] = gl_from_robot
    view[:3, 3] = -gl_from_robot @ pose.position
    return view.T.reshape(-1).tolist()


def projection_matrix(k: Intrinsics) -> list[float]:
    """pybullet's projection matrix (OpenGL, column-major 16 floats) for intrinsics `k`.

    Built from the intrinsics rather than a field of view so that the principal point and
    the clip planes are exactly those of `k`.
    """
    n, f = k.clip_near, k.clip_far
    proj = np.zeros((4, 4))
    proj[0, 0] = 2.0 * k.fx / k.width
    proj[1, 1] = 2.0 * k.fy / k.height
    # TinyRenderer samples column u at NDC x = 2u/W - 1 and row v at NDC y = 1 - 2(v + 1)/H
    # (pixel corners, not centres; tests/test_sensor_render.py measures it on a box), so these
    # offsets put each sample on the ray of pixel centre (u, v) of K.
    proj[0, 2] = 1.0 - 2.0 * k.cx / k.width
    proj[1, 2] = 2.0 * (k.cy + 1.0) / k.height - 1.0
    proj[2, 2] = -(f + n) / (f - n)
    proj[2, 3] = -2.0 * f * n / (f - n)
    proj[3, 2] = -1.0
    return proj.T.reshape(-1).tolist()


def metric_depth(buffer: np.ndarray, k: Intrinsics) -> np.ndarray:
    """Depth z (H, W) float32, metres, from the renderer's depth buffer (H, W) in [0, 1]:
    z = far*near/(far - (far - near)*d) with the clip planes; NaN outside [k.near, k.far]
    (including pixels that hit nothing)."""
    d = np.asarray(buffer, dtype=np.float64)
    n, f = k.clip_near, k.clip_far
    z = f * n / (f - (f - n) * d)
    z[(z < k.near) | (z > k.far) | (d >= 1.0)] = np.nan
    return z.astype(np.float32)


def backproject(depth: np.ndarray, mask: np.ndarray, camera: Camera) -> np.ndarray:
    """(N, 3) float64 robot-frame points, metres, of the pixels in boolean `mask` (H, W) that
    have a depth reading; rows in image order (row-major)."""
    k = camera.intrinsics
    rows, cols = np.nonzero(mask & np.isfinite(depth))
    z = depth[rows, cols].astype(np.float64)
    local = np.stack([(cols - k.cx) / k.fx * z, (rows - k.cy) / k.fy * z, z], axis=1)
    return camera.pose.to_robot(local)


def project(points: np.ndarray, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (N, 2) float64 (u, v) and depths (N,) float64 metres of robot-frame
    points (N, 3); depth <= 0 means behind the camera."""
    local = (np.asarray(points, dtype=np.float64) - camera.pose.position) @ camera.pose.rotation
    k = camera.intrinsics
    z = local[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.stack([k.fx * local[:, 0] / z + k.cx, k.fy * local[:, 1] / z + k.cy], axis=1)
    return uv, z
