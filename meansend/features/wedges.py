"""Exact angle histograms of all cross pairs in O((N + M) log N) per bin, by dominance counting.

The angle of d = b - a in a plane lies in the sector [t_k, t_k+1) exactly when
cross(e_k, d) >= 0 and cross(e_k+1, d) < 0, e_k the unit vector at the edge angle t_k.
cross(e, d) = P_e(b) - P_e(a) with the projection P_e(p) = e_u p_v - e_v p_u, so a sector's
count is the number of pairs with P_k(a) <= P_k(b) and P_k+1(a) > P_k+1(b): a sweep over the
points in P_k order with a Fenwick tree over the P_k+1 ranks of a. The first and last sector
follow atan2's convention on the negative u axis (angle +pi, the last bin); (nearly)
coincident pairs are recounted apart.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.spatial import cKDTree

from meansend.features.bins import Axis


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
    # with an even bin count, edge k + n/2 is edge k turned by pi: its projections are the
    # negated ones, sorted in reverse, so half of the sorting is saved
    rows = n // 2 + 1 if n % 2 == 0 else n + 1
    if n % 2 == 0:
        cos[rows:], sin[rows:] = -cos[1:rows], -sin[1:rows]
    pa = cos[:, None] * av[None, :] - sin[:, None] * au[None, :]
    pb = cos[:, None] * bv[None, :] - sin[:, None] * bu[None, :]
    counts = _sweep_all(pa, pb, _sorted_rows(pa, rows), _sorted_rows(pb, rows))
    _correct_near_pairs(counts, au, av, bu, bv, pa, pb, axis)
    return counts


def _sorted_rows(p: np.ndarray, rows: int) -> np.ndarray:
    """The argsort of each row of p; rows past `rows` negate earlier ones (reversed order)."""
    order = np.empty(p.shape, np.int64)
    order[:rows] = np.argsort(p[:rows], axis=1)
    order[rows:] = order[1:p.shape[0] - rows + 1][:, ::-1]
    return order


def _correct_near_pairs(counts: np.ndarray, au: np.ndarray, av: np.ndarray, bu: np.ndarray,
                        bv: np.ndarray, pa: np.ndarray, pb: np.ndarray, axis: Axis) -> None:
    """Recount, by atan2, the pairs too close for their projections' signs to be trusted.

    P_e(b) - P_e(a) carries a rounding error of about 1e-16 of the coordinates; for a pair
    much farther apart than that the error can only move it across the edge it lies on, but
    a (nearly) coincident pair could fall in several sectors or none (d = 0 in all those
    whose conditions hold with equality). Such pairs are found with a k-d tree, the sweep's
    verdicts on them taken back and their bins computed from d itself.
    """
    scale = max(1.0, float(np.abs(np.concatenate([au, av, bu, bv])).max()))
    tree = cKDTree(np.stack([au, av], 1))
    queries = np.stack([bu, bv], 1)
    radius = 1e-9 * scale
    rows = np.flatnonzero(tree.query_ball_point(queries, r=radius, return_length=True))
    if not len(rows):
        return
    near = tree.query_ball_point(queries[rows], r=radius)
    j = np.repeat(rows, [len(n) for n in near])
    i = np.concatenate([np.asarray(n, dtype=np.int64) for n in near])
    p_a, p_b = pa[:, i], pb[:, j]
    lower = p_b[:-1] >= p_a[:-1]
    lower[0] = p_b[0] > p_a[0]
    upper = p_b[1:] < p_a[1:]
    upper[-1] = p_b[-1] <= p_a[-1]
    counts -= (lower & upper).sum(axis=1)
    np.add.at(counts, axis.bin(np.arctan2(bv[j] - av[i], bu[j] - au[i])), 1)


@numba.njit(parallel=True, cache=True)
def _sweep_all(pa, pb, order_a, order_b):
    """Sector counts from each edge's projections (rows) of a and b and their argsorts."""
    n = pa.shape[0] - 1
    out = np.zeros(n, np.int64)
    for k in numba.prange(n):
        # sector 0 starts at -pi exclusive, the last ends at +pi inclusive (atan2's +pi)
        out[k] = _wedge(pa[k][order_a[k]], pb[k][order_b[k]], order_a[k], order_b[k],
                        pa[k + 1][order_a[k + 1]], pb[k + 1][order_b[k + 1]], order_a[k + 1],
                        order_b[k + 1], k == 0, k == n - 1)
    return out


@numba.njit(cache=True)
def _wedge(pa, pb, pa_order, pb_order, qa, qb, qa_order, qb_order, lower_strict, upper_closed):
    """#pairs with pb >= pa (> if lower_strict) and qb < qa (<= if upper_closed).

    pa, pb, qa, qb: the two projections of a and b, each sorted ascending; *_order: the
    argsorts that sorted them.
    """
    n = pa.size
    m = pb.size
    # q rank of every a, and for every b the number of a with qa <= qb (< qb if upper_closed)
    q_rank = np.empty(n, np.int64)
    for r in range(n):
        q_rank[qa_order[r]] = r
    q_below = np.empty(m, np.int64)
    r = 0
    for t in range(m):
        while r < n and (qa[r] < qb[t] or (not upper_closed and qa[r] == qb[t])):
            r += 1
        q_below[qb_order[t]] = r
    tree = np.zeros(n + 1, np.int64)
    total = 0
    ia = 0
    for jb in range(m):
        p = pb[jb]
        while ia < n and (pa[ia] < p or (not lower_strict and pa[ia] == p)):
            r = q_rank[pa_order[ia]] + 1
            while r <= n:
                tree[r] += 1
                r += r & -r
            ia += 1
        # of the ia a's inserted, those with qa <= qb (< qb if upper_closed) do not count
        r = q_below[pb_order[jb]]
        below = 0
        while r > 0:
            below += tree[r]
            r -= r & -r
        total += ia - below
    return total
