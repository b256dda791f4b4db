"""Learning-curve summaries: metrics.json per action and space, and the DVC plot table.

Per action and space, the metrics of the largest training size (the whole pool where it is
below `train.max_size`) are the means over repeats of the test scores; `accuracy_ci95` is
the Student-t interval of that mean at the configured level, clipped to [0, 1]. `learning_auc` is the mean of
the curve's mean accuracies over its log-spaced sizes; `n_to_90` the smallest size whose
mean accuracy reaches 90% of the best final accuracy among the action's spaces.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from meansend.errors import ArtifactError
from meansend.learning.curves import CURVE_COLUMNS
from meansend.learning.metrics import SCORES, interval, learning_auc, n_to_fraction

METRICS = ("accuracy", "accuracy_ci95", "roc_auc", "brier", "learning_auc", "n_to_90")
PLOT_COLUMNS = ("action", "space", "n_train", "accuracy", "low", "high")
TARGET_FRACTION = 0.9  # of the best final accuracy: n_to_90


@dataclass(frozen=True)
class CurvePoint:
    """Means over repeats at one size of one space; accuracy with its interval."""

    n_train: int
    accuracy: float
    low: float
    high: float
    means: dict[str, float]  # score name -> mean over repeats
    repeats: int


def read_curve_csv(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a `curve.csv` written by train; a missing or wrong file is an ArtifactError."""
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{path}: no such file (has the train stage run?)")
    reader = csv.DictReader(io.StringIO(path.read_text(encoding="utf-8")))
    if tuple(reader.fieldnames or ()) != CURVE_COLUMNS:
        raise ArtifactError(f"{path}: expected the columns {','.join(CURVE_COLUMNS)}")
    rows = []
    for line, row in enumerate(reader, start=2):
        try:
            rows.append({"n_train": int(row["n_train"]), "space": row["space"],
                         "repeat": int(row["repeat"]),
                         **{s: float(row[s]) if row[s] else math.nan for s in SCORES}})
        except ValueError:
            raise ArtifactError(f"{path}: line {line} is not a curve row") from None
    return rows


def summarise(rows: list[dict[str, Any]], space: str, level: float) -> list[CurvePoint]:
    """The curve of `space`: one CurvePoint per training size, by increasing size."""
    points = []
    for n in sorted({r["n_train"] for r in rows if r["space"] == space}):
        at = [r for r in rows if r["space"] == space and r["n_train"] == n]
        accuracy, low, high = interval(np.array([r["accuracy"] for r in at]), level)
        # a t-interval over few repeats can pass the bounds of an accuracy; report it clipped
        low, high = (max(low, 0.0), min(high, 1.0)) if math.isfinite(low) else (low, high)
        means = {s: interval(np.array([r[s] for r in at]), level)[0] for s in SCORES}
        points.append(CurvePoint(n, accuracy, low, high, means, len(at)))
    return points


def action_metrics(rows: list[dict[str, Any]], spaces: list[str],
                   level: float) -> dict[str, dict[str, Any]]:
    """space -> the METRICS of one action's curve rows; NaN (null in JSON) where undefined."""
    curves = {space: summarise(rows, space, level) for space in spaces}
    finals = [c[-1].accuracy for c in curves.values() if c and math.isfinite(c[-1].accuracy)]
    target = TARGET_FRACTION * max(finals) if finals else math.nan
    out = {}
    for space, curve in curves.items():
        if not curve:
            out[space] = {"accuracy": math.nan, "accuracy_ci95": [math.nan, math.nan],
                          "roc_auc": math.nan, "brier": math.nan, "learning_auc": math.nan,
                          "n_to_90": None}
            continue
        final = curve[-1]
        accuracies = np.array([p.accuracy for p in curve])
        out[space] = {
            "accuracy": _round(final.accuracy),
            "accuracy_ci95": [_round(final.low), _round(final.high)],
            "roc_auc": _round(final.means["roc_auc"]), "brier": _round(final.means["brier"]),
            "learning_auc": _round(learning_auc(accuracies)),
            "n_to_90": n_to_fraction(np.array([p.n_train for p in curve]), accuracies, target),
        }
    return out


def _round(value: float) -> float:
    """6 decimals: enough for scores on a few hundred test scenes, and stable diffs."""
    return round(value, 6) if math.isfinite(value) else math.nan


def plot_rows(action: str, rows: list[dict[str, Any]], spaces: list[str],
              level: float) -> list[dict[str, Any]]:
    """Long-format rows of PLOT_COLUMNS for the DVC plot: mean accuracy and its interval."""
    return [{"action": action, "space": space, "n_train": p.n_train, "accuracy": p.accuracy,
             "low": p.low, "high": p.high}
            for space in spaces for p in summarise(rows, space, level)]


def plot_csv(rows: list[dict[str, Any]]) -> str:
    """PLOT_COLUMNS CSV text; numbers with 6 decimals, an undefined interval as empty cells."""
    out = io.StringIO()
    out.write(",".join(PLOT_COLUMNS) + "\n")
    for row in rows:
        numbers = ["" if not math.isfinite(row[k]) else f"{row[k]:.6f}"
                   for k in ("accuracy", "low", "high")]
        out.write(",".join([row["action"], row["space"], str(row["n_train"]), *numbers]) + "\n")
    return out.getvalue()
