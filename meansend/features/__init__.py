"""Relational features of an object pair: PCA state and relational histograms (docs/SPEC.md section 7).

`relational_features(a, b)` is the public entry point; a is object A (the base, obstacle or
rake: role `other`), b object B (the toy), both (N, 3) point clouds in the robot frame
(X front, Y left, Z up), metres. The histograms count all cross pairs d = b - a:

- `hist1d` (6 * n1): s(dx), s(dy), s(dz), atan2(dy, dx), atan2(dz, dx), atan2(dz, dy),
  n1 = 50 bins each, s over [-smax, smax], angles over [-pi, pi];
- `hist2d` (n2 * n2, 15 x 15): (s(d_xy) over [0, smax], s(dz) over [-smax, smax]), C order;
- `hist3d` (n3^3, 10 x 10 x 10): (s(dx), s(dy), s(dz)), C order;

with s(d) = sign(d) ln(1 + |d| / d0), smax = s(dmax) (`meansend.features.bins`). Each is
normalised to sum 1, smoothed by a Gaussian of `smooth_sigma` bins along each axis (wrapping
on angle axes, reflecting at the ends of distance axes, so no mass is lost) and normalised
again. The fast method (`meansend.features.fast`) and the all-pairs reference (`meansend.features.exact`)
give the same counts.

PCA state, 9 values per object, `pca` = [A's 9, B's 9]: centroid (x, y, z) in metres; roll,
pitch, yaw in radians, the ZYX Euler angles of the principal frame R = [e1 e2 e3] (columns in
the robot frame, R = Rz(yaw) Ry(pitch) Rx(roll)); extents along e1, e2, e3 in metres (the
full length, max - min, of the points' projections). The axes are the covariance's
eigenvectors ordered by extent, largest first (ties keep variance order). Sign convention:
e1 and e3 each have their largest-magnitude component positive (so a flat object's normal
e3 points up, a tall one's e1 points up), and e2 = e3 x e1 makes the frame right-handed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
from scipy.ndimage import gaussian_filter1d

from meansend.config.featurize import FeaturizeConfig
from meansend.errors import MeansendError
from meansend.features.bins import HistogramLayout
from meansend.features.exact import exact_counts
from meansend.features.fast import fast_counts

__all__ = ["FEATURES_SCHEMA", "FeatureError", "PcaState", "features_schema", "pca_state",
           "relational_features"]

METHODS = {"fast": fast_counts, "exact": exact_counts}


class FeatureError(MeansendError):
    """A point cloud that features cannot be computed from (empty, non-finite, wrong shape)."""


def features_schema(config: FeaturizeConfig | None = None) -> pa.Schema:
    """The Arrow schema of `features.parquet` for the given bin counts (histograms float32)."""
    layout = HistogramLayout.from_config(config or FeaturizeConfig())
    return pa.schema([
        pa.field("scene_id", pa.int64(), nullable=False),
        pa.field("success", pa.bool_(), nullable=False),
        pa.field("relation", pa.string(), nullable=False),
        pa.field("cog_distance", pa.float64(), nullable=False),
        pa.field("pca", pa.list_(pa.float64(), 18), nullable=False),
        pa.field("hist1d", pa.list_(pa.float32(), 6 * layout.n1), nullable=False),
        pa.field("hist2d", pa.list_(pa.float32(), layout.n2 ** 2), nullable=False),
        pa.field("hist3d", pa.list_(pa.float32(), layout.n3 ** 3), nullable=False),
    ])


FEATURES_SCHEMA = features_schema()
"""One row per scene with both clouds: the default bins' sizes (300, 225, 1000)."""


@dataclass(frozen=True)
class PcaState:
    """Principal frame of one cloud; all in the robot frame, metres."""

    centroid: np.ndarray
    """(3,) float64: the mean of the points."""
    rotation: np.ndarray
    """(3, 3) float64: columns e1, e2, e3, right-handed (det +1)."""
    extents: np.ndarray
    """(3,) float64: full lengths along e1, e2, e3, descending."""
    centre: np.ndarray
    """(3,) float64: centre of the oriented bounding box (differs from the centroid)."""

    def euler_zyx(self) -> np.ndarray:
        """(roll, pitch, yaw) in radians with rotation = Rz(yaw) Ry(pitch) Rx(roll)."""
        r = self.rotation
        return np.array([math.atan2(r[2, 1], r[2, 2]),
                         math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0])),
                         math.atan2(r[1, 0], r[0, 0])])

    def vector(self) -> np.ndarray:
        """(9,) float64: centroid, roll, pitch, yaw, extents."""
        return np.concatenate([self.centroid, self.euler_zyx(), self.extents])


def pca_state(points: np.ndarray) -> PcaState:
    """The PCA state of one (N, 3) cloud (checked: finite, N >= 1), conventions as above."""
    points = as_cloud(points, "points")
    centroid = points.mean(axis=0)
    centred = points - centroid
    _, vectors = np.linalg.eigh(centred.T @ centred)
    axes = vectors[:, ::-1]
    proj = centred @ axes
    lo, hi = proj.min(axis=0), proj.max(axis=0)
    order = np.argsort(-(hi - lo), kind="stable")
    axes, lo, hi = axes[:, order], lo[order], hi[order]
    e1 = _positive_largest(axes[:, 0])
    e3 = _positive_largest(axes[:, 2])
    e2 = np.cross(e3, e1)
    flip = np.array([e1 @ axes[:, 0], e2 @ axes[:, 1], e3 @ axes[:, 2]])  # +-1 per axis
    lo, hi = np.where(flip > 0, lo, -hi), np.where(flip > 0, hi, -lo)
    rotation = np.stack([e1, e2, e3], axis=1)
    return PcaState(centroid, rotation, hi - lo, centroid + rotation @ ((lo + hi) / 2))


def relational_features(a: np.ndarray, b: np.ndarray,
                        config: FeaturizeConfig | None = None) -> dict[str, np.ndarray]:
    """PCA state and relational histograms of the pair (a = object A, b = object B, the toy).

    a: (N, 3), b: (M, 3) float arrays, robot frame, metres. Returns float64 arrays:
    `pca` (18,) (A's state then B's: `pca[0:3]`, `pca[9:12]` are the centroids),
    `hist1d` (6 * n1,), `hist2d` (n2^2,), `hist3d` (n3^3,) = (300,), (225,), (1000,) by
    default, each summing to 1. `config.method` picks the fast method or the reference.
    An empty, non-finite or wrongly shaped cloud is a FeatureError.
    """
    config = config or FeaturizeConfig()
    a = as_cloud(a, "a")
    b = as_cloud(b, "b")
    layout = HistogramLayout.from_config(config)
    counts = METHODS[config.method](a, b, layout)
    sigma = layout.sigma
    return {
        "pca": np.concatenate([pca_state(a).vector(), pca_state(b).vector()]),
        "hist1d": np.concatenate([smooth(counts["hist1d"][k], [k >= 3], sigma)
                                  for k in range(6)]),
        "hist2d": smooth(counts["hist2d"], [False, False], sigma),
        "hist3d": smooth(counts["hist3d"], [False, False, False], sigma),
    }


def smooth(counts: np.ndarray, periodic: Sequence[bool], sigma: float) -> np.ndarray:
    """Normalise, smooth with a Gaussian of `sigma` bins per axis, normalise; flat C order.

    counts: any-dimensional histogram; periodic[k]: whether axis k wraps (an angle).
    """
    hist = counts / counts.sum()
    if sigma > 0:
        for k, wrap in enumerate(periodic):
            hist = gaussian_filter1d(hist, sigma, axis=k, mode="wrap" if wrap else "reflect")
    return (hist / hist.sum()).ravel()


def as_cloud(points: np.ndarray, name: str) -> np.ndarray:
    """`points` as a C-contiguous (N, 3) float64 array, N >= 1, finite; else FeatureError."""
    array = np.asarray(points)
    if array.ndim != 2 or array.shape[1] != 3:
        raise FeatureError(f"{name}: expected an (N, 3) array of points, got shape {array.shape}")
    if len(array) == 0:
        raise FeatureError(f"{name}: empty point cloud")
    if not np.issubdtype(array.dtype, np.number):
        raise FeatureError(f"{name}: expected numbers, got dtype {array.dtype}")
    array = np.ascontiguousarray(array, dtype=np.float64)
    bad = int(np.count_nonzero(~np.isfinite(array)))
    if bad:
        raise FeatureError(f"{name}: {bad} non-finite coordinates (NaN or inf)")
    # + 0.0 turns -0.0 into 0.0, so that b - a never yields a signed zero that atan2 would
    # send to the opposite edge bin
    return array + 0.0


def _positive_largest(axis: np.ndarray) -> np.ndarray:
    return axis if axis[np.argmax(np.abs(axis))] > 0 else -axis
