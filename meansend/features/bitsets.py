"""Exact 3D histogram of all cross pairs with bitsets: 64 pairs per machine word.

For a row b_j, the points of a whose x bin (relative to b_j) is k form a run of a sorted by
x, and likewise for y and z. With a in z order, the set of a with x bin kx is the XOR of two
prefix bitsets (the first s points in x order, as bits at their z-order positions), and the
pairs in bin (kx, ky, kz) are the set bits of X[kx] & Y[ky] inside the z run of kz: a
popcount. Each row costs O(occupied (kx, ky) * N / 64) words instead of O(N) pair lookups.
All comparisons are `b - a >= edge` on the same float64 difference as the reference.
"""

from __future__ import annotations

import numba
import numpy as np

from meansend.features.slabs import ROW_CHUNKS, slab_bounds

MAX_POINTS = 8192
"""Points of a per pass: bounds the prefix bitsets to 2 x 8193 x 128 words (17 MB)."""
_M1 = np.uint64(0x5555555555555555)
_M2 = np.uint64(0x3333333333333333)
_M4 = np.uint64(0x0F0F0F0F0F0F0F0F)
_H01 = np.uint64(0x0101010101010101)


def cube_counts(a: np.ndarray, b: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Counts (n3, n3, n3) int64 over (x, y, z) bins of d = b - a, all pairs.

    a: (N, 3), b: (M, 3) float64, metres; edges: (n3 - 1,) ascending inner edges in metres,
    the same for the three axes.
    """
    n3 = edges.size + 1
    total = np.zeros(n3 ** 3, np.int64)
    bx, by, bz = (np.ascontiguousarray(b[:, k]) for k in range(3))
    for start in range(0, len(a), MAX_POINTS):
        part = a[start:start + MAX_POINTS]
        part = part[np.argsort(part[:, 2], kind="stable")]
        words = (len(part) + 63) // 64
        by_x = np.argsort(part[:, 0], kind="stable")
        by_y = np.argsort(part[:, 1], kind="stable")
        # a row of counts per chunk of b, summed here (see `slabs.disc_counts` for why)
        total += _cube_kernel(part[by_x, 0], part[by_y, 1], np.ascontiguousarray(part[:, 2]),
                              _prefix_bitsets(by_x, words), _prefix_bitsets(by_y, words),
                              bx, by, bz, edges, min(len(b), ROW_CHUNKS)).sum(axis=0)
    return total.reshape(n3, n3, n3)


@numba.njit(cache=True)
def _prefix_bitsets(order, words):
    """(N + 1, words) uint64: row s has the bits of positions order[0 .. s - 1] set."""
    out = np.zeros((order.size + 1, words), np.uint64)
    for s in range(order.size):
        for w in range(words):  # element loops, not array expressions: these compile faster
            out[s + 1, w] = out[s, w]
        t = order[s]
        out[s + 1, t >> 6] |= np.uint64(1) << np.uint64(t & 63)
    return out


@numba.njit(inline="always")
def popcount(x):
    # the SWAR idiom, which LLVM compiles to the popcnt instruction
    x = x - ((x >> np.uint64(1)) & _M1)
    x = (x & _M2) + ((x >> np.uint64(2)) & _M2)
    x = (x + (x >> np.uint64(4))) & _M4
    return np.int64((x * _H01) >> np.uint64(56))


@numba.njit(inline="always")
def _bits_before(t, cum, word):
    """Set bits of the AND-ed bitset at positions < t (cum: popcounts of whole words)."""
    w = t >> 6
    if (t & 63) == 0:
        return cum[w]
    mask = (np.uint64(1) << np.uint64(t & 63)) - np.uint64(1)
    return cum[w] + popcount(word[w] & mask)


@numba.njit(parallel=True, cache=True)
def _cube_kernel(xs, ys, az, prefix_x, prefix_y, bx, by, bz, edges, chunks):
    n3 = edges.size + 1
    words = prefix_x.shape[1]
    out = np.zeros((chunks, n3 ** 3), np.int64)
    m = bx.size
    for c in numba.prange(chunks):
        h = out[c]
        runs_x = np.empty(n3 + 1, np.int64)
        runs_y = np.empty(n3 + 1, np.int64)
        runs_z = np.empty(n3 + 1, np.int64)
        set_x = np.empty((n3, words), np.uint64)
        set_y = np.empty((n3, words), np.uint64)
        word = np.empty(words, np.uint64)
        cum = np.empty(words + 1, np.int64)
        for j in range(c * m // chunks, (c + 1) * m // chunks):
            slab_bounds(bx[j], xs, edges, runs_x)
            slab_bounds(by[j], ys, edges, runs_y)
            slab_bounds(bz[j], az, edges, runs_z)
            for k in range(n3):
                if runs_x[k + 1] < runs_x[k]:
                    for w in range(words):
                        set_x[k, w] = prefix_x[runs_x[k], w] ^ prefix_x[runs_x[k + 1], w]
                if runs_y[k + 1] < runs_y[k]:
                    for w in range(words):
                        set_y[k, w] = prefix_y[runs_y[k], w] ^ prefix_y[runs_y[k + 1], w]
            for kx in range(n3):
                if runs_x[kx + 1] == runs_x[kx]:
                    continue
                for ky in range(n3):
                    if runs_y[ky + 1] == runs_y[ky]:
                        continue
                    cum[0] = 0
                    for w in range(words):
                        word[w] = set_x[kx, w] & set_y[ky, w]
                        cum[w + 1] = cum[w] + popcount(word[w])
                    if cum[words] == 0:
                        continue
                    for kz in range(n3):
                        start, stop = runs_z[kz + 1], runs_z[kz]
                        if start < stop:
                            h[(kx * n3 + ky) * n3 + kz] += (_bits_before(stop, cum, word)
                                                            - _bits_before(start, cum, word))
    return out
