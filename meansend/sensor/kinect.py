"""Rendering the Kinect's view with pybullet's TinyRenderer, and the noisy frame it reads out."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meansend.config.render import LightConfig, NoiseConfig
from meansend.sensor.camera import Camera, metric_depth, projection_matrix, view_matrix
from meansend.sensor.noise import kinect_depth, noisy_colour
from meansend.world.bullet import BulletClient, pybullet


@dataclass(frozen=True)
class TrueView:
    """What the renderer sees, noise-free: depth (H, W) float32 metres (NaN outside the
    range), colour (H, W, 3) uint8 RGB, body (H, W) int32 pybullet body unique id (-1: none)."""

    depth: np.ndarray
    colour: np.ndarray
    body: np.ndarray


@dataclass(frozen=True)
class KinectFrame:
    """The Kinect's reading: depth (H, W) float32 metres (NaN = no reading), colour (H, W, 3)
    uint8 RGB, registered to the depth image."""

    depth: np.ndarray
    colour: np.ndarray


@dataclass(frozen=True)
class RawView:
    """TinyRenderer's own buffers: colour (H, W, 3) uint8 RGB, zbuffer (H, W) float32 in
    [0, 1] (1: nothing hit), body (H, W) int32 pybullet body unique id (-1: none)."""

    colour: np.ndarray
    zbuffer: np.ndarray
    body: np.ndarray


def capture(client: BulletClient, camera: Camera, light: LightConfig) -> RawView:
    """TinyRenderer's image of the world of `client` from `camera` (no GPU, no window)."""
    k = camera.intrinsics
    _, _, rgba, buffer, seg = client.getCameraImage(
        k.width, k.height, view_matrix(camera.pose), projection_matrix(k),
        lightDirection=light.direction, lightAmbientCoeff=light.ambient,
        lightDiffuseCoeff=light.diffuse, lightSpecularCoeff=light.specular,
        shadow=int(light.shadow), renderer=pybullet.ER_TINY_RENDERER)
    rgba = np.reshape(np.asarray(rgba, dtype=np.uint8), (k.height, k.width, 4))
    buffer = np.reshape(np.asarray(buffer, dtype=np.float32), (k.height, k.width))
    seg = np.reshape(np.asarray(seg, dtype=np.int32), (k.height, k.width))
    # Without the link-index flag the buffer holds body ids; keep the low 24 bits regardless.
    body = np.where(seg < 0, -1, seg & 0xFFFFFF).astype(np.int32)
    return RawView(np.ascontiguousarray(rgba[..., :3]), buffer, body)


def composite(front: RawView, back: RawView) -> RawView:
    """One image of two sets of bodies that were rendered apart, by the same camera and light:
    at each pixel the nearer surface, which is the depth test TinyRenderer does when it draws
    them together. Without shadows a surface's shading does not depend on any other body, so
    this is the one-pass image, except where two surfaces touch: there the two depths agree
    to float rounding and either may win (ties go to `front`): at 640 x 480, 5 pixels in
    lift's 300 default frames, at most 2 in a frame (tests/test_render.py counts them)."""
    near = front.zbuffer <= back.zbuffer
    return RawView(np.where(near[..., None], front.colour, back.colour),
                   np.where(near, front.zbuffer, back.zbuffer),
                   np.where(near, front.body, back.body))


def true_view(raw: RawView, camera: Camera) -> TrueView:
    """The noise-free view of a raw render: metric depth, NaN outside the sensor's range."""
    return TrueView(metric_depth(raw.zbuffer, camera.intrinsics), raw.colour, raw.body)


def render_view(client: BulletClient, camera: Camera, light: LightConfig) -> TrueView:
    """Render the world of `client` from `camera` with TinyRenderer (no GPU, no window)."""
    return true_view(capture(client, camera, light), camera)


def read_out(view: TrueView, camera: Camera, noise: NoiseConfig,
             rng: np.random.Generator) -> KinectFrame:
    """The noisy Kinect frame of a true view: depth first, then colour, from `rng`."""
    depth = kinect_depth(view.depth, camera.intrinsics, noise, rng)
    return KinectFrame(depth, noisy_colour(view.colour, noise.colour, rng))
