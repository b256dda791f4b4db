"""The fast method: the same all-pairs histogram counts as `meansend.features.exact`, by other means.

Every family is exact (each pair lands in the bin the definition gives it), only counted
without visiting pairs one by one where it can be helped:

- s(dx), s(dy), s(dz): a bin of s(dx) is an interval of dx, so the pairs with b_j - a_i >= e
  for each edge e are counted with two pointers over the sorted coordinates of a and b:
  O((N + M) log(N + M)).
- the three angles: dominance counting per sector (`meansend.features.wedges`), O((N + M) log N) each.
- 2D: runs of a sorted by z and vectorised comparisons (`meansend.features.slabs`).
- 3D: bitsets, 64 pairs per word (`meansend.features.bitsets`).

Counts are integers summed over fixed chunks, so the result does not depend on the number
of threads (numba, parallel over rows of b). The first call in a process compiles or loads
the cached machine code.
"""

from __future__ import annotations

import numpy as np

from meansend.features.bins import ANGLE_PLANES, AXIS, HistogramLayout
from meansend.features.bitsets import cube_counts
from meansend.features.slabs import disc_counts
from meansend.features.wedges import count_at_least, sector_counts


def fast_counts(a: np.ndarray, b: np.ndarray, layout: HistogramLayout) -> dict[str, np.ndarray]:
    """Pair counts like `meansend.features.exact.exact_counts`: same keys, shapes and values.

    a: (N, 3), b: (M, 3) float64, metres, robot frame, finite, no negative zeros (the
    caller's checks ensure it).
    """
    hist1d = np.zeros((6, layout.n1), np.int64)
    edges = layout.edges_metres(layout.signed_1d)
    for k in range(3):
        at_least = count_at_least(np.sort(a[:, k]), np.sort(b[:, k]), edges)
        bounds = np.concatenate([[len(a) * len(b)], at_least, [0]])
        hist1d[k] = bounds[:-1] - bounds[1:]
    for k, (u, v) in enumerate(ANGLE_PLANES):
        hist1d[3 + k] = sector_counts(a[:, AXIS[v]], a[:, AXIS[u]], b[:, AXIS[v]],
                                      b[:, AXIS[u]], layout.angle_1d)
    hist2d = disc_counts(a, b, layout.edges_metres(layout.radial_2d),
                         layout.edges_metres(layout.signed_2d))
    hist3d = cube_counts(a, b, layout.edges_metres(layout.signed_3d))
    return {"hist1d": hist1d, "hist2d": hist2d, "hist3d": hist3d}
