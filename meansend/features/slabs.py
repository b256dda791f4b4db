"""Exact 2D histogram (s(d_xy), s(dz)) of all cross pairs, by runs of a sorted by z.

For a row b_j, the points of a whose dz bin is k form a run of a sorted by z, found by
binary search (`slab_bounds`); within a run the radial bins come from sums of comparisons
of d_xy^2 with the squared edges, which vectorise, so no pair is scattered into a
histogram one by one. O(N M) comparisons, but cheap ones.
"""

from __future__ import annotations

import numba
import numpy as np

ROW_CHUNKS = 64
"""Tasks of the parallel loop over rows of b (split evenly); not a tuning of the result."""


def disc_counts(a: np.ndarray, b: np.ndarray, radial_edges: np.ndarray,
                z_edges: np.ndarray) -> np.ndarray:
    """Counts (n_r, n_z) int64 over (d_xy, dz) bins of d = b - a, all pairs.

    a: (N, 3), b: (M, 3) float64, metres; radial_edges: (n_r - 1,) and z_edges: (n_z - 1,)
    ascending inner edges in metres.
    """
    a = a[np.argsort(a[:, 2], kind="stable")]
    cols = [np.ascontiguousarray(c) for c in (*a.T, *b.T)]
    # the kernel returns a row of counts per chunk of b: summed here, as numba's sum over an
    # axis would add seconds to the kernel's compilation (a fresh checkout compiles it once)
    counts = _disc_kernel(*cols, z_edges, radial_edges ** 2, min(len(b), ROW_CHUNKS)).sum(axis=0)
    return counts.reshape(radial_edges.size + 1, z_edges.size + 1)


@numba.njit(cache=True)
def slab_bounds(v0, values, edges, bounds):
    """bounds[k + 1] = #{i: v0 - values[i] >= edges[k]} (values ascending), bounds[0] = N.

    The points whose bin of d = v0 - value is k are then positions bounds[k + 1] ..
    bounds[k] - 1 of `values`.
    """
    bounds[0] = values.size
    for k in range(edges.size):
        lo, hi = 0, values.size
        while lo < hi:  # v0 - values[i] falls as i grows: first i where it is below the edge
            mid = (lo + hi) // 2
            if v0 - values[mid] >= edges[k]:
                lo = mid + 1
            else:
                hi = mid
        bounds[k + 1] = lo
    bounds[edges.size + 1] = 0


@numba.njit(parallel=True, cache=True)
def _disc_kernel(ax, ay, az, bx, by, bz, z_edges, radial2, chunks):
    """(chunks, n_r * n_z) counts, a row per chunk of b; a (ax, ay, az) sorted by z, radial2
    the squared edges."""
    nz = z_edges.size + 1
    nr = radial2.size + 1
    out = np.zeros((chunks, nr * nz), np.int64)
    m = bx.size
    for c in numba.prange(chunks):
        h = out[c]
        bounds = np.empty(nz + 1, np.int64)
        at_least = np.empty(nr + 1, np.int64)
        d2 = np.empty(ax.size)
        for j in range(c * m // chunks, (c + 1) * m // chunks):
            x0, y0 = bx[j], by[j]
            slab_bounds(bz[j], az, z_edges, bounds)
            for kz in range(nz):
                start, stop = bounds[kz + 1], bounds[kz]
                if start == stop:
                    continue
                low, high = np.inf, 0.0
                for i in range(start, stop):
                    d2[i] = (x0 - ax[i]) ** 2 + (y0 - ay[i]) ** 2
                    low = min(low, d2[i])
                    high = max(high, d2[i])
                at_least[0] = stop - start
                # only the edges inside the run's range of d_xy^2 need a pass over it, and
                # four of them share one pass (one load of d2 for four comparisons)
                first, last = nr - 1, 0
                for k in range(nr - 1):
                    if radial2[k] <= low:
                        at_least[k + 1] = stop - start
                    elif radial2[k] > high:
                        at_least[k + 1] = 0
                    else:
                        first = min(first, k)
                        last = k + 1
                for k in range(first, last, 4):
                    r0 = radial2[k]
                    r1 = radial2[k + 1] if k + 1 < last else np.inf
                    r2 = radial2[k + 2] if k + 2 < last else np.inf
                    r3 = radial2[k + 3] if k + 3 < last else np.inf
                    c0 = c1 = c2 = c3 = 0
                    for i in range(start, stop):
                        v = d2[i]
                        c0 += v >= r0
                        c1 += v >= r1
                        c2 += v >= r2
                        c3 += v >= r3
                    at_least[k + 1] = c0
                    if k + 1 < last:
                        at_least[k + 2] = c1
                    if k + 2 < last:
                        at_least[k + 3] = c2
                    if k + 3 < last:
                        at_least[k + 4] = c3
                at_least[nr] = 0
                for k in range(nr):
                    h[k * nz + kz] += at_least[k] - at_least[k + 1]
    return out
