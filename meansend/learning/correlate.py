"""What the classifiers learnt: phi between predicted success and each relation (Fig. 7).

On an action's test scenes, the predicted success (P(success) >= threshold, of one state
space's final model) and each relation's indicator are two binary columns; phi is their
correlation, in [-1, 1]. phi of the true outcome is given beside it, as a reference for how
much the relation decides the action in this simulation. A column that is constant on the
test scenes (a relation that never occurs, a model that always says yes) gives NaN (null).
phi's interval (phi.csv) is a percentile bootstrap over the test scenes.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from meansend.artifacts import check_probabilities, unique_ids
from meansend.errors import ArtifactError
from meansend.learning.metrics import percentile_interval, phi, resample_counts
from meansend.learning.spaces import RELATIONS, FeatureSet

CSV_COLUMNS = ("action", "relation", "phi", "phi_low", "phi_high", "phi_outcome", "n_test",
               "n_relation")


@dataclass(frozen=True)
class RelationPhi:
    """phi of one action and relation: of the predicted success, of the true outcome."""

    relation: str
    phi: float
    phi_outcome: float
    n_test: int
    n_relation: int  # test scenes with this relation
    low: float = float("nan")  # the bootstrap interval of phi
    high: float = float("nan")


def phi_replicates(x: np.ndarray, y: np.ndarray, scenes: np.ndarray) -> np.ndarray:
    """(B,) phi of two (K,) bool columns under the scene counts `scenes` (B, K) of a bootstrap;
    NaN in a replicate where a column is constant."""
    x, y = np.asarray(x, bool), np.asarray(y, bool)
    n11, n10 = scenes @ (x & y), scenes @ (x & ~y)
    n01, n00 = scenes @ (~x & y), scenes @ (~x & ~y)
    denominator = ((n11 + n10) * (n01 + n00) * (n11 + n01) * (n10 + n00)).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(denominator > 0, (n11 * n00 - n10 * n01) / np.sqrt(denominator), np.nan)


def relation_phi(predictions: pa.Table, features: FeatureSet, space: str, threshold: float,
                 source: str, *, rng: np.random.Generator | None = None, replicates: int = 1000,
                 level: float = 0.95) -> list[RelationPhi]:
    """One RelationPhi per relation (RELATIONS order) from an action's test predictions;
    with `rng`, each with its bootstrap interval (a replicate where phi is undefined makes
    the interval undefined)."""
    chosen = predictions.filter(pc.equal(predictions.column("space"), space))
    scene_id = chosen.column("scene_id").to_numpy().astype(np.int64)
    unique_ids(source, scene_id, f"scene id of space {space!r}")
    probability = chosen.column("probability").to_numpy()
    check_probabilities(source, probability, scene_id)
    predicted = probability >= threshold
    outcome = chosen.column("label").to_numpy(zero_copy_only=False).astype(bool)
    rows = features.rows_of(scene_id, source)
    if not np.array_equal(features.success[rows], outcome):
        raise ArtifactError(f"{source}: labels disagree with the features' outcomes")
    relation = features.relation[rows]
    scenes = None if rng is None else resample_counts(len(rows), replicates, rng)
    out = []
    for r in RELATIONS:
        low, high = (math.nan, math.nan) if scenes is None else percentile_interval(
            phi_replicates(predicted, relation == r, scenes), level)
        out.append(RelationPhi(r, phi(predicted, relation == r), phi(outcome, relation == r),
                               len(rows), int(np.sum(relation == r)), low, high))
    return out


def phi_csv(table: dict[str, list[RelationPhi]]) -> str:
    """CSV_COLUMNS text, action by action; phi with 6 decimals, undefined phi as empty."""
    out = io.StringIO()
    out.write(",".join(CSV_COLUMNS) + "\n")
    for action, values in table.items():
        for v in values:
            cells = ["" if not math.isfinite(x) else f"{x:.6f}"
                     for x in (v.phi, v.low, v.high, v.phi_outcome)]
            out.write(",".join([action, v.relation, *cells, str(v.n_test), str(v.n_relation)])
                      + "\n")
    return out.getvalue()
