"""The bin layouts of the relational histograms (docs/SPEC.md section 7), shared by both methods.

Every histogram axis is uniform over a range of a transformed value: the signed log distance
s(d) = sign(d) ln(1 + |d| / d0) (saturating at smax = s(dmax)) or an angle in [-pi, pi].
The inner edges are lo + k (hi - lo) / n, k = 1 .. n - 1; a value falls in the bin whose
interval holds it, a value on an edge in the bin above it, out-of-range values in the edge
bins. Because s is monotone, the same bins are half-open intervals of the distance d itself,
between the `edges_metres`: the fast method compares distances with those, the exact method
bins s(d). Both give every pair the same bin, but for a pair within a rounding error (about
1e-16 relative) of an edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meansend.config.featurize import FeaturizeConfig

ANGLE_PLANES = (("y", "x"), ("z", "x"), ("z", "y"))
"""The 1D angle histograms: atan2(dy, dx) in XY, atan2(dz, dx) in XZ, atan2(dz, dy) in YZ."""
AXIS = {"x": 0, "y": 1, "z": 2}  # column of each coordinate in an (N, 3) cloud


@dataclass(frozen=True)
class Axis:
    """`n` uniform bins over [lo, hi] of a transformed value (s, dimensionless, or radians)."""

    lo: float
    hi: float
    n: int

    @property
    def scale(self) -> float:
        """Bins per unit of the transformed value."""
        return self.n / (self.hi - self.lo)

    def bin(self, v: np.ndarray) -> np.ndarray:
        """Bin indices (int64, same shape as `v`): the number of inner edges <= v.

        floor((v - lo) * scale) is off by one at most, next to an edge (or for a value too
        small to change v - lo: s(-1e-18 m) belongs below the edge at 0); comparing with
        the two edges around it settles the bin exactly.
        """
        edges = np.concatenate([[-np.inf], self.inner_edges(), [np.inf]])
        k = np.clip(np.floor((v - self.lo) * self.scale), 0, self.n - 1).astype(np.int64)
        return k - (v < edges[k]) + (v >= edges[k + 1])

    def inner_edges(self) -> np.ndarray:
        """The n - 1 inner edges in the transformed value, (n-1,) float64, ascending."""
        edges = np.arange(1, self.n) / self.scale + self.lo
        # an edge meant to be at 0 (even bin count on a symmetric range) must be exactly 0,
        # so that d = 0 lands where the formula puts it: the bin above
        edges[np.abs(edges) < 1e-12 * max(abs(self.lo), abs(self.hi))] = 0.0
        return edges


@dataclass(frozen=True)
class HistogramLayout:
    """All axes of the four histogram families, built from the `featurize` params."""

    d0: float
    dmax: float
    n1: int
    n2: int
    n3: int
    sigma: float

    @classmethod
    def from_config(cls, config: FeaturizeConfig) -> HistogramLayout:
        return cls(config.d0, config.dmax, config.bins_1d, config.bins_2d, config.bins_3d,
                   config.smooth_sigma)

    @property
    def smax(self) -> float:
        """s(dmax) = ln(1 + dmax / d0); ln(201) with the defaults."""
        return math.log1p(self.dmax / self.d0)

    @property
    def signed_1d(self) -> Axis:
        return Axis(-self.smax, self.smax, self.n1)

    @property
    def angle_1d(self) -> Axis:
        return Axis(-math.pi, math.pi, self.n1)

    @property
    def radial_2d(self) -> Axis:
        """s(d_xy), first axis of the 2D histogram."""
        return Axis(0.0, self.smax, self.n2)

    @property
    def signed_2d(self) -> Axis:
        """s(dz), second axis of the 2D histogram."""
        return Axis(-self.smax, self.smax, self.n2)

    @property
    def signed_3d(self) -> Axis:
        return Axis(-self.smax, self.smax, self.n3)

    def signed_log(self, d: np.ndarray) -> np.ndarray:
        """s(d) = sign(d) ln(1 + |d| / d0) of distances `d` in metres (any shape)."""
        return np.sign(d) * np.log1p(np.abs(d) / self.d0)

    def edges_metres(self, axis: Axis) -> np.ndarray:
        """The inner edges of an s axis as distances, (n-1,) float64, metres, ascending."""
        s = axis.inner_edges()
        return np.sign(s) * self.d0 * np.expm1(np.abs(s))
