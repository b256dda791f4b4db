"""The reference: relational histogram counts over all cross pairs, by the definitions, in numpy.

Every pair's difference d = b - a is formed, transformed (signed log, atan2, hypot) and
binned by the formula of `meansend.features.bins.Axis.bin`; pairs are processed in chunks of
rows of `b` so that memory stays bounded whatever the cloud sizes. This is the yardstick the
fast method (`meansend.features.fast`) is tested and benchmarked against; it is O(N M).
"""

from __future__ import annotations

import numpy as np

from meansend.features.bins import ANGLE_PLANES, AXIS, HistogramLayout


def exact_counts(a: np.ndarray, b: np.ndarray, layout: HistogramLayout, *,
                 max_pairs: int = 1_000_000) -> dict[str, np.ndarray]:
    """Pair counts of the four histogram families over all (a_i, b_j), d = b_j - a_i.

    a: (N, 3) float64, b: (M, 3) float64, metres, robot frame (checked by the caller).
    Returns int64 counts: `hist1d` (6, n1) (s(dx), s(dy), s(dz), then the angles of
    ANGLE_PLANES), `hist2d` (n2, n2) over (s(d_xy), s(dz)), `hist3d` (n3, n3, n3) over
    (s(dx), s(dy), s(dz)); each sums to N * M. At most `max_pairs` pairs are held at once.
    """
    n1, n2, n3 = layout.n1, layout.n2, layout.n3
    hist1d = np.zeros((6, n1), np.int64)
    hist2d = np.zeros(n2 * n2, np.int64)
    hist3d = np.zeros(n3 ** 3, np.int64)
    rows = max(1, max_pairs // len(a))
    for start in range(0, len(b), rows):
        d = (b[start:start + rows, None, :] - a[None, :, :]).reshape(-1, 3)
        s = layout.signed_log(d)
        for k in range(3):
            hist1d[k] += np.bincount(layout.signed_1d.bin(s[:, k]), minlength=n1)
        for k, (u, v) in enumerate(ANGLE_PLANES):
            angle = np.arctan2(d[:, AXIS[u]], d[:, AXIS[v]])
            hist1d[3 + k] += np.bincount(layout.angle_1d.bin(angle), minlength=n1)
        s_xy = np.log1p(np.hypot(d[:, 0], d[:, 1]) / layout.d0)
        flat2 = layout.radial_2d.bin(s_xy) * n2 + layout.signed_2d.bin(s[:, 2])
        hist2d += np.bincount(flat2, minlength=n2 * n2)
        b3 = [layout.signed_3d.bin(s[:, k]) for k in range(3)]
        hist3d += np.bincount((b3[0] * n3 + b3[1]) * n3 + b3[2], minlength=n3 ** 3)
    return {"hist1d": hist1d, "hist2d": hist2d.reshape(n2, n2),
            "hist3d": hist3d.reshape(n3, n3, n3)}
