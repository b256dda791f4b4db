"""Feature tables with a known answer, for tests and benchmarks of the learner.

Scenes are drawn relation first; the outcome then depends on the relation by a per-action
table of success probabilities, and the two centroids, PCA values and histograms follow
from a drawn offset of the toy from the other object, as in a real scene. The histograms
are smooth bumps at the binned offset (not all-pairs histograms of point clouds), enough
that the relation is easy to read from them and harder from the 18 PCA values.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from meansend.features import FEATURES_SCHEMA
from meansend.learning.seeds import learning_rng
from meansend.learning.spaces import RELATIONS

RELATION_WEIGHTS = (0.2, 0.25, 0.2, 0.35)  # inside, ontop, behind, beside
# P(success | relation), in RELATIONS order; `take` is mostly motor noise, as in the paper.
SUCCESS_GIVEN_RELATION = {
    "pull": (0.9, 0.9, 0.05, 0.05), "push": (0.85, 0.85, 0.05, 0.05),
    "lift": (0.9, 0.3, 0.02, 0.02), "pour": (0.85, 0.4, 0.02, 0.02),
    "take": (0.3, 0.4, 0.4, 0.4), "put": (0.6, 0.6, 0.6, 0.6),
    "unobstruct": (0.1, 0.1, 0.8, 0.1), "rake-pull": (0.05, 0.05, 0.8, 0.3),
    "rake-push": (0.05, 0.05, 0.3, 0.5),
}
D0, DMAX = 0.01, 2.0
SMAX = float(np.log1p(DMAX / D0))


def _scaled(d: np.ndarray) -> np.ndarray:
    """The features' log scaling s(d) = sign(d) ln(1 + |d|/d0), clipped to the histogram range."""
    return np.sign(d) * np.log1p(np.minimum(np.abs(d), DMAX) / D0)


def _bump(centres: list[float], lows: list[float], highs: list[float], bins: int,
          sigma: float) -> np.ndarray:
    """A Gaussian bump at `centres` on a grid of `bins` per axis, flattened in C order, sum 1."""
    axes = []
    for c, lo, hi in zip(centres, lows, highs, strict=True):
        position = (c - lo) / (hi - lo) * bins - 0.5
        axes.append(np.exp(-0.5 * ((np.arange(bins) - position) / sigma) ** 2))
    grid = axes[0]
    for axis in axes[1:]:
        grid = np.multiply.outer(grid, axis)
    grid = grid.ravel() + 1e-12
    return grid / grid.sum()


def _offset(relation: str, rng: np.random.Generator) -> np.ndarray:
    """(3,) float64, metres, robot frame: the toy's centroid minus the other object's."""
    if relation == "inside":
        return np.array([rng.normal(0, 0.02), rng.normal(0, 0.02), rng.uniform(0.0, 0.02)])
    if relation == "ontop":
        return np.array([rng.normal(0, 0.03), rng.normal(0, 0.03), rng.uniform(0.04, 0.08)])
    if relation == "behind":
        return np.array([rng.uniform(0.1, 0.4), rng.normal(0, 0.05), rng.normal(0, 0.005)])
    angle = rng.uniform(0.6, 2 * np.pi - 0.6)  # anywhere but behind
    radius = rng.uniform(0.1, 0.6)
    return np.array([radius * np.cos(angle), radius * np.sin(angle), rng.normal(0, 0.005)])


def synthetic_features(action: str, n: int, seed: int = 0) -> pa.Table:
    """A features table of `n` scenes of `action` in featurize's FEATURES_SCHEMA."""
    probabilities = SUCCESS_GIVEN_RELATION[action]
    rows: dict[str, list] = {name: [] for name in FEATURES_SCHEMA.names}
    for scene in range(n):
        rng = learning_rng(seed, action, "synthetic", scene)
        k = int(rng.choice(len(RELATIONS), p=RELATION_WEIGHTS))
        d = _offset(RELATIONS[k], rng)
        other = np.array([rng.uniform(0.3, 1.0), rng.uniform(-0.5, 0.5), 0.03])
        toy = other + d
        pca = np.concatenate([other, rng.uniform(-np.pi, np.pi, 3),
                              np.sort(rng.uniform(0.05, 0.3, 3))[::-1],
                              toy, rng.uniform(-np.pi, np.pi, 3),
                              np.sort(rng.uniform(0.03, 0.08, 3))[::-1]])
        s = _scaled(d)
        sxy = _scaled(np.array([np.hypot(d[0], d[1])]))[0]
        angles = [np.arctan2(d[1], d[0]), np.arctan2(d[2], d[0]), np.arctan2(d[2], d[1])]
        hist1d = np.concatenate(
            [_bump([v], [-SMAX], [SMAX], 50, 3.0) for v in s]
            + [_bump([a], [-np.pi], [np.pi], 50, 3.0) for a in angles])
        rows["scene_id"].append(scene)
        rows["success"].append(bool(rng.random() < probabilities[k]))
        rows["relation"].append(RELATIONS[k])
        rows["cog_distance"].append(float(np.linalg.norm(d) + abs(rng.normal(0, 0.005))))
        rows["pca"].append(pca + rng.normal(0, 0.005, 18))
        rows["hist1d"].append(hist1d / hist1d.sum())
        rows["hist2d"].append(_bump([sxy, s[2]], [0, -SMAX], [SMAX, SMAX], 15, 1.0))
        rows["hist3d"].append(_bump(list(s), [-SMAX] * 3, [SMAX] * 3, 10, 0.8))
    return table_from_rows(rows)


def table_from_rows(rows: dict[str, list]) -> pa.Table:
    """A FEATURES_SCHEMA table from per-column lists (vectors as (D,) float64 arrays)."""
    arrays = []
    for field in FEATURES_SCHEMA:
        values = rows[field.name]
        if pa.types.is_fixed_size_list(field.type):
            size = field.type.list_size
            flat = np.asarray(values, dtype=np.float64).reshape(len(values) * size)
            arrays.append(pa.FixedSizeListArray.from_arrays(pa.array(flat), size)
                          .cast(field.type))
        else:
            arrays.append(pa.array(values, type=field.type))
    return pa.Table.from_arrays(arrays, schema=FEATURES_SCHEMA)
