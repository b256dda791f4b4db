"""The fast method: the same all-pairs histogram counts as `features_exact`, by other means.

- s(dx), s(dy), s(dz): a bin of s(dx) is an interval of dx, so the pairs with b_j - a_i >= e
  for each edge e are counted with two pointers over the sorted coordinates of a and b:
  O((N + M) log(N + M)), exact.
- the three angles: dominance counting per sector (`meansend.features_wedges`), exact.
- 2D and 3D: a compiled loop over all pairs (numba, parallel over rows of b) that bins
  distances with `EdgeTable` lookups: no logarithm, exact, O(N M) but a few ns a pair.

Counts are integers summed over fixed chunks, so the result does not depend on the number
of threads. The first call in a process compiles or loads the cached machine code.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from meansend.features_bins import ANGLE_PLANES, EdgeTable, HistogramLayout
from meansend.features_wedges import sector_counts

AXIS = {"x": 0, "y": 1, "z": 2}
ROW_CHUNKS = 64
"""Tasks of the parallel pair loop (rows of b split evenly); not a tuning of the result."""


def fast_counts(a: np.ndarray, b: np.ndarray, layout: HistogramLayout) -> dict[str, np.ndarray]:
    """Pair counts like `meansend.features_exact.exact_counts`: same keys, shapes and values.

    a: (N, 3), b: (M, 3) float64, metres, robot frame, finite, no negative zeros (the
    caller's checks ensure it).
    """
    n1, n2, n3 = layout.n1, layout.n2, layout.n3
    hist1d = np.zeros((6, n1), np.int64)
    edges = layout.edges_metres(layout.signed_1d)
    for k in range(3):
        at_least = _count_at_least(np.sort(a[:, k]), np.sort(b[:, k]), edges)
        bounds = np.concatenate([[len(a) * len(b)], at_least, [0]])
        hist1d[k] = bounds[:-1] - bounds[1:]
    for k, (u, v) in enumerate(ANGLE_PLANES):
        hist1d[3 + k] = sector_counts(a[:, AXIS[v]], a[:, AXIS[u]], b[:, AXIS[v]],
                                      b[:, AXIS[u]], layout.angle_1d)
    t3 = EdgeTable.build(layout.edges_metres(layout.signed_3d), -layout.dmax, layout.dmax)
    tr = EdgeTable.build(layout.edges_metres(layout.radial_2d), 0.0, layout.dmax)
    tz = EdgeTable.build(layout.edges_metres(layout.signed_2d), -layout.dmax, layout.dmax)
    cols = [np.ascontiguousarray(c) for c in (*a.T, *b.T)]
    hist2d, hist3d = _pair_counts(*cols, n2, n3, *_args(t3), *_args(tr), *_args(tz),
                                  min(len(b), ROW_CHUNKS))
    return {"hist1d": hist1d, "hist2d": hist2d.reshape(n2, n2),
            "hist3d": hist3d.reshape(n3, n3, n3)}


def _args(table: EdgeTable) -> tuple:
    return (table.lo, table.inv_width, table.below, table.edge)


@numba.njit(cache=True)
def _count_at_least(sa: np.ndarray, sb: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """For each edge e: the number of pairs with sb[j] - sa[i] >= e (sa, sb ascending)."""
    out = np.zeros(edges.size, np.int64)
    for k in range(edges.size):
        e = edges[k]
        p = 0
        total = 0
        for j in range(sb.size):
            # sb[j] - sa[p] falls as p grows and rises with j: p only moves forward
            while p < sa.size and sb[j] - sa[p] >= e:
                p += 1
            total += p
        out[k] = total
    return out


@numba.njit(inline="always")
def _bin(d, lo, inv_width, below, edge):
    # unsigned cell index: numba then skips the negative-index wrap-around
    c = numba.uint64(min(max((d - lo) * inv_width, 0.0), below.size - 1.0))
    return below[c] + (1 if d >= edge[c] else 0)


@numba.njit(parallel=True, cache=True)
def _pair_counts(ax, ay, az, bx, by, bz, n2, n3, lo3, inv3, below3, edge3,
                 lor, invr, belowr, edger, loz, invz, belowz, edgez, chunks):
    """2D counts (n2 * n2,) over (s(d_xy), s(dz)) and 3D counts (n3^3,), int64, all pairs."""
    out2 = np.zeros((chunks, n2 * n2), np.int64)
    out3 = np.zeros((chunks, n3 ** 3), np.int64)
    m = bx.size
    for c in numba.prange(chunks):
        h2 = out2[c]
        h3 = out3[c]
        for j in range(c * m // chunks, (c + 1) * m // chunks):
            x0, y0, z0 = bx[j], by[j], bz[j]
            for i in range(ax.size):
                dx = x0 - ax[i]
                dy = y0 - ay[i]
                dz = z0 - az[i]
                kz = _bin(dz, lo3, inv3, below3, edge3)
                h3[(_bin(dx, lo3, inv3, below3, edge3) * n3
                    + _bin(dy, lo3, inv3, below3, edge3)) * n3 + kz] += 1
                h2[_bin(math.sqrt(dx * dx + dy * dy), lor, invr, belowr, edger) * n2
                   + _bin(dz, loz, invz, belowz, edgez)] += 1
    return out2.sum(axis=0), out3.sum(axis=0)
