"""State spaces (docs/SPEC.md section 8): the feature columns a learner sees, as matrices.

- `pca`: the 18 PCA values of the two objects.
- `1d`, `2d`, `3d`: the paper's extended spaces, PCA plus one relational histogram each.
- `hist1d`, `hist2d`, `hist3d`: the histogram alone, without PCA.
- `distance`: the perceived centroid distance alone (`cog_distance`, the one value the
  balancing matches on): a baseline that tells what the distance alone predicts.
- `relation`: the ground-truth relation label, one-hot in RELATIONS order: an oracle
  ceiling for what the relation alone predicts. It is read from the simulator, never
  available at prediction time, and no model of it may serve a prediction.

`COLUMNS` names each space's blocks in order; `FeatureSet.matrix(space, rows)` is the one
way a space becomes a matrix, for the curves, the final models and predict alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.artifacts import read_table
from meansend.errors import ArtifactError

SPACES = ("pca", "1d", "2d", "3d", "hist1d", "hist2d", "hist3d", "distance", "relation")
EXTENDED = ("1d", "2d", "3d")  # the paper's histogram spaces: PCA included
HISTOGRAM_ONLY = ("hist1d", "hist2d", "hist3d")
BASELINES = ("distance", "relation")
ORACLE = ("relation",)  # spaces read from ground truth: never for prediction
RELATIONS = ("inside", "ontop", "behind", "beside")

# The columns of `meansend.features.FEATURES_SCHEMA` that learning reads. The histograms'
# widths follow featurize's bin counts (params `featurize`), so they are checked for shape
# (fixed-size lists of floats) rather than width; read_table checks the others exactly.
BASE_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("success", pa.bool_(), nullable=False),
    pa.field("relation", pa.string(), nullable=False),
    pa.field("cog_distance", pa.float64(), nullable=False),
    pa.field("pca", pa.list_(pa.float64(), 18), nullable=False),
])
HISTOGRAMS = ("hist1d", "hist2d", "hist3d")

# space -> its blocks, concatenated in this order. The blocks `cog_distance` ((N, 1), metres)
# and `relation` ((N, 4) one-hot) are derived from the FeatureSet's own columns.
COLUMNS: dict[str, tuple[str, ...]] = {
    "pca": ("pca",), "1d": ("pca", "hist1d"), "2d": ("pca", "hist2d"), "3d": ("pca", "hist3d"),
    "hist1d": ("hist1d",), "hist2d": ("hist2d",), "hist3d": ("hist3d",),
    "distance": ("cog_distance",), "relation": ("relation",),
}


@dataclass(frozen=True)
class FeatureSet:
    """One action's scenes, in scene-id order.

    scene_id: (N,) int64; success: (N,) bool, the outcome of the physics; relation: (N,)
    str, ground truth; cog_distance: (N,) float64, metres between the two perceived
    centroids; blocks: column name -> (N, D) float64 (PCA values in metres and radians,
    histograms normalised to sum 1).
    """

    scene_id: np.ndarray
    success: np.ndarray
    relation: np.ndarray
    cog_distance: np.ndarray
    blocks: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.scene_id)

    def block(self, name: str, rows: np.ndarray | None = None) -> np.ndarray:
        """(n, D) float64 block `name` (a column of `blocks`, `cog_distance` or `relation`)."""
        if name == "cog_distance":
            values = self.cog_distance[:, None]
        elif name == "relation":
            values = (self.relation[:, None] == np.asarray(RELATIONS)[None, :]).astype(np.float64)
        else:
            values = self.blocks[name]
        return values if rows is None else values[rows]

    def dimension(self, space: str) -> int:
        """Number of columns of `space`: 18, 318, 243, 1018, 300, 225, 1000, 1, 4 with
        the default bins (SPACES order)."""
        return sum(1 if c == "cog_distance" else len(RELATIONS) if c == "relation"
                   else self.blocks[c].shape[1] for c in COLUMNS[space])

    def order(self, space: str) -> list[str]:
        """The column blocks of `space`'s matrix, in order, as `name[start:stop]` slices of
        the features table's columns (what a saved model records, to be checked on load)."""
        return [f"{c}[0:{self.block(c).shape[1]}]" for c in COLUMNS[space]]

    def matrix(self, space: str, rows: np.ndarray | None = None) -> np.ndarray:
        """(n, D) float64 state-space matrix of `space` for `rows` (indices; all if None)."""
        if space not in COLUMNS:
            raise ArtifactError(f"unknown state space {space!r} (known: {', '.join(SPACES)})")
        return np.concatenate([self.block(c, rows) for c in COLUMNS[space]], axis=1)

    def rows_of(self, scene_ids: np.ndarray, source: str) -> np.ndarray:
        """Row indices of `scene_ids`; an id absent from the features is an ArtifactError."""
        scene_ids = np.asarray(scene_ids, dtype=np.int64)
        if len(self) == 0:
            index, found = np.zeros(len(scene_ids), np.int64), np.zeros(len(scene_ids), bool)
        else:
            index = np.clip(np.searchsorted(self.scene_id, scene_ids), 0, len(self) - 1)
            found = self.scene_id[index] == scene_ids
        if not np.all(found):
            missing = scene_ids[~found][:3].tolist()
            raise ArtifactError(f"{source}: scene ids {missing} are not in the features")
        return index


def check_relations(source: str | Path, scene_id: Any, relation: Any) -> None:
    """Each relation one of RELATIONS; else an ArtifactError naming `source` and the first
    scene with another (the `relation` space would one-hot it as no relation at all)."""
    for scene, value in zip(scene_id, relation, strict=True):
        if value not in RELATIONS:
            raise ArtifactError(f"{source}: scene {int(scene)} has relation {value!r}, not one "
                                f"of {', '.join(RELATIONS)}")


def features_from_table(table: pa.Table, source: str = "features") -> FeatureSet:
    """A FeatureSet from a table with the BASE_SCHEMA and HISTOGRAMS columns, by scene id."""
    for name in HISTOGRAMS:
        index = table.schema.get_field_index(name)
        if index < 0:
            raise ArtifactError(f"{source}: missing column {name!r} (wrong schema)")
        kind = table.schema.field(index).type
        if not (pa.types.is_fixed_size_list(kind) and pa.types.is_floating(kind.value_type)):
            raise ArtifactError(f"{source}: column {name!r} is {kind}, expected a fixed-size "
                                "list of floats")
    scene_id = table.column("scene_id").to_numpy().astype(np.int64)
    order = np.argsort(scene_id, kind="stable")
    if len(scene_id) and np.any(np.diff(scene_id[order]) == 0):
        repeated = scene_id[order][1:][np.diff(scene_id[order]) == 0][0]
        raise ArtifactError(f"{source}: duplicate scene id {int(repeated)}")
    blocks = {}
    for name in ("pca", *HISTOGRAMS):
        column = table.column(name).combine_chunks()
        width = column.type.list_size
        values = column.flatten().to_numpy(zero_copy_only=False).astype(np.float64)
        blocks[name] = values.reshape(len(table), width)[order]
    cog_distance = table.column("cog_distance").to_numpy().astype(np.float64)[order]
    # featurize drops a scene whose clouds it cannot use, so a non-finite value here is a
    # broken file; no estimator is given one
    for name, values in (("cog_distance", cog_distance[:, None]), *blocks.items()):
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            raise ArtifactError(f"{source}: scene {int(scene_id[order][bad][0])} has non-finite "
                                f"{name} values ({int(bad.sum())} scenes in all)")
    return FeatureSet(
        scene_id=scene_id[order],
        success=table.column("success").to_numpy(zero_copy_only=False).astype(bool)[order],
        relation=np.asarray(table.column("relation").to_pylist(), dtype=object)[order],
        cog_distance=cog_distance,
        blocks=blocks)


def read_features(path: str | Path, params: Mapping[str, Any] | None = None,
                  action: str | None = None) -> FeatureSet:
    """Read `features.parquet` (featurize's output), checked against BASE_SCHEMA and HISTOGRAMS
    (and the hash of the featurize `params` that made it and its `action`, if given)."""
    columns = [*BASE_SCHEMA.names, *HISTOGRAMS]
    table = read_table(path, BASE_SCHEMA, params=params, action=action)
    features = features_from_table(table.select([c for c in columns if c in table.column_names]),
                                   str(path))
    check_relations(path, features.scene_id, features.relation)  # a user's scene has none
    return features
