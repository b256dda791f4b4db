"""Learning-curve summaries with intervals over training repeats and test scenes.

Per action, train keeps every curve fit's probability of every test scene (and, at the
largest size, of every unseen-object scene). For one space and size the fits form an
(R repeats, K scenes) table; a score that is a mean over scenes (accuracy, Brier) is then
the mean of the table, and its interval a two-way bootstrap: each replicate resamples the
repeats and the test scenes with replacement (`metrics.replicate_means`), with counts drawn
once per action from the seed, so every space, size and paired difference of an action
uses the same replicates. The interval is the percentile interval at `evaluate.ci`.

Per action and space (metrics.json): `n_test`, `n_train` (the largest size: the whole
pool where it is below `train.max_size`); at that size `accuracy` (mean over repeats and
scenes) with `accuracy_ci95`, `brier` with `brier_ci95`, `ece` (the mean over repeats of
each fit's expected calibration error, `evaluate.ece_bins` equal-width bins) and `roc_auc`
(the mean over repeats); `learning_auc`, the mean of the curve's accuracies over its
log-spaced sizes, with `learning_auc_ci95`; `n_to_90`, the smallest size whose accuracy
reaches 90% of the best final accuracy among the action's non-oracle spaces.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from meansend.artifacts import check_probabilities, read_table
from meansend.errors import ArtifactError
from meansend.learning.curves import CURVE_PREDICTIONS_SCHEMA
from meansend.learning.metrics import (
    brier,
    calibration_bins,
    ece,
    learning_auc,
    n_to_fraction,
    percentile_interval,
    replicate_means,
    resample_counts,
    score,
)
from meansend.learning.seeds import learning_rng
from meansend.learning.spaces import ORACLE

METRICS = ("n_test", "n_train", "accuracy", "accuracy_ci95", "roc_auc", "brier", "brier_ci95",
           "ece", "learning_auc", "learning_auc_ci95", "n_to_90")
UNSEEN_METRICS = ("n_test", "accuracy", "accuracy_ci95", "brier", "gap", "gap_ci95")
PLOT_COLUMNS = ("action", "space", "n_train", "accuracy", "low", "high")
TARGET_FRACTION = 0.9  # of the best final accuracy: n_to_90
THRESHOLD = 0.5  # predicted success is P(success) >= THRESHOLD, as in train's scores


@dataclass(frozen=True)
class PartArrays:
    """One test set's probabilities from one action's curve fits.

    sizes (S,) int64 ascending; probability[space] (S, R, K) float64 (size, repeat, scene);
    label (K,) bool; scene_id (K,) int64 ascending.
    """

    sizes: np.ndarray
    probability: dict[str, np.ndarray]
    label: np.ndarray
    scene_id: np.ndarray


@dataclass(frozen=True)
class CurvePoint:
    """One size of one space: accuracy (mean over repeats and scenes) with its interval."""

    n_train: int
    accuracy: float
    low: float
    high: float
    means: dict[str, float]  # score name -> mean over repeats
    repeats: int


@dataclass
class SpaceSummary:
    """One action x space: its curve, metrics.json entry, and bootstrap replicates (B,) of
    its learning AUC and final accuracy (for paired differences)."""

    points: list[CurvePoint]
    metrics: dict
    auc_replicates: np.ndarray
    accuracy_replicates: np.ndarray
    reliability: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # calibration_bins
    unseen: dict | None = None


@dataclass
class ActionSummary:
    """Every space of one action; `n_test` and `n_unseen` scenes (0: none)."""

    spaces: dict[str, SpaceSummary] = field(default_factory=dict)
    n_test: int = 0
    n_unseen: int = 0


def read_curve_predictions(path: str | Path, spaces: list[str], action: str | None = None, *,
                           params: Mapping[str, Any] | None = None) -> dict[str, PartArrays]:
    """part ("test", "unseen") -> PartArrays of `spaces`, from train's curve_predictions.parquet
    (made for `action` with `params`, train's stamp, where given).

    An empty file (no curve: too few balanced scenes) gives {}; a part absent from the file is
    left out. A space without fits, or fits that do not cover every (size, repeat, scene) of
    their part once, is an ArtifactError naming the file.
    """
    table = read_table(path, CURVE_PREDICTIONS_SCHEMA, params=params, action=action)
    if table.num_rows == 0:
        return {}
    columns = {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names
               if c in CURVE_PREDICTIONS_SCHEMA.names}
    check_probabilities(path, columns["probability"], columns["scene_id"])
    part, space = columns["part"].astype(object), columns["space"].astype(object)
    out = {}
    for name in ("test", "unseen"):
        in_part = part == name
        if not in_part.any():
            continue
        arrays, label, ids, sizes = {}, None, None, None
        for s in spaces:
            rows = np.flatnonzero(in_part & (space == s))
            if not len(rows):
                raise ArtifactError(f"{path}: no {name} predictions of space {s!r} "
                                    "(was train run with these train.spaces?)")
            n, r, k = (np.unique(columns[c][rows]) for c in ("n_train", "repeat", "scene_id"))
            order = rows[np.lexsort((columns["scene_id"][rows], columns["repeat"][rows],
                                     columns["n_train"][rows]))]
            grid = (len(n), len(r), len(k))
            if len(rows) != math.prod(grid) or (ids is not None and not np.array_equal(k, ids)):
                raise ArtifactError(f"{path}: the {name} predictions of {s!r} do not cover "
                                    "each size, repeat and scene once")
            arrays[s] = columns["probability"][order].astype(np.float64).reshape(grid)
            ids, sizes = k, n
            label = columns["label"][order[:len(k)]].astype(bool)
        out[name] = PartArrays(sizes.astype(np.int64), arrays, label, ids.astype(np.int64))
    return out


def summarise_action(parts: dict[str, PartArrays], spaces: list[str], *, action: str,
                     seed: int, level: float, replicates: int, bins: int) -> ActionSummary:
    """The curves, metrics and replicates of every space of one action (see the module doc)."""
    summary = ActionSummary()
    test = parts.get("test")
    if test is None or not len(test.label):
        for s in spaces:
            summary.spaces[s] = SpaceSummary([], _null_metrics(), np.full(replicates, np.nan),
                                             np.full(replicates, np.nan))
        return summary
    n_repeats = next(iter(test.probability.values())).shape[1]
    repeats = resample_counts(n_repeats, replicates, learning_rng(seed, action, "bootstrap", 0))
    scenes = resample_counts(len(test.label), replicates,
                             learning_rng(seed, action, "bootstrap", 1))
    summary.n_test = len(test.label)
    for s in spaces:
        summary.spaces[s] = _summarise_space(test, s, repeats, scenes, level, bins)
    finals = [v.points[-1].accuracy for s, v in summary.spaces.items() if s not in ORACLE]
    target = TARGET_FRACTION * max(finals) if finals else math.nan
    for v in summary.spaces.values():
        v.metrics["n_to_90"] = n_to_fraction(np.array([p.n_train for p in v.points]),
                                             np.array([p.accuracy for p in v.points]), target)
    unseen = parts.get("unseen")
    if unseen is not None and len(unseen.label):
        summary.n_unseen = len(unseen.label)
        unseen_scenes = resample_counts(len(unseen.label), replicates,
                                        learning_rng(seed, action, "bootstrap", 2))
        for s in spaces:
            p = unseen.probability[s][-1]
            correct = ((p >= THRESHOLD) == unseen.label).astype(np.float64)
            reps = replicate_means(correct, repeats, unseen_scenes)
            seen = summary.spaces[s]
            gap = seen.accuracy_replicates - reps  # the same repeats: paired on the models
            summary.spaces[s].unseen = {
                "n_test": len(unseen.label), "accuracy": _round(correct.mean()),
                "accuracy_ci95": _interval(reps, level),
                "brier": _round(brier(unseen.label, p)),
                "gap": _round(seen.metrics["accuracy"] - correct.mean()),
                "gap_ci95": _interval(gap, level)}
    return summary


def _summarise_space(test: PartArrays, space: str, repeats: np.ndarray, scenes: np.ndarray,
                     level: float, bins: int) -> SpaceSummary:
    probability, label = test.probability[space], test.label
    correct = ((probability >= THRESHOLD) == label).astype(np.float64)  # (S, R, K)
    per_size = [replicate_means(c, repeats, scenes) for c in correct]
    points = []
    for i, n in enumerate(test.sizes):
        low, high = percentile_interval(per_size[i], level)
        means = {"accuracy": float(correct[i].mean()),
                 "brier": brier(label, probability[i])}
        points.append(CurvePoint(int(n), means["accuracy"], low, high, means,
                                 probability.shape[1]))
    final, auc_reps = probability[-1], np.mean(per_size, axis=0)
    squared = (final - label) ** 2
    metrics = {
        "n_test": len(label), "n_train": int(test.sizes[-1]),
        "accuracy": _round(points[-1].accuracy), "accuracy_ci95": _interval(per_size[-1], level),
        "roc_auc": _round(_nanmean([score(label, p)["roc_auc"] for p in final])),
        "brier": _round(float(squared.mean())),
        "brier_ci95": _interval(replicate_means(squared, repeats, scenes), level),
        "ece": _round(float(np.mean([ece(label, p, bins) for p in final]))),
        "learning_auc": _round(learning_auc(np.array([p.accuracy for p in points]))),
        "learning_auc_ci95": _interval(auc_reps, level), "n_to_90": None,
    }
    reliability = calibration_bins(np.tile(label, len(final)), final.ravel(), bins)
    return SpaceSummary(points, metrics, auc_reps, per_size[-1], reliability)


def _null_metrics() -> dict:
    nan = math.nan
    return {"n_test": 0, "n_train": 0, "accuracy": nan, "accuracy_ci95": [nan, nan],
            "roc_auc": nan, "brier": nan, "brier_ci95": [nan, nan], "ece": nan,
            "learning_auc": nan, "learning_auc_ci95": [nan, nan], "n_to_90": None}


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _interval(replicates: np.ndarray, level: float) -> list[float]:
    low, high = percentile_interval(replicates, level)
    return [_round(low), _round(high)]


def _round(value: float) -> float:
    """6 decimals: enough for scores on a few thousand test scenes, and stable diffs."""
    return round(float(value), 6) if math.isfinite(value) else math.nan


def unseen_report(summaries: dict[str, ActionSummary]) -> dict:
    """{action: {space: UNSEEN_METRICS}} for the actions with an unseen test set."""
    return {a: {s: v.unseen for s, v in summary.spaces.items() if v.unseen is not None}
            for a, summary in summaries.items() if summary.n_unseen}


def plot_rows(action: str, summary: ActionSummary) -> list[dict]:
    """Long-format rows of PLOT_COLUMNS for the DVC plot: accuracy and its interval."""
    return [{"action": action, "space": space, "n_train": p.n_train, "accuracy": p.accuracy,
             "low": p.low, "high": p.high}
            for space, v in summary.spaces.items() for p in v.points]


def plot_csv(rows: list[dict]) -> str:
    """PLOT_COLUMNS CSV text; numbers with 6 decimals, an undefined interval as empty cells."""
    out = io.StringIO()
    out.write(",".join(PLOT_COLUMNS) + "\n")
    for row in rows:
        numbers = ["" if not math.isfinite(row[k]) else f"{row[k]:.6f}"
                   for k in ("accuracy", "low", "high")]
        out.write(",".join([row["action"], row["space"], str(row["n_train"]), *numbers]) + "\n")
    return out.getvalue()
