"""Exact angle histograms of all cross pairs in O((N + M) log N) per bin, by dominance counting.

The angle of d = b - a in a plane lies in the sector [t_k, t_k+1) exactly when
cross(e_k, d) >= 0 and cross(e_k+1, d) < 0, e_k the unit vector at the edge angle t_k.
cross(e, d) = P_e(b) - P_e(a) with the projection P_e(p) = e_u p_v - e_v p_u, so a sector's
count is the number of pairs with P_k(a) <= P_k(b) and P_k+1(a) > P_k+1(b): a sweep over the
points in P_k order with a Fenwick tree over the P_k+1 ranks of a. The first and last sector
follow atan2's convention on the negative u axis (angle +pi, the last bin), and coincident
pairs (d = 0, atan2 = 0) are counted apart.
"""

from __future__ import annotations

import numba
import numpy as np

from meansend.features_bins import Axis


def sector_counts(au: np.ndarray, av: np.ndarray, bu: np.ndarray, bv: np.ndarray,
                  axis: Axis) -> np.ndarray:
    """Counts (n,) int64 of atan2(b_v - a_v, b_u - a_u) over all pairs, binned by `axis`.

    au, av: (N,) and bu, bv: (M,) float64 coordinates (metres) of a and b in the plane;
    `axis` spans [-pi, pi].
    """
    n = axis.n
    theta = axis.lo + np.arange(n + 1) / axis.scale
    cos, sin = np.cos(theta), np.sin(theta)
    # the edges at -pi, 0 and pi must project exactly onto -v, v and -v
    cos[np.abs(cos) < 1e-12] = 0.0
    sin[np.abs(sin) < 1e-12] = 0.0
    pa = cos[:, None] * av[None, :] - sin[:, None] * au[None, :]
    pb = cos[:, None] * bv[None, :] - sin[:, None] * bu[None, :]
    order_a = np.argsort(pa, axis=1)
    order_b = np.argsort(pb, axis=1)
    sorted_a = np.take_along_axis(pa, order_a, axis=1)
    rank_a = np.empty_like(order_a)
    np.put_along_axis(rank_a, order_a, np.arange(len(au))[None, :], axis=1)
    counts = _sweep_all(pa, pb, order_a, order_b, rank_a, sorted_a)
    zero = _coincident_pairs(np.stack([au, av], 1), np.stack([bu, bv], 1))
    counts[n - 1] -= zero
    counts[int(axis.bin(np.zeros(1))[0])] += zero
    return counts


def _coincident_pairs(a: np.ndarray, b: np.ndarray) -> int:
    """The number of pairs with a_i == b_j (rows of (N, 2) and (M, 2) float64)."""
    _, inverse = np.unique(np.concatenate([a, b]), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    size = int(inverse.max()) + 1
    in_a = np.bincount(inverse[:len(a)], minlength=size)
    in_b = np.bincount(inverse[len(a):], minlength=size)
    return int(in_a @ in_b)


@numba.njit(parallel=True, cache=True)
def _sweep_all(pa, pb, order_a, order_b, rank_a, sorted_a):
    n = pa.shape[0] - 1
    out = np.zeros(n, np.int64)
    for k in numba.prange(n):
        # sector 0 starts at -pi exclusive, the last ends at +pi inclusive (atan2's +pi)
        out[k] = _wedge(pa[k], pb[k], order_a[k], order_b[k], rank_a[k + 1], sorted_a[k + 1],
                        pb[k + 1], k == 0, k == n - 1)
    return out


@numba.njit(cache=True)
def _wedge(pa, pb, order_a, order_b, rank_q, sorted_q, qb, lower_strict, upper_closed):
    """#pairs with pb >= pa (> if lower_strict) and qb < qa (<= if upper_closed)."""
    n = pa.size
    tree = np.zeros(n + 1, np.int64)
    inserted = 0
    total = 0
    ia = 0
    for jb in range(pb.size):
        j = order_b[jb]
        p = pb[j]
        while ia < n:
            value = pa[order_a[ia]]
            if value > p or (lower_strict and value == p):
                break
            r = rank_q[order_a[ia]] + 1
            while r <= n:
                tree[r] += 1
                r += r & -r
            inserted += 1
            ia += 1
        # a's already inserted with qa <= qb (< qb if upper_closed) do not count
        if upper_closed:
            r = np.searchsorted(sorted_q, qb[j], side="left")
        else:
            r = np.searchsorted(sorted_q, qb[j], side="right")
        below = 0
        while r > 0:
            below += tree[r]
            r -= r & -r
        total += inserted - below
    return total
