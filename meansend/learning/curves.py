"""Learning curves per state space, and the final models (docs/SPEC.md section 8).

A curve fits the configured classifier on stratified subsets of the balanced training pool,
at sizes log-spaced from `min_size` up to `max_size` as the pool allows, `repeats` subsets
per size, and scores each fit on the whole test split. At a given size and repeat every
state space trains on the same scenes with the same `random_state`, so the spaces are
compared on paired data. Fits are independent tasks, spread over worker processes.
"""

from __future__ import annotations

import functools
import io
import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from meansend.learning.estimators import build_estimator
from meansend.learning.metrics import SCORES, score
from meansend.learning.seeds import learning_rng
from meansend.parallel import map_chunks, pool_size

log = logging.getLogger(__name__)

CURVE_COLUMNS = ("n_train", "space", "repeat", *SCORES)
# A spawned worker costs seconds of imports, more than a few small fits: each must get this many.
FITS_PER_WORKER = 16


def training_sizes(pool: int, min_size: int, max_size: int, count: int) -> list[int]:
    """Up to `count` distinct sizes, log-spaced from `min_size` to min(`max_size`, `pool`).

    A pool smaller than `min_size` gives the one size `pool` (none below 2 scenes, where a
    balanced subset cannot hold both outcomes).
    """
    top = min(max_size, pool)
    if top < 2:
        return []
    if top <= min_size or count == 1:
        return [top]
    sizes = np.unique(np.round(np.geomspace(min_size, top, count)).astype(int))
    return [int(s) for s in sizes]


def stratified_subset(label: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Sorted indices of `n` of the (m,) bool labels, in the pool's outcome proportions.

    Both outcomes appear whenever the pool has both and n >= 2.
    """
    positives, negatives = np.flatnonzero(label), np.flatnonzero(~label)
    n_pos = int(round(n * len(positives) / len(label)))
    if len(positives) and len(negatives) and n >= 2:
        n_pos = min(max(n_pos, 1), n - 1)
    n_pos = min(n_pos, len(positives), n)
    n_neg = min(n - n_pos, len(negatives))
    return np.sort(np.concatenate([rng.choice(positives, n_pos, replace=False),
                                   rng.choice(negatives, n_neg, replace=False)]))


@dataclass(frozen=True)
class CurveData:
    """Matrices of the training pool and the test split, per space, and their outcomes.

    pool[space]: (m, D) float64; test[space]: (k, D) float64; pool_label (m,) bool;
    test_label (k,) bool.
    """

    pool: dict[str, np.ndarray]
    test: dict[str, np.ndarray]
    pool_label: np.ndarray
    test_label: np.ndarray


@dataclass(frozen=True)
class Fit:
    """One point of a learning curve: which space, size and repeat, on which pool rows."""

    space: str
    n_train: int
    repeat: int
    rows: np.ndarray  # (n_train,) int64 indices into the pool
    random_state: int


def probability_of_success(model: Any, x: np.ndarray) -> np.ndarray:
    """(n,) float64 P(success) from a fitted classifier (0 or 1 if it saw one outcome only)."""
    classes = list(model.classes_)
    if True not in classes:
        return np.zeros(len(x))
    if len(classes) == 1:
        return np.ones(len(x))
    return model.predict_proba(x)[:, classes.index(True)].astype(np.float64)


def _fit_chunk(fits: list[Fit], data: CurveData, estimator: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for fit in fits:
        model = build_estimator(estimator, fit.random_state)
        model.fit(data.pool[fit.space][fit.rows], data.pool_label[fit.rows])
        scores = score(data.test_label, probability_of_success(model, data.test[fit.space]))
        rows.append({"n_train": fit.n_train, "space": fit.space, "repeat": fit.repeat, **scores})
    return rows


def plan_fits(pool_label: np.ndarray, spaces: list[str], *, action: str, seed: int,
              min_size: int, max_size: int, sizes: int, repeats: int) -> list[Fit]:
    """Every fit of an action's learning curves, in (size, repeat, space) order."""
    fits = []
    for n in training_sizes(len(pool_label), min_size, max_size, sizes):
        for repeat in range(repeats):
            rng = learning_rng(seed, action, "curve", n, repeat)
            rows = stratified_subset(pool_label, n, rng)
            random_state = int(rng.integers(2**31 - 1))
            fits.extend(Fit(space, n, repeat, rows, random_state) for space in spaces)
    return fits


def learning_curves(data: CurveData, fits: list[Fit], estimator: dict[str, Any], *,
                    workers: int) -> list[dict[str, Any]]:
    """One row per fit: n_train, space, repeat and the test scores of SCORES."""
    if not fits or len(data.test_label) == 0:
        return []
    build_estimator(estimator, 0)  # a bad estimator config fails here, once, with its key
    workers = pool_size(workers, len(fits), FITS_PER_WORKER)
    chunk = max(1, math.ceil(len(fits) / (4 * workers)))
    return map_chunks(functools.partial(_fit_chunk, data=data, estimator=estimator), fits,
                      workers=workers, desc="fits", chunk_size=chunk)


def curve_csv(rows: list[dict[str, Any]]) -> str:
    """The rows as CSV text with CURVE_COLUMNS; scores with 6 decimals, NaN as empty."""
    out = io.StringIO()
    out.write(",".join(CURVE_COLUMNS) + "\n")
    for row in rows:
        cells = [str(row["n_train"]), row["space"], str(row["repeat"])]
        cells += ["" if not math.isfinite(row[s]) else f"{row[s]:.6f}" for s in SCORES]
        out.write(",".join(cells) + "\n")
    return out.getvalue()
