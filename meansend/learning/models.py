"""Final models: one per state space, fitted on the whole training pool, and their predictions."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import pyarrow as pa

from meansend.artifacts import atomic_dir, write_json
from meansend.learning.curves import probability_of_success
from meansend.learning.estimators import build_estimator
from meansend.learning.seeds import learning_rng
from meansend.learning.spaces import FeatureSet

log = logging.getLogger(__name__)

PREDICTIONS_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("space", pa.string(), nullable=False),
    pa.field("probability", pa.float64(), nullable=False),  # predicted P(success)
    pa.field("label", pa.bool_(), nullable=False),  # the true outcome
])


def fit_final(features: FeatureSet, pool_rows: np.ndarray, spaces: list[str],
              estimator: dict[str, Any], *, action: str, seed: int) -> dict[str, Any]:
    """space -> classifier fitted on `pool_rows` (all spaces with one random_state).

    A pool without both outcomes fits nothing and gives an empty mapping.
    """
    label = features.success[pool_rows]
    if len(pool_rows) == 0 or label.all() or not label.any():
        log.warning("%s: the training pool has %d scenes and not both outcomes: no final models",
                    action, len(pool_rows))
        return {}
    random_state = int(learning_rng(seed, action, "final").integers(2**31 - 1))
    models = {}
    for space in spaces:
        model = build_estimator(estimator, random_state)
        models[space] = model.fit(features.matrix(space, pool_rows), label)
    return models


def save_models(directory: str | Path, models: dict[str, Any], spaces: list[str],
                estimator: dict[str, Any], n_train: int, features: FeatureSet) -> None:
    """`<space>.joblib` per fitted model, and `manifest.json` saying what each file holds
    (the width of each space from `features`).

    The manifest is written whatever was fitted, so the folder always exists and says why
    a space has no model.
    """
    manifest = {space: {"fitted": space in models, "file": f"{space}.joblib" if space in models
                        else None, "n_train": n_train, "n_features": features.dimension(space),
                        "estimator": json.loads(json.dumps(estimator, default=str))}
                for space in spaces}
    # The folder is replaced whole: no model of an earlier run's spaces is left beside these.
    with atomic_dir(directory) as tmp:
        for space, model in models.items():
            joblib.dump(model, tmp / f"{space}.joblib")
        write_json(tmp / "manifest.json", manifest)


def predictions_table(features: FeatureSet, rows: np.ndarray, models: dict[str, Any],
                      spaces: list[str]) -> pa.Table:
    """PREDICTIONS_SCHEMA rows for `rows` of `features`, space by space, in scene-id order."""
    columns: dict[str, list] = {name: [] for name in PREDICTIONS_SCHEMA.names}
    for space in spaces:
        if space not in models or len(rows) == 0:
            continue
        probability = probability_of_success(models[space], features.matrix(space, rows))
        columns["scene_id"].extend(features.scene_id[rows].tolist())
        columns["space"].extend([space] * len(rows))
        columns["probability"].extend(probability.tolist())
        columns["label"].extend(features.success[rows].tolist())
    return pa.table({name: pa.array(values, PREDICTIONS_SCHEMA.field(name).type)
                     for name, values in columns.items()}, schema=PREDICTIONS_SCHEMA)
