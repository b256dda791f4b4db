"""What the classifiers learnt: phi between predicted success and each relation (Fig. 7).

On an action's test scenes, the predicted success (P(success) >= threshold, of one state
space's final model) and each relation's indicator are two binary columns; phi is their
correlation, in [-1, 1]. phi of the true outcome is given beside it, as a reference for how
much the relation decides the action in this simulation. A column that is constant on the
test scenes (a relation that never occurs, a model that always says yes) gives NaN (null).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from meansend.errors import ArtifactError
from meansend.learning.metrics import phi
from meansend.learning.spaces import RELATIONS, FeatureSet

CSV_COLUMNS = ("action", "relation", "phi", "phi_outcome", "n_test", "n_relation")


@dataclass(frozen=True)
class RelationPhi:
    """phi of one action and relation: of the predicted success, of the true outcome."""

    relation: str
    phi: float
    phi_outcome: float
    n_test: int
    n_relation: int  # test scenes with this relation


def relation_phi(predictions: pa.Table, features: FeatureSet, space: str, threshold: float,
                 source: str) -> list[RelationPhi]:
    """One RelationPhi per relation (RELATIONS order) from an action's test predictions."""
    chosen = predictions.filter(pc.equal(predictions.column("space"), space))
    scene_id = chosen.column("scene_id").to_numpy().astype(np.int64)
    predicted = chosen.column("probability").to_numpy() >= threshold
    outcome = chosen.column("label").to_numpy(zero_copy_only=False).astype(bool)
    rows = features.rows_of(scene_id, source)
    if not np.array_equal(features.success[rows], outcome):
        raise ArtifactError(f"{source}: labels disagree with the features' outcomes")
    relation = features.relation[rows]
    return [RelationPhi(r, phi(predicted, relation == r), phi(outcome, relation == r),
                        len(rows), int(np.sum(relation == r))) for r in RELATIONS]


def phi_csv(table: dict[str, list[RelationPhi]]) -> str:
    """CSV_COLUMNS text, action by action; phi with 6 decimals, undefined phi as empty."""
    out = io.StringIO()
    out.write(",".join(CSV_COLUMNS) + "\n")
    for action, values in table.items():
        for v in values:
            cells = ["" if not math.isfinite(x) else f"{x:.6f}" for x in (v.phi, v.phi_outcome)]
            out.write(",".join([action, v.relation, *cells, str(v.n_test), str(v.n_relation)])
                      + "\n")
    return out.getvalue()
