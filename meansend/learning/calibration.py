"""Calibration of the final models on held-out training scenes, scored by Brier and ECE.

A forest's vote fractions rank scenes well but are not probabilities (they shrink towards
0.5 and move in steps of 1/trees). A one-dimensional map from votes to probabilities
(Platt's sigmoid or an isotonic step function) is fitted on votes for scenes the voting
forest did not see: either the out-of-fold votes of k stratified folds of the training pool
(the forest kept is then the one fitted on the whole pool), or the votes on one stratified
part held out of the pool (the forest kept is fitted on the rest).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sklearn.calibration import CalibratedClassifierCV
from sklearn.frozen import FrozenEstimator
from sklearn.model_selection import StratifiedKFold

from meansend.learning.metrics import brier, ece


def calibrate(model: Any, x: np.ndarray, label: np.ndarray, method: str) -> Any:
    """`model` (fitted, left unchanged) with its P(success) mapped by `method` ('sigmoid' or
    'isotonic'), the map fitted on x (n, D) float64 and label (n,) bool."""
    # one "split" whose test part is every scene: the map is fitted once, on all of them (the
    # default, 5 folds, fitted a map per fold, and failed on a class of fewer than 5 scenes)
    every = np.arange(len(label))
    return CalibratedClassifierCV(FrozenEstimator(model), method=method,
                                  cv=[(every, every)]).fit(x, label)


def fit_calibrated(estimator: Any, x: np.ndarray, label: np.ndarray, method: str,
                   folds: int) -> tuple[Any, Any]:
    """(calibrated, raw): `estimator` (unfitted) fitted on x (n, D), label (n,) bool, and its
    P(success) mapped by `method`, the map fitted on the out-of-fold votes of `folds`
    stratified folds (unshuffled, so deterministic); raw is the forest fitted on all n."""
    calibrated = CalibratedClassifierCV(estimator, method=method, cv=StratifiedKFold(folds),
                                        ensemble=False).fit(x, label)
    return calibrated, calibrated.calibrated_classifiers_[0].estimator


def calibration_scores(label: np.ndarray, before: np.ndarray, after: np.ndarray) -> dict[str, Any]:
    """Test-split Brier score and ECE of the uncalibrated and calibrated probabilities."""
    return {"n_test": int(len(label)),
            "brier_before": brier(label, before), "brier_after": brier(label, after),
            "ece_before": ece(label, before), "ece_after": ece(label, after)}

