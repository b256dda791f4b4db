"""Schema of the `render` section: the simulated Kinect v1, its noise model and the lighting.

Every noise term of docs/SPEC.md section 5 is its own subsection with an `enabled` switch, so a
term can be turned off (`render.noise.axial.enabled=false`) without touching the others.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from meansend.config.checks import fraction, non_negative, positive, require


@dataclass
class CameraConfig:
    """The Kinect's pose (robot frame, metres), intrinsics (pixels) and depth range (metres).

    `near`/`far` are the sensor's range (no reading outside it); `clip_near`/`clip_far` are the
    renderer's frustum, wider, so that a surface closer than `near` still hides what is behind it.
    """

    position: list[float] = field(default_factory=lambda: [2.3, 0.0, 1.6])
    target: list[float] = field(default_factory=lambda: [0.7, 0.0, 0.0])
    up: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    width: int = 640
    height: int = 480
    focal_px: float = 580.0
    near: float = 0.8
    far: float = 4.0
    clip_near: float = 0.05
    clip_far: float = 20.0

    def __post_init__(self) -> None:
        require(len(self.position) == 3, "position", "must have 3 values")
        require(len(self.target) == 3, "target", "must have 3 values")
        require(len(self.up) == 3, "up", "must have 3 values")
        require(self.width >= 8 and self.height >= 8, "width", "image must be at least 8 x 8")
        positive(self.focal_px, "focal_px")
        require(0 < self.near < self.far, "near", "must satisfy 0 < near < far")
        require(0 < self.clip_near <= self.near, "clip_near", "must satisfy 0 < clip_near <= near")
        require(self.clip_far >= self.far, "clip_far", "must be >= far")
        view = [t - p for t, p in zip(self.target, self.position, strict=True)]
        require(sum(v * v for v in view) > 0, "target", "must differ from position")
        cross = [view[1] * self.up[2] - view[2] * self.up[1],
                 view[2] * self.up[0] - view[0] * self.up[2],
                 view[0] * self.up[1] - view[1] * self.up[0]]
        require(sum(c * c for c in cross) > 1e-12, "up",
                "must not be parallel to the view direction")


@dataclass
class AxialNoiseConfig:
    """Nguyen et al. 2012: sigma_z = base + quadratic*(z - offset)^2 m, plus
    angular/sqrt(z) * theta^2/(pi/2 - theta)^2 where the surface angle theta > min_angle_deg."""

    enabled: bool = True
    base: float = 0.0012
    quadratic: float = 0.0019
    offset: float = 0.4
    angular: float = 0.0001
    min_angle_deg: float = 60.0

    def __post_init__(self) -> None:
        non_negative(self.base, "base")
        non_negative(self.quadratic, "quadratic")
        non_negative(self.angular, "angular")
        require(0.0 <= self.min_angle_deg < 90.0, "min_angle_deg", "must be in [0, 90)")


@dataclass
class LateralNoiseConfig:
    """Nguyen et al. 2012: pixel displacement of std
    sigma_L = base_px + angular*theta/(pi/2 - theta) pixels."""

    enabled: bool = True
    base_px: float = 0.8
    angular: float = 0.035
    max_px: float = 3.0  # displacements are clipped here: the theta term diverges at 90 degrees

    def __post_init__(self) -> None:
        non_negative(self.base_px, "base_px")
        non_negative(self.angular, "angular")
        positive(self.max_px, "max_px")


@dataclass
class QuantisationConfig:
    """Khoshelham and Oude Elberink 2012: disparity f*b/z in steps of `subpixel` px."""

    enabled: bool = True
    baseline: float = 0.075
    subpixel: float = 0.125

    def __post_init__(self) -> None:
        positive(self.baseline, "baseline")
        positive(self.subpixel, "subpixel")


@dataclass
class ShadowConfig:
    """Missing depth where the IR projector (`quantisation.baseline` to the camera's right)
    cannot see the surface: the band beside each occluding edge."""

    enabled: bool = True


@dataclass
class GrazingConfig:
    """Missing depth where the angle between surface normal (estimated from depth) and ray
    exceeds `max_angle_deg`; at occluding edges the estimated normal grazes, so edges drop too."""

    enabled: bool = True
    max_angle_deg: float = 78.0

    def __post_init__(self) -> None:
        require(0.0 < self.max_angle_deg < 90.0, "max_angle_deg", "must be in (0, 90)")


@dataclass
class ColourNoiseConfig:
    """Gaussian noise on each colour channel, in 8-bit levels."""

    enabled: bool = True
    std: float = 2.0

    def __post_init__(self) -> None:
        non_negative(self.std, "std")


@dataclass
class NoiseConfig:
    axial: AxialNoiseConfig = field(default_factory=AxialNoiseConfig)
    lateral: LateralNoiseConfig = field(default_factory=LateralNoiseConfig)
    quantisation: QuantisationConfig = field(default_factory=QuantisationConfig)
    shadow: ShadowConfig = field(default_factory=ShadowConfig)
    grazing: GrazingConfig = field(default_factory=GrazingConfig)
    colour: ColourNoiseConfig = field(default_factory=ColourNoiseConfig)

    def only(self, *terms: str) -> NoiseConfig:
        """A copy with the named terms enabled and every other term disabled."""
        names = [f.name for f in dataclasses.fields(self)]
        unknown = sorted(set(terms) - set(names))
        require(not unknown, "noise", f"unknown terms {unknown} (known: {', '.join(names)})")
        return dataclasses.replace(self, **{
            name: dataclasses.replace(getattr(self, name), enabled=name in terms)
            for name in names})


@dataclass
class LightConfig:
    """TinyRenderer's lighting. Its ambient, diffuse and specular terms all scale the
    palette colour, and ambient + diffuse + specular <= 1 keeps them from saturating a
    channel: a surface renders as a brightness-scaled copy of its palette colour
    (segmentation relies on it)."""

    direction: list[float] = field(default_factory=lambda: [1.0, 0.5, 2.0])
    ambient: float = 0.6
    diffuse: float = 0.4
    specular: float = 0.0
    shadow: bool = False

    def __post_init__(self) -> None:
        require(len(self.direction) == 3, "direction", "must have 3 values")
        # a zero direction lights nothing: every object renders black and segments to nothing
        require(any(v != 0 for v in self.direction), "direction", "must not be the zero vector")
        fraction(self.ambient, "ambient")
        fraction(self.diffuse, "diffuse")
        fraction(self.specular, "specular")
        # 1e-9: a sum of three decimals that make 1 can round above it (0.33 + 0.56 + 0.11)
        require(self.ambient + self.diffuse + self.specular <= 1 + 1e-9,
                "ambient + diffuse + specular",
                f"must be <= 1, got {self.ambient} + {self.diffuse} + {self.specular}: brighter "
                "surfaces saturate, and segmentation reads colours as scaled palette colours")


@dataclass
class WindowConfig:
    """Region-of-interest rendering: TinyRenderer draws only a window around each object's
    projected bounds, wide enough that the noise model reads there what it reads in the
    whole frame, and the frame keeps the part around each object's pixels.

    enabled: false draws the whole frame (the frame still keeps only the objects' part).
    margin_px: pixels kept around the objects' pixels in the frame.
    join_px: two objects' windows are drawn as one when that window has at most this many
    pixels more than the two apart (each drawing has a fixed cost: every body is drawn).
    """

    enabled: bool = True
    margin_px: int = 2
    join_px: int = 16000

    def __post_init__(self) -> None:
        require(self.margin_px >= 1, "margin_px", f"must be >= 1, got {self.margin_px}")
        require(self.join_px >= 0, "join_px", f"must be >= 0, got {self.join_px}")


@dataclass
class DepthStorageConfig:
    """How frames.parquet stores depth without quantisation (with it, depth is stored as
    its disparity level, exactly): uint16 steps of `step_m` metres (rounding <= step_m/2)."""

    step_m: float = 0.0001

    def __post_init__(self) -> None:
        positive(self.step_m, "step_m")


@dataclass
class RenderConfig:
    camera: CameraConfig = field(default_factory=CameraConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    light: LightConfig = field(default_factory=LightConfig)
    window: WindowConfig = field(default_factory=WindowConfig)
    depth_storage: DepthStorageConfig = field(default_factory=DepthStorageConfig)

    def __post_init__(self) -> None:
        require(self.camera.far / self.depth_storage.step_m < 65535, "depth_storage.step_m",
                f"too small for camera.far={self.camera.far} in uint16 steps")
        q = self.noise.quantisation
        if q.enabled:  # else frames.parquet stores depth in metres (depth_storage)
            fb = self.camera.focal_px * q.baseline
            # frames.parquet stores quantised depth as its disparity level, a uint16
            require(fb / (self.camera.near * q.subpixel) < 65535, "noise.quantisation.subpixel",
                    "too small: disparity levels past uint16")
            # level 0 is no depth: the level rint(fb / (z subpixel)) at far must be 1 or more
            require(fb / (self.camera.far * q.subpixel) > 0.5, "noise.quantisation.subpixel",
                    f"too large: the disparity at camera.far={self.camera.far} rounds to level 0 "
                    "(no depth)")
