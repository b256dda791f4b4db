"""The `train` layer of a sample scene: each state space's predicted probability of success."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

from meansend.learning.curves import probability_of_success
from meansend.learning.spaces import FeatureSet
from meansend.recording import open_recording, recording_path, rerun_layer


def prediction_text(space: str, probability: float, split: str, n_train: int,
                    estimator: str) -> str:
    """Markdown for `scene/prediction/<space>`: the probability and where the scene was used."""
    use = {"train": "in the training pool (an in-sample prediction)",
           "test": "in the held-out test split",
           "unseen": "in the unseen-object test set (no training scene holds its objects)",
           }.get(split, "left out by balancing (an out-of-sample prediction)")
    return (f"**P(success) = {probability:.3f}** ({space} state space)\n\n"
            f"Final model ({estimator}) fitted on {n_train} balanced training scenes; "
            f"this scene is {use}.")


def log_prediction(rec: rr.RecordingStream, space: str, probability: float, *, split: str,
                   n_train: int, estimator: str) -> None:
    """Log P(success) (a number in [0, 1]) of one space as static Scalars and a TextDocument."""
    entity = f"scene/prediction/{space}"
    rec.log(entity, rr.Scalars([probability]), static=True)
    rec.log(entity, rr.TextDocument(prediction_text(space, probability, split, n_train, estimator),
                                    media_type="text/markdown"), static=True)


def log_missing_prediction(rec: rr.RecordingStream, space: str, reason: str) -> None:
    """Say in `scene/prediction/<space>` why the space has no prediction for this scene."""
    rec.log(f"scene/prediction/{space}",
            rr.TextDocument(f"**no prediction** ({space} state space): {reason}",
                            media_type="text/markdown"), static=True)


def log_sample_predictions(directory: str | Path, action: str, features: FeatureSet,
                           models: dict[str, Any], split: pa.Table, *, spaces: list[str],
                           samples: int, n_train: int, estimator: str) -> int:
    """Write `scene-<id>.rrd` under `directory` for sample scenes 0 .. samples-1 in `features`.

    Each holds every space's P(success) from its final model (or why there is none).
    Returns the number of recordings written; the folder exists even when it is zero.
    """
    where = dict(zip(split.column("scene_id").to_pylist(), split.column("split").to_pylist(),
                     strict=True))
    known = set(features.scene_id.tolist())
    present = [i for i in range(samples) if i in known]
    with rerun_layer(directory) as layer:
        for scene_id in present:
            row = features.rows_of(np.array([scene_id]), "features")
            with open_recording(action, scene_id, recording_path(layer, scene_id)) as rec:
                for space in spaces:
                    if space not in models:
                        log_missing_prediction(rec, space, "too few balanced scenes of both "
                                               "outcomes to fit a model")
                        continue
                    probability = probability_of_success(models[space], features.matrix(space, row))
                    log_prediction(rec, space, float(probability[0]),
                                   split=where.get(scene_id, "none"), n_train=n_train,
                                   estimator=estimator)
    return len(present)
