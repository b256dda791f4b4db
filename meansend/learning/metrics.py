"""Scores of predicted probabilities, calibration, bootstrap intervals, and the phi coefficient.

Every function returns NaN, never raises, where a score is undefined (no test scenes, one
outcome only, a constant column); the JSON writers turn NaN into null.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

NAN = float("nan")
SCORES = ("accuracy", "balanced_accuracy", "roc_auc", "brier")


def score(label: np.ndarray, probability: np.ndarray, threshold: float = 0.5) -> dict[str, float]:
    """Scores of success probabilities (n,) float64 against true outcomes (n,) bool.

    accuracy and balanced accuracy of `probability >= threshold`; ROC AUC (NaN unless both
    outcomes occur); Brier score, the mean squared error of the probability (lower is better).
    """
    label = np.asarray(label, dtype=bool)
    probability = np.asarray(probability, dtype=np.float64)
    if len(label) == 0:
        return dict.fromkeys(SCORES, NAN)
    predicted = probability >= threshold
    recalls = [np.mean(predicted[label == c] == c) for c in (False, True) if np.any(label == c)]
    both = len(recalls) == 2
    return {
        "accuracy": float(np.mean(predicted == label)),
        "balanced_accuracy": float(np.mean(recalls)),
        "roc_auc": _roc_auc(label, probability) if both else NAN,
        "brier": brier(label, probability),
    }


def brier(label: np.ndarray, probability: np.ndarray) -> float:
    """Mean squared error of P(success) (n,) against outcomes (n,) bool; NaN when n = 0."""
    label = np.asarray(label, dtype=np.float64)
    return float(np.mean((np.asarray(probability, np.float64) - label) ** 2)) if len(label) else NAN


def _roc_auc(label: np.ndarray, probability: np.ndarray) -> float:
    """The Mann-Whitney form of ROC AUC: P(p_pos > p_neg) + P(tie) / 2."""
    ranks = stats.rankdata(probability)
    n_pos, n_neg = int(label.sum()), int((~label).sum())
    return float((ranks[label].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def interval(values: np.ndarray, level: float) -> tuple[float, float, float]:
    """Mean and Student-t `level` confidence interval of the mean over repeats (NaNs ignored).

    Fewer than two finite values give an undefined interval (NaN, NaN); identical values
    give a zero-width one.
    """
    values = np.asarray(values, dtype=np.float64)
    values = values[np.isfinite(values)]
    if len(values) == 0:
        return NAN, NAN, NAN
    mean = float(values.mean())
    if len(values) < 2:
        return mean, NAN, NAN
    half = float(stats.t.ppf(0.5 + level / 2, len(values) - 1) * values.std(ddof=1)
                 / math.sqrt(len(values)))
    return mean, mean - half, mean + half


def learning_auc(mean_accuracy: np.ndarray) -> float:
    """The mean of a learning curve's mean accuracies over its log-spaced sizes.

    With sizes evenly spaced in log n this is the normalised area under the curve on a log
    axis: 1 for a learner perfect from the smallest size, 0.5 for chance on balanced data.
    """
    values = np.asarray(mean_accuracy, dtype=np.float64)
    return float(values.mean()) if len(values) and np.all(np.isfinite(values)) else NAN


def n_to_fraction(sizes: np.ndarray, mean_accuracy: np.ndarray, target: float) -> int | None:
    """The smallest training size whose mean accuracy reaches `target`; None if none does."""
    if not math.isfinite(target):
        return None
    reached = np.flatnonzero(np.asarray(mean_accuracy) >= target)
    return int(np.asarray(sizes)[reached[0]]) if len(reached) else None


def phi(x: np.ndarray, y: np.ndarray) -> float:
    """The phi coefficient of two binary columns (n,) bool: Pearson's r of 0/1 values.

    phi = (n11 n00 - n10 n01) / sqrt(n1. n0. n.1 n.0); NaN if either column is constant
    (or empty), where it is undefined.
    """
    x, y = np.asarray(x, dtype=bool), np.asarray(y, dtype=bool)
    n11, n10 = int(np.sum(x & y)), int(np.sum(x & ~y))
    n01, n00 = int(np.sum(~x & y)), int(np.sum(~x & ~y))
    denominator = (n11 + n10) * (n01 + n00) * (n11 + n01) * (n10 + n00)
    if denominator == 0:
        return NAN
    return float((n11 * n00 - n10 * n01) / math.sqrt(denominator))


def calibration_bins(label: np.ndarray, probability: np.ndarray,
                     bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Equal-width bins of [0, 1] (the last closed): per bin the count (bins,) int64, the mean
    probability and the observed success rate (bins,) float64 (NaN in an empty bin)."""
    label = np.asarray(label, dtype=np.float64)
    probability = np.asarray(probability, dtype=np.float64)
    index = np.clip((probability * bins).astype(np.int64), 0, bins - 1)
    count = np.bincount(index, minlength=bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.bincount(index, probability, minlength=bins) / count
        rate = np.bincount(index, label, minlength=bins) / count
    return count, mean, rate


def ece(label: np.ndarray, probability: np.ndarray, bins: int = 10) -> float:
    """Expected calibration error: sum over equal-width bins of [0, 1] (a probability of
    exactly 1 in the last) of (share of scenes) x |observed success rate - mean probability|;
    0 for perfect calibration, NaN if empty."""
    label = np.asarray(label, dtype=np.float64)
    probability = np.asarray(probability, dtype=np.float64)
    if not len(label):
        return NAN
    index = np.clip((probability * bins).astype(np.int64), 0, bins - 1)
    count = np.bincount(index, minlength=bins)
    # per bin |successes - sum of probabilities| = count x |rate - mean probability|
    gap = np.abs(np.bincount(index, label, bins) - np.bincount(index, probability, bins))
    return float(gap.sum() / count.sum())


def resample_counts(n: int, replicates: int, rng: np.random.Generator) -> np.ndarray:
    """(replicates, n) int64: how often each of n units is drawn in each bootstrap replicate
    (n draws with replacement); (replicates, 0) for n = 0."""
    if n == 0:
        return np.zeros((replicates, 0), dtype=np.int64)
    return rng.multinomial(n, np.full(n, 1.0 / n), size=replicates)


def replicate_means(values: np.ndarray, repeats: np.ndarray, scenes: np.ndarray) -> np.ndarray:
    """(B,) bootstrap replicates of the mean of `values` (R repeats, K scenes) float64.

    Replicate b weighs repeat r by repeats[b, r] and scene k by scenes[b, k] (counts of a
    resampling with replacement, (B, R) and (B, K)): the two-way bootstrap over training
    repeats and test scenes. It is linear in `values`, so the replicates of a paired
    difference are the differences of the replicates drawn with the same counts.
    """
    values = np.asarray(values, dtype=np.float64)
    r, k = values.shape
    return np.sum((repeats @ values) * scenes, axis=1) / (r * k)


def percentile_interval(replicates: np.ndarray, level: float) -> tuple[float, float]:
    """The percentile bootstrap interval at `level` of (B,) replicates; NaN if any is NaN."""
    replicates = np.asarray(replicates, dtype=np.float64)
    if len(replicates) == 0 or not np.all(np.isfinite(replicates)):
        return NAN, NAN
    low, high = np.quantile(replicates, [0.5 - level / 2, 0.5 + level / 2])
    return float(low), float(high)
