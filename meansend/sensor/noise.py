"""The Kinect v1 noise model of docs/SPEC.md section 5, as pure numpy functions of depth images.

Inputs are noise-free depth images z (H, W) float32, metres (optical-frame z, NaN = no
surface) and the surface angle theta (H, W) float32, radians, between the surface normal
and the pixel's ray, estimated from the depth itself. Every random draw comes from the
`numpy.random.Generator` passed in, in a fixed order, so a frame is a function of (true
depth, config, generator state). Arrays are float32: a 640 x 480 frame is read out in tens
of milliseconds, and float32 resolves depth to under a micrometre.
"""

from __future__ import annotations

import functools
from statistics import NormalDist

import numpy as np

from meansend.config.render import (
    AxialNoiseConfig,
    ColourNoiseConfig,
    LateralNoiseConfig,
    NoiseConfig,
    QuantisationConfig,
)
from meansend.sensor.camera import Intrinsics

HALF_PI = np.float32(np.pi / 2.0)
GAUSSIAN_LEVELS = 1 << 16


@functools.cache
def _normal_quantiles() -> np.ndarray:
    # the standard library's inverse CDF, not scipy.special's, which every render and segment
    # process would otherwise import for this table alone; the float32 table is the same
    inverse = NormalDist().inv_cdf
    return np.array([inverse((i + 0.5) / GAUSSIAN_LEVELS) for i in range(GAUSSIAN_LEVELS)],
                    dtype=np.float64).astype(np.float32)


def gaussian(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Standard normal draws of `shape`, float32, by inverse CDF on a 16-bit uniform.

    Cheaper than `rng.standard_normal` for a frame's millions of draws (benchmarks/render.py
    times the noise terms; docs/SPEED.md); the law
    differs from N(0, 1) only beyond 4.3 sigma (truncated) and in steps of 1/65536 of the CDF.
    """
    return _normal_quantiles()[rng.integers(0, GAUSSIAN_LEVELS, size=shape, dtype=np.uint16)]


@functools.lru_cache(maxsize=16)  # bounded: every window of every frame has intrinsics of its own
def _pixel_offsets(k: Intrinsics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u = (np.arange(k.width, dtype=np.float32) - np.float32(k.cx))[None, :]
    v = (np.arange(k.height, dtype=np.float32) - np.float32(k.cy))[:, None]
    ray = np.sqrt((u / np.float32(k.fx)) ** 2 + (v / np.float32(k.fy)) ** 2 + np.float32(1.0))
    return u, v, ray


def surface_angle(depth: np.ndarray, k: Intrinsics) -> np.ndarray:
    """Angle (H, W) float32, radians in [0, pi/2], between each pixel's ray and the surface
    normal estimated from `depth` by central differences.

    For the back-projected surface P(u, v) = z * ((u - cx)/fx, (v - cy)/fy, 1), the normal
    dP/du x dP/dv is parallel to n = (-fx z_u, -fy z_v, (u - cx) z_u + (v - cy) z_v + z), and
    n . ray = z, so cos(theta) = z / (|n| |ray|) needs no 3D arrays. At an occluding edge the
    difference spans the jump, so the estimated surface runs along the ray and the angle
    approaches pi/2, as a Kinect's block matcher fails there. NaN where the depth or a
    neighbour needed for the difference is missing.
    """
    z = np.asarray(depth, dtype=np.float32)
    z_v, z_u = np.gradient(z)
    u, v, ray = _pixel_offsets(k)
    normal = np.sqrt((np.float32(k.fx) * z_u) ** 2 + (np.float32(k.fy) * z_v) ** 2
                     + (u * z_u + v * z_v + z) ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.abs(z) / (normal * ray)
    return np.arccos(np.clip(cosine, 0.0, 1.0))


def axial_sigma(z: np.ndarray, theta: np.ndarray, cfg: AxialNoiseConfig) -> np.ndarray:
    """Axial noise std (same shape as z) float32, metres (Nguyen et al. 2012); theta radians.

    The angular term applies only above `cfg.min_angle_deg`; NaN angles count as 0.
    """
    z = np.asarray(z, dtype=np.float32)
    theta = np.asarray(theta, dtype=np.float32)
    sigma = np.float32(cfg.base) + np.float32(cfg.quadratic) * (z - np.float32(cfg.offset)) ** 2
    steep = theta > np.float32(np.radians(cfg.min_angle_deg))  # False for NaN
    t = theta[steep]
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma[steep] += np.float32(cfg.angular) / np.sqrt(z[steep]) * t**2 / (HALF_PI - t) ** 2
    return sigma


def lateral_sigma(theta: np.ndarray, cfg: LateralNoiseConfig) -> np.ndarray:
    """Lateral noise std float32, pixels: base_px + angular*theta/(pi/2 - theta), theta radians
    (NaN counts as 0), capped at `cfg.max_px` where the angle term diverges."""
    theta = np.asarray(theta, dtype=np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma = np.float32(cfg.base_px) + np.float32(cfg.angular) * theta / (HALF_PI - theta)
    sigma[np.isnan(sigma)] = np.float32(cfg.base_px)
    return np.minimum(sigma, np.float32(cfg.max_px))


def displace_lateral(depth: np.ndarray, theta: np.ndarray, cfg: LateralNoiseConfig,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel reads the depth (and angle) of a neighbour displaced by a Gaussian of std
    `lateral_sigma(theta)` in u and in v, rounded to whole pixels and clipped at `cfg.max_px`
    and at the image border: (depth, theta) of the same shapes and dtypes as the inputs."""
    height, width = depth.shape
    sigma = lateral_sigma(theta, cfg)
    reach = int(cfg.max_px)
    du = np.clip(np.rint(gaussian(rng, (height, width)) * sigma), -reach, reach).astype(np.int32)
    dv = np.clip(np.rint(gaussian(rng, (height, width)) * sigma), -reach, reach).astype(np.int32)
    rows = np.clip(np.arange(height, dtype=np.int32)[:, None] + dv, 0, height - 1)
    cols = np.clip(np.arange(width, dtype=np.int32)[None, :] + du, 0, width - 1)
    source = rows * width + cols
    return np.take(depth, source), np.take(theta, source)


def add_axial(depth: np.ndarray, theta: np.ndarray, cfg: AxialNoiseConfig,
              rng: np.random.Generator) -> np.ndarray:
    """`depth` (H, W) plus Gaussian noise of std `axial_sigma(depth, theta)`; float32 metres."""
    z = np.asarray(depth, dtype=np.float32)
    return z + gaussian(rng, z.shape) * axial_sigma(z, theta, cfg)


def disparity_step(z: np.ndarray, focal_px: float, cfg: QuantisationConfig) -> np.ndarray:
    """The depth step (float64, metres) of one disparity level at depth z metres:
    z^2 * subpixel/(f*b) to first order, so it grows as z^2."""
    return np.asarray(z, dtype=np.float64) ** 2 * cfg.subpixel / (focal_px * cfg.baseline)


def quantise(depth: np.ndarray, focal_px: float, cfg: QuantisationConfig) -> np.ndarray:
    """Depth (float64 in, float64 out; float32 in, float32 out), metres, rounded to the
    nearest disparity level f*b/z in steps of `cfg.subpixel` px (Khoshelham and Oude Elberink)."""
    z = np.asarray(depth)
    dtype = z.dtype if z.dtype in (np.float32, np.float64) else np.float64
    fb = dtype.type(focal_px * cfg.baseline)
    step = dtype.type(cfg.subpixel)
    with np.errstate(divide="ignore", invalid="ignore"):
        return fb / (np.rint(fb / (z.astype(dtype) * step)) * step)


def projector_shadow(depth: np.ndarray, k: Intrinsics, baseline: float) -> np.ndarray:
    """(H, W) bool: pixels the IR projector, `baseline` metres along the camera's x axis (to
    the image's right), cannot see, so the Kinect has no depth there.

    A surface point at column u and depth z sits at projector column u - f*b/z; it is in
    shadow when a pixel further right (towards the projector) has a smaller projector column,
    i.e. a nearer surface on its line of light. Pixels with no surface cast no shadow.
    """
    z = np.asarray(depth, dtype=np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        column = np.arange(k.width, dtype=np.float32)[None, :] - np.float32(k.fx * baseline) / z
    column[np.isnan(column)] = np.inf
    nearest_right = np.minimum.accumulate(column[:, ::-1], axis=1)[:, ::-1]
    beyond = np.full_like(column, np.inf)
    beyond[:, :-1] = nearest_right[:, 1:]
    return np.isfinite(z) & (beyond < column)


def kinect_depth(depth: np.ndarray, k: Intrinsics, cfg: NoiseConfig,
                 rng: np.random.Generator) -> np.ndarray:
    """The Kinect's reading (H, W) float32, metres, NaN = no reading, of a noise-free depth
    image (H, W) of the renderer (NaN outside the range).

    In order: missing depth (projector shadow, grazing angles and occluding edges) from the
    true surface; lateral displacement; axial noise; disparity quantisation; range check.
    A disabled term draws nothing from `rng`.
    """
    z = np.array(depth, dtype=np.float32)
    theta = surface_angle(z, k)
    missing = np.zeros(z.shape, dtype=bool)
    if cfg.shadow.enabled:
        missing |= projector_shadow(z, k, cfg.quantisation.baseline)
    if cfg.grazing.enabled:
        missing |= np.isfinite(z) & ~(theta <= np.float32(np.radians(cfg.grazing.max_angle_deg)))
    z[missing] = np.nan
    if cfg.lateral.enabled:
        z, theta = displace_lateral(z, theta, cfg.lateral, rng)
    if cfg.axial.enabled:
        z = add_axial(z, theta, cfg.axial, rng)
    if cfg.quantisation.enabled:
        z = quantise(z, k.fx, cfg.quantisation)
    with np.errstate(invalid="ignore"):
        z[(z < k.near) | (z > k.far)] = np.nan
    return z.astype(np.float32, copy=False)


def noisy_colour(colour: np.ndarray, cfg: ColourNoiseConfig,
                 rng: np.random.Generator) -> np.ndarray:
    """(H, W, 3) uint8 colour plus Gaussian noise of `cfg.std` levels per channel, clipped."""
    if not cfg.enabled or cfg.std == 0.0:
        return np.asarray(colour, dtype=np.uint8)
    noise = gaussian(rng, colour.shape) * np.float32(cfg.std)
    return np.clip(np.rint(colour + noise), 0, 255).astype(np.uint8)
