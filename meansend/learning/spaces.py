"""State spaces (docs/SPEC.md section 7): the feature columns a learner sees, as matrices.

`pca` is the 18 PCA values of the two objects; `1d`, `2d`, `3d` add one relational
histogram each. The relation column is ground truth, read for metrics and `correlate`
only, and never part of a state space.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from meansend.artifacts import read_table
from meansend.errors import ArtifactError

SPACES = ("pca", "1d", "2d", "3d")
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

_COLUMNS = {"pca": ("pca",), "1d": ("pca", "hist1d"), "2d": ("pca", "hist2d"),
            "3d": ("pca", "hist3d")}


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

    def dimension(self, space: str) -> int:
        """Number of columns of `space`: 18, 318, 243 or 1018 with the default bins."""
        return sum(self.blocks[c].shape[1] for c in _COLUMNS[space])

    def matrix(self, space: str, rows: np.ndarray | None = None) -> np.ndarray:
        """(n, D) float64 state-space matrix of `space` for `rows` (indices; all if None)."""
        blocks = [self.blocks[c] if rows is None else self.blocks[c][rows] for c in _COLUMNS[space]]
        return np.concatenate(blocks, axis=1)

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
        raise ArtifactError(f"{source}: duplicate scene ids")
    blocks = {}
    for name in ("pca", *HISTOGRAMS):
        column = table.column(name).combine_chunks()
        width = column.type.list_size
        values = column.flatten().to_numpy(zero_copy_only=False).astype(np.float64)
        blocks[name] = values.reshape(len(table), width)[order]
    return FeatureSet(
        scene_id=scene_id[order],
        success=table.column("success").to_numpy(zero_copy_only=False).astype(bool)[order],
        relation=np.asarray(table.column("relation").to_pylist(), dtype=object)[order],
        cog_distance=table.column("cog_distance").to_numpy().astype(np.float64)[order],
        blocks=blocks)


def read_features(path: str | Path) -> FeatureSet:
    """Read `features.parquet` (featurize's output), checked against BASE_SCHEMA and HISTOGRAMS."""
    columns = [*BASE_SCHEMA.names, *HISTOGRAMS]
    table = read_table(path, BASE_SCHEMA)
    return features_from_table(table.select([c for c in columns if c in table.column_names]),
                               str(path))
