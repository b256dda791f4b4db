"""Learning curves per state space, and the final models (docs/SPEC.md section 8).

A curve fits the configured classifier on stratified subsets of the balanced training pool,
at sizes log-spaced from `min_size` up to `max_size` as the pool allows, `repeats` subsets
per size, and scores each fit on the whole test split. At a given size and repeat every
state space trains on the same scenes with the same `random_state`, so the spaces are
compared on paired data. Fits are independent tasks, spread over worker processes.

Each fit's probability for every test scene is kept (`curve_predictions_table`), so that
evaluate can bootstrap over test scenes as well as repeats, paired between spaces. The fits
of the largest size also predict the `unseen` test set (scenes with objects no training
scene holds); the smaller sizes do not, which keeps the table small at the paper's scale.
"""

from __future__ import annotations

import functools
import io
import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.learning.estimators import build_estimator, refusals
from meansend.learning.metrics import SCORES, score
from meansend.learning.seeds import learning_rng
from meansend.parallel import map_chunks, pool_size

log = logging.getLogger(__name__)

CURVE_COLUMNS = ("n_train", "space", "repeat", *SCORES)
CURVE_PREDICTIONS_SCHEMA = pa.schema([
    pa.field("n_train", pa.int64(), nullable=False),
    pa.field("space", pa.string(), nullable=False),
    pa.field("repeat", pa.int64(), nullable=False),
    pa.field("part", pa.string(), nullable=False),  # "test" or "unseen" (balance's split)
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("probability", pa.float64(), nullable=False),  # predicted P(success)
    pa.field("label", pa.bool_(), nullable=False),  # the true outcome
])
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
    """Matrices of the training pool and the test sets, per space, and their outcomes.

    pool[space]: (m, D) float64; test[space]: (k, D) float64; pool_label (m,) bool;
    test_label (k,) bool; test_id (k,) int64 scene ids; unseen[space] (u, D), unseen_label
    (u,) bool and unseen_id (u,) int64: the scenes with unseen objects (u may be 0).
    """

    pool: dict[str, np.ndarray]
    test: dict[str, np.ndarray]
    pool_label: np.ndarray
    test_label: np.ndarray
    test_id: np.ndarray | None = None
    unseen: dict[str, np.ndarray] | None = None
    unseen_label: np.ndarray | None = None
    unseen_id: np.ndarray | None = None

    @classmethod
    def from_features(cls, features: Any, spaces: list[str], pool: np.ndarray, test: np.ndarray,
                      unseen: np.ndarray) -> CurveData:
        """From a FeatureSet and the row indices of the pool and the two test sets."""
        return cls(pool={s: features.matrix(s, pool) for s in spaces},
                   test={s: features.matrix(s, test) for s in spaces},
                   pool_label=features.success[pool], test_label=features.success[test],
                   test_id=features.scene_id[test],
                   unseen={s: features.matrix(s, unseen) for s in spaces},
                   unseen_label=features.success[unseen], unseen_id=features.scene_id[unseen])


@dataclass(frozen=True)
class Fit:
    """One point of a learning curve: which space, size and repeat, on which pool rows."""

    space: str
    n_train: int
    repeat: int
    rows: np.ndarray  # (n_train,) int64 indices into the pool
    random_state: int
    final: bool = False  # of the largest size: also predicts the unseen test set


@dataclass(frozen=True)
class FitResult:
    """A fit's test scores (SCORES) and probabilities: test (k,) float64, unseen (u,) float64
    (None unless the fit is of the largest size)."""

    space: str
    n_train: int
    repeat: int
    scores: dict[str, float]
    test_probability: np.ndarray
    unseen_probability: np.ndarray | None


def probability_of_success(model: Any, x: np.ndarray) -> np.ndarray:
    """(n,) float64 P(success) from a fitted classifier (0 or 1 if it saw one outcome only)."""
    classes = list(model.classes_)
    if True not in classes:
        return np.zeros(len(x))
    if len(classes) == 1:
        return np.ones(len(x))
    return model.predict_proba(x)[:, classes.index(True)].astype(np.float64)


def _fit_chunk(fits: list[Fit], data: CurveData, estimator: dict[str, Any]) -> list[FitResult]:
    results = []
    for fit in fits:
        model = build_estimator(estimator, fit.random_state)
        with refusals(estimator, f"{fit.n_train} training scenes of space {fit.space!r} "
                                 f"(learning curve, repeat {fit.repeat})"):
            model.fit(data.pool[fit.space][fit.rows], data.pool_label[fit.rows])
            probability = probability_of_success(model, data.test[fit.space])
            unseen = None
            if fit.final and data.unseen is not None and len(data.unseen_label):
                unseen = probability_of_success(model, data.unseen[fit.space])
        results.append(FitResult(fit.space, fit.n_train, fit.repeat,
                                 score(data.test_label, probability), probability, unseen))
    return results


def plan_fits(pool_label: np.ndarray, spaces: list[str], *, action: str, seed: int,
              min_size: int, max_size: int, sizes: int, repeats: int) -> list[Fit]:
    """Every fit of an action's learning curves, in (size, repeat, space) order."""
    fits = []
    chosen = training_sizes(len(pool_label), min_size, max_size, sizes)
    for n in chosen:
        for repeat in range(repeats):
            rng = learning_rng(seed, action, "curve", n, repeat)
            rows = stratified_subset(pool_label, n, rng)
            random_state = int(rng.integers(2**31 - 1))
            fits.extend(Fit(space, n, repeat, rows, random_state, n == chosen[-1])
                        for space in spaces)
    return fits


def learning_curves(data: CurveData, fits: list[Fit], estimator: dict[str, Any], *,
                    workers: int) -> list[FitResult]:
    """One FitResult per fit, in the order of `fits`."""
    if not fits or len(data.test_label) == 0:
        return []
    build_estimator(estimator, 0)  # a bad estimator config fails here, once, with its key
    workers = pool_size(workers, len(fits), FITS_PER_WORKER)
    chunk = max(1, math.ceil(len(fits) / (4 * workers)))
    return map_chunks(functools.partial(_fit_chunk, data=data, estimator=estimator), fits,
                      workers=workers, desc="fits", chunk_size=chunk)


def curve_csv(results: list[FitResult]) -> str:
    """The fits' test scores as CSV text with CURVE_COLUMNS; 6 decimals, NaN as empty."""
    out = io.StringIO()
    out.write(",".join(CURVE_COLUMNS) + "\n")
    for r in results:
        cells = [str(r.n_train), r.space, str(r.repeat)]
        cells += ["" if not math.isfinite(r.scores[s]) else f"{r.scores[s]:.6f}" for s in SCORES]
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def curve_predictions_table(results: list[FitResult], data: CurveData) -> pa.Table:
    """CURVE_PREDICTIONS_SCHEMA rows: every fit's probability of every test (and, for the
    largest size, unseen) scene, in fit order, scenes in id order within a fit."""
    parts = []
    for r in results:
        parts.append(("test", r, r.test_probability, data.test_id, data.test_label))
        if r.unseen_probability is not None:
            parts.append(("unseen", r, r.unseen_probability, data.unseen_id, data.unseen_label))
    count = [len(p[2]) for p in parts]
    return pa.table({
        "n_train": pa.array(np.repeat([p[1].n_train for p in parts], count).astype(np.int64)),
        "space": pa.array(np.repeat([p[1].space for p in parts], count).tolist(), pa.string()),
        "repeat": pa.array(np.repeat([p[1].repeat for p in parts], count).astype(np.int64)),
        "part": pa.array(np.repeat([p[0] for p in parts], count).tolist(), pa.string()),
        "scene_id": pa.array(np.concatenate([p[3] for p in parts] or [np.zeros(0)])
                             .astype(np.int64)),
        "probability": pa.array(np.concatenate([p[2] for p in parts] or [np.zeros(0)])
                                .astype(np.float64)),
        "label": pa.array(np.concatenate([p[4] for p in parts] or [np.zeros(0)]).astype(bool)),
    }, schema=CURVE_PREDICTIONS_SCHEMA)
