"""Exact angle histograms of all cross pairs in O((N + M) log N) per bin, by dominance counting.

The angle of d = b - a in a plane lies in the sector [t_k, t_k+1) exactly when
cross(e_k, d) >= 0 and cross(e_k+1, d) < 0, e_k the unit vector at the edge angle t_k.
cross(e, d) = P_e(b) - P_e(a) with the projection P_e(p) = e_u p_v - e_v p_u, so a sector's
count is the number of pairs with P_k(a) <= P_k(b) and P_k+1(a) > P_k+1(b): a sweep over the
points in P_k order with a Fenwick tree over the P_k+1 ranks of a. The first and last sector
follow atan2's convention on the negative u axis (angle +pi, the last bin); (nearly)
coincident pairs are recounted apart. With an even bin count only half of the sectors are
swept: the opposite half follows from half-plane counts (`_opposite_sectors`).
"""

from __future__ import annotations

import numba
import numpy as np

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
    # With an even bin count, edge k + n/2 is edge k turned by pi: its projections are the
    # negated ones. So only edges 0 .. n/2 are projected and sorted, only the first half of
    # the sectors is swept, and each sector k + n/2 follows from sector k and two
    # half-plane counts (`_opposite_sectors`).
    mirrored = n % 2 == 0
    rows = n // 2 + 1 if mirrored else n + 1
    pa = cos[:rows, None] * av[None, :] - sin[:rows, None] * au[None, :]
    pb = cos[:rows, None] * bv[None, :] - sin[:rows, None] * bu[None, :]
    order_a, order_b = np.argsort(pa, axis=1), np.argsort(pb, axis=1)
    swept = _sweep_all(pa, pb, order_a, order_b, n)
    counts = np.concatenate([swept, _opposite_sectors(pa, pb, order_a, order_b, swept)]) \
        if mirrored else swept
    _correct_near_pairs(counts, au, av, bu, bv, pa, pb, axis, mirrored)
    return counts


def _correct_near_pairs(counts: np.ndarray, au: np.ndarray, av: np.ndarray, bu: np.ndarray,
                        bv: np.ndarray, pa: np.ndarray, pb: np.ndarray, axis: Axis,
                        mirrored: bool) -> None:
    """Recount, by atan2, the pairs too close for their projections' signs to be trusted.

    P_e(b) - P_e(a) carries a rounding error of about 1e-16 of the coordinates; for a pair
    much farther apart than that the error can only move it across the edge it lies on, but
    a (nearly) coincident pair could fall in several sectors or none (d = 0 in all those
    whose conditions hold with equality). Such pairs (within `radius` in the plane) are
    found by a binary search on a's sorted u, the sweep's verdicts on them taken back and
    their bins computed from d itself. pa, pb: the projections of a (N,) and b (M,) on the
    edges, all n + 1, or, `mirrored`, edges 0 .. n/2 (the others negate edges 1 .. n/2).
    """
    scale = max(1.0, float(np.abs(np.concatenate([au, av, bu, bv])).max()))
    radius = 1e-9 * scale
    order = np.argsort(au, kind="stable")
    su = au[order]
    lo = np.searchsorted(su, bu - radius, side="left")
    hi = np.searchsorted(su, bu + radius, side="right")
    rows = np.flatnonzero(hi > lo)
    if not len(rows):
        return
    j = np.repeat(rows, hi[rows] - lo[rows])
    i = order[np.concatenate([np.arange(lo[r], hi[r]) for r in rows])]
    near = (bu[j] - au[i]) ** 2 + (bv[j] - av[i]) ** 2 <= radius ** 2
    i, j = i[near], j[near]
    if not len(i):
        return
    p_a, p_b = pa[:, i], pb[:, j]
    if mirrored:
        p_a, p_b = np.concatenate([p_a, -p_a[1:]]), np.concatenate([p_b, -p_b[1:]])
    lower = p_b[:-1] >= p_a[:-1]
    lower[0] = p_b[0] > p_a[0]
    upper = p_b[1:] < p_a[1:]
    upper[-1] = p_b[-1] <= p_a[-1]
    counts -= (lower & upper).sum(axis=1)
    np.add.at(counts, axis.bin(np.arctan2(bv[j] - av[i], bu[j] - au[i])), 1)


@numba.njit(cache=True)
def count_at_least(sa: np.ndarray, sb: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """For each edge e: the number of pairs with sb[j] - sa[i] >= e (sa, sb ascending).
    For finite floats, x - y >= 0 exactly when x >= y."""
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


@numba.njit(cache=True)
def _opposite_sectors(pa, pb, order_a, order_b, first):
    """Sectors h .. 2h - 1 (h = n/2) from sectors 0 .. h - 1 (`first`), edges 0 .. h.

    Write s_r for how pb_r compares with pa_r (<, = or >) for a pair, on edge r. Sector k
    (k < h) holds the pairs with s_k in {>, =} (> for k = 0) and s_k+1 = <; its opposite
    m = k + h, on the negated edges, those with s_k in {<, =} and s_k+1 = > (or =, for the
    last sector). Counting over all pairs,
        c_m = L_k - B_k + c_k - [k >= 1] #(s_k = =, s_k+1 = <) - [k < h - 1] #(s_k <= , s_k+1 = =)
    with L_k = #(pb_k <= pa_k), B_k = #(pb_k+1 < pa_k+1): two half-plane counts, from the
    sorted projections in linear time, and pairs of exactly equal projections, which are
    rare and visited one by one.
    """
    h = pa.shape[0] - 1
    pairs = pa.shape[1] * pb.shape[1]
    zero = np.zeros(1)
    out = np.zeros(h, np.int64)
    for k in range(h):
        sa, sb = pa[k][order_a[k]], pb[k][order_b[k]]
        ta, tb = pa[k + 1][order_a[k + 1]], pb[k + 1][order_b[k + 1]]
        less_equal = count_at_least(sb, sa, zero)[0]  # L_k: pairs with pa_k - pb_k >= 0
        below = pairs - count_at_least(ta, tb, zero)[0]  # B_k: not pb_k+1 - pa_k+1 >= 0
        c = less_equal - below + first[k]
        if k >= 1:
            c -= _equal_pairs(sa, sb, order_a[k], order_b[k], pa[k + 1], pb[k + 1], -1)
        if k < h - 1:
            c -= _equal_pairs(ta, tb, order_a[k + 1], order_b[k + 1], pa[k], pb[k], 0)
        out[k] = c
    return out


@numba.njit(cache=True)
def _equal_pairs(sa, sb, order_a, order_b, qa, qb, want):
    """#pairs with equal sorted values sa == sb and, on the other edge, qb < qa (want -1)
    or qb <= qa (want 0). sa, sb ascending; order_*: their argsorts; qa, qb unsorted."""
    total = 0
    r = 0
    for t in range(sb.size):
        while r < sa.size and sa[r] < sb[t]:
            r += 1
        e = r
        while e < sa.size and sa[e] == sb[t]:
            qj = qb[order_b[t]]
            qi = qa[order_a[e]]
            if qj < qi or (want == 0 and qj == qi):
                total += 1
            e += 1
    return total


@numba.njit(parallel=True, cache=True)
def _sweep_all(pa, pb, order_a, order_b, n):
    """Counts of the sectors between consecutive edges of those given (rows of pa, pb: the
    projections of a and b; order_*: their argsorts), of an axis of `n` sectors."""
    out = np.zeros(pa.shape[0] - 1, np.int64)
    for k in numba.prange(pa.shape[0] - 1):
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
