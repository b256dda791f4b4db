"""The bin layouts of the relational histograms (DESIGN section 5), shared by both methods.

Every histogram axis is uniform over a range of a transformed value: the signed log distance
s(d) = sign(d) ln(1 + |d| / d0) (saturating at smax = s(dmax)) or an angle in [-pi, pi].
A value v falls in bin floor((v - lo) * n / (hi - lo)), clipped to [0, n - 1]: a value on an
edge belongs to the bin above it, out-of-range values go to the edge bins. Because s is
monotone, the same bins are half-open intervals of the distance d itself, between the
`edges` below; the fast method bins distances against those, the exact method applies the
formula to s(d). Both give the same bin to every pair but those within a rounding error
(about 1e-16 relative) of an edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meansend.config.featurize import FeaturizeConfig

ANGLE_PLANES = (("y", "x"), ("z", "x"), ("z", "y"))
"""The 1D angle histograms: atan2(dy, dx) in XY, atan2(dz, dx) in XZ, atan2(dz, dy) in YZ."""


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
        """Bin indices (int64, same shape as `v`) by the defining formula."""
        k = np.floor((v - self.lo) * self.scale)
        return np.clip(k, 0, self.n - 1).astype(np.int64)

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


@dataclass(frozen=True)
class EdgeTable:
    """A lookup table that bins a distance d against ascending `edges` in O(1), exactly.

    Cell c = floor((d - lo) * inv_width) (clipped) holds at most one edge: `edge[c]` (or +inf)
    and `below[c]`, the number of edges in cells before c; the bin of d is
    below[c] + (d >= edge[c]), the number of edges <= d. Exact because the cell of a value is
    computed by the same monotone float expression for edges and distances.
    """

    lo: float
    inv_width: float
    below: np.ndarray
    edge: np.ndarray

    @classmethod
    def build(cls, edges: np.ndarray, lo: float, hi: float) -> EdgeTable:
        """Table over [lo, hi] (metres) for `edges` inside it, (k,) float64 ascending."""
        gaps = np.diff(np.concatenate([[lo], edges, [hi]]))
        cells = int(math.ceil((hi - lo) / (0.5 * gaps.min())))
        while True:
            inv_width = cells / (hi - lo)
            cell = np.clip(np.floor((edges - lo) * inv_width).astype(np.int64), 0, cells - 1)
            if np.all(np.diff(cell) > 0):
                break
            cells *= 2
        below = np.searchsorted(cell, np.arange(cells), side="left").astype(np.int64)
        edge = np.full(cells, np.inf)
        edge[cell] = edges
        return cls(lo, inv_width, below, edge)

    def bin(self, d: np.ndarray) -> np.ndarray:
        """Bin indices (int64) of distances `d` (metres), as the kernel computes them."""
        c = np.clip(np.floor((d - self.lo) * self.inv_width), 0, self.below.size - 1)
        c = c.astype(np.int64)
        return self.below[c] + (d >= self.edge[c])
