"""The `featurize` stage's library: point clouds per scene in, one features row per scene out.

Scenes fan out over worker processes (`meansend.parallel.map_chunks`); each row is a pure
function of its scene's clouds, so the table is the same whatever the number of workers.
"""

from __future__ import annotations

import functools
import logging
import os
from dataclasses import dataclass

import numba
import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from meansend.artifacts import unique_ids
from meansend.config.featurize import FeaturizeConfig
from meansend.errors import ArtifactError
from meansend.features import features_schema, relational_features
from meansend.parallel import map_chunks, pool_size

log = logging.getLogger("featurize")

ROLES = ("other", "toy")
# A spawned worker must import and load the compiled kernels first, and in this
# process the kernels already run on every core: only many scenes per worker repay a pool.
SCENES_PER_WORKER = 64
TRIALS_COLUMNS = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("success", pa.bool_(), nullable=False),
    pa.field("relation", pa.string(), nullable=False),
    pa.field("failure", pa.string(), nullable=False),
])
"""The columns of `meansend.simulate.TRIALS_SCHEMA` that featurize reads."""
# The failure kind of a scene that never came to rest (`meansend.simulate.UNSETTLED`, not
# imported: simulate brings pybullet): the arm did not act, so its "failure" is no outcome of
# the action, and featurize drops the scene with this reason instead of learning it.
UNSETTLED = "unsettled"
UNSETTLED_REASON = "unsettled: the scene never came to rest, so the action was not tried"

# How features.parquet is stored (pyarrow's Parquet writer options): the floats with their
# bytes split into streams of like bytes (exponents together, mantissas apart), which zstd
# packs to about half of what the dictionary it would otherwise try does; values unchanged.
FEATURES_OPTIONS = {"use_dictionary": ["scene_id", "success", "relation"],
                    "column_encoding": {name: "BYTE_STREAM_SPLIT" for name in (
                        "cog_distance", "pca.list.element", "hist1d.list.element",
                        "hist2d.list.element", "hist3d.list.element")}}


@dataclass(frozen=True)
class SceneClouds:
    """One scene's two clouds: other (object A) and toy (object B), (N, 3) float64, metres,
    robot frame."""

    scene_id: int
    other: np.ndarray
    toy: np.ndarray


def scene_clouds(points: pa.Table, source: str) -> tuple[list[SceneClouds], list[int]]:
    """Group POINTS_SCHEMA rows by scene; (scenes with both roles, ids of scenes missing one).

    Both lists are in ascending scene id. `source` names the file in errors.
    """
    ids = points.column("scene_id").to_numpy()
    if not len(ids):
        return [], []
    role = points.column("role")
    unknown = sorted(set(pc.unique(role).to_pylist()) - set(ROLES))
    if unknown:
        raise ArtifactError(f"{source}: unknown role {unknown[0]!r} (expected other, toy)")
    # the roles compared in Arrow, not as a million Python strings
    toy = pc.equal(role, "toy").to_numpy(zero_copy_only=False)
    xyz = np.stack([points.column(c).to_numpy().astype(np.float64) for c in "xyz"], axis=1)
    order = np.argsort(ids, kind="stable")
    scene_ids, starts = np.unique(ids[order], return_index=True)
    scenes, missing = [], []
    for scene_id, rows in zip(scene_ids, np.split(order, starts[1:]), strict=True):
        is_toy = toy[rows]
        clouds = {"other": xyz[rows[~is_toy]], "toy": xyz[rows[is_toy]]}
        if all(len(c) for c in clouds.values()):
            scenes.append(SceneClouds(int(scene_id), clouds["other"], clouds["toy"]))
        else:
            missing.append(int(scene_id))
    return scenes, missing


def unusable_clouds(scenes: list[SceneClouds]) -> tuple[list[SceneClouds], dict[int, str]]:
    """The scenes whose clouds are all finite, and the reason each other one is dropped
    (naming the role), as segment records the objects it drops."""
    kept, dropped = [], {}
    for scene in scenes:
        reasons = [f"{role}: {int((~np.isfinite(cloud).all(axis=1)).sum())} non-finite points"
                   for role, cloud in (("other", scene.other), ("toy", scene.toy))
                   if not np.isfinite(cloud).all()]
        if reasons:
            dropped[scene.scene_id] = "; ".join(reasons)
        else:
            kept.append(scene)
    return kept, dropped


def featurize(trials: pa.Table, points: pa.Table, config: FeaturizeConfig, *, workers: int,
              points_source: str = "points", trials_source: str = "trials"
              ) -> tuple[pa.Table, list[SceneClouds], dict[int, str]]:
    """The features table (`features_schema(config)`, ascending scene id), its scenes, and
    the scenes dropped, with the reason (scene id -> reason): unusable points, or unsettled.

    trials: TRIALS_COLUMNS at least; points: POINTS_SCHEMA. A scene of `points` unknown to
    `trials`, or a scene id twice in `trials`, is an ArtifactError; a scene with one role
    missing is skipped (and logged); one with non-finite points, or one that never settled
    (`UNSETTLED`), is dropped with its reason.
    """
    scenes, missing = scene_clouds(points, points_source)
    scenes, unusable = unusable_clouds(scenes)
    for scene_id, reason in unusable.items():
        log.warning("%s: scene %d dropped: %s", points_source, scene_id, reason)
    trial_ids = trials.column("scene_id").to_numpy()
    unique_ids(trials_source, trial_ids)
    index = {int(s): i for i, s in enumerate(trial_ids)}
    strays = [s for s in sorted([*(s.scene_id for s in scenes), *unusable, *missing])
              if s not in index]
    if strays:
        raise ArtifactError(f"{points_source}: scene {strays[0]} is not in the trials table")
    # every unsettled trial is recorded so, whatever else segment or the points say of it
    unsettled = sorted(int(trial_ids[i]) for i, failure in
                       enumerate(trials.column("failure").to_pylist()) if failure == UNSETTLED)
    if unsettled:
        log.warning("%s: %d scenes dropped: %s (scene %d first)", trials_source, len(unsettled),
                    UNSETTLED_REASON, unsettled[0])
        unusable = dict(sorted({**unusable, **dict.fromkeys(unsettled, UNSETTLED_REASON)}.items()))
        scenes = [s for s in scenes if s.scene_id not in unusable]
        missing = [s for s in missing if s not in unusable]
    absent = len(index) - len(scenes) - len(missing) - len(unusable)
    if missing or absent or unusable:
        log.info("skipped %d trials: %d without points (dropped by segment), %d with one "
                 "object's points missing, %d with non-finite points or unsettled",
                 absent + len(missing) + len(unusable), absent, len(missing), len(unusable))
    workers = pool_size(workers, len(scenes), SCENES_PER_WORKER)
    threads = max(1, (os.cpu_count() or 1) // workers)
    rows = map_chunks(functools.partial(_featurize_chunk, config=config, threads=threads), scenes,
                      workers=workers, desc="featurize")
    rows_of = [index[s.scene_id] for s in scenes]
    success = trials.column("success").to_numpy(zero_copy_only=False)[rows_of]
    relation = trials.column("relation").to_pylist()
    schema = features_schema(config)
    columns = {
        "scene_id": pa.array([s.scene_id for s in scenes], pa.int64()),
        "success": pa.array(success.astype(bool), pa.bool_()),
        "relation": pa.array([relation[i] for i in rows_of], pa.string()),
        "cog_distance": pa.array([r["cog_distance"] for r in rows], pa.float64()),
    }
    for name in ("pca", "hist1d", "hist2d", "hist3d"):
        field = schema.field(name)
        flat = np.concatenate([r[name] for r in rows]) if rows else np.empty(0)
        values = pa.array(flat.astype(field.type.value_type.to_pandas_dtype()))
        columns[name] = pa.FixedSizeListArray.from_arrays(values, field.type.list_size)
    return pa.Table.from_pydict(columns, schema=schema), scenes, unusable


def _featurize_chunk(scenes: list[SceneClouds], *, config: FeaturizeConfig,
                     threads: int) -> list[dict]:
    """Features of a chunk of scenes (top level: runs in worker processes)."""
    # with one worker per core, numba's own threads would only oversubscribe the cores
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    out = []
    for scene in scenes:
        features = relational_features(scene.other, scene.toy, config)
        pca = features["pca"]
        features["cog_distance"] = float(np.linalg.norm(pca[9:12] - pca[0:3]))
        out.append(features)
    return out
