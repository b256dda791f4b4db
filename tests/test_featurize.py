"""The featurize stage: rows per kept scene, skipped scenes, determinism, Rerun boxes, errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from fixtures.synthetic_scenes import RELATIONS, synthetic_scene
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, read_table, write_table
from meansend.config.featurize import FeaturizeConfig
from meansend.errors import ArtifactError
from meansend.features import FEATURES_SCHEMA, relational_features
from meansend.features.table import featurize
from meansend.segmentation import POINTS_SCHEMA

ROOT = Path(__file__).resolve().parents[1]
TRIALS = pa.schema([pa.field("scene_id", pa.int64(), nullable=False),
                    pa.field("success", pa.bool_(), nullable=False),
                    pa.field("relation", pa.string(), nullable=False),
                    pa.field("failure", pa.string(), nullable=False),
                    pa.field("placement", pa.string(), nullable=False)])


def scenes(n: int = 5):
    """Clouds of n synthetic scenes; scene 3 has no toy points (segment dropped it)."""
    rng = np.random.default_rng(11)
    return {i: synthetic_scene(rng, RELATIONS[i % 3], 200, 120) for i in range(n)}


def write_inputs(directory: Path, clouds, params: Path | None = None,
                 unsettled: tuple[int, ...] = ()) -> tuple[Path, Path]:
    trials = pa.table({"scene_id": pa.array(list(clouds), pa.int64()),
                       "success": pa.array([i % 2 == 0 and i not in unsettled for i in clouds]),
                       "relation": pa.array([RELATIONS[i % 3] for i in clouds]),
                       "failure": pa.array(["unsettled" if i in unsettled else
                                            "none" if i % 2 == 0 else "no_effect" for i in clouds]),
                       "placement": pa.array(["random"] * len(clouds))}, schema=TRIALS)
    ids, roles, xyz = [], [], []
    for i, (a, b) in clouds.items():
        for role, cloud in (("other", a), ("toy", b if i != 3 else b[:0])):
            ids += [i] * len(cloud)
            roles += [role] * len(cloud)
            xyz.append(cloud.astype(np.float32))
    xyz = np.concatenate(xyz)
    points = pa.table({"scene_id": pa.array(ids, pa.int64()), "role": pa.array(roles),
                       "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2]}, schema=POINTS_SCHEMA)
    made = {"metadata": {ACTION_KEY: "pull"}} if params else {}
    write_table(directory / "trials.parquet", trials,
                params=stamp(params, "simulate", "pull") if params else {}, **made)
    write_table(directory / "points.parquet", points,
                params=stamp(params, "segment", "pull") if params else {}, **made)
    return directory / "trials.parquet", directory / "points.parquet"


def run(params: Path, trials: Path, points: Path, out: Path, rerun: Path, workers: int) -> None:
    stage = load_stage("featurize")
    stage.run_stage(stage.main, stage.parser(), [
        "--params", str(params), "--action", "pull", "--trials", str(trials),
        "--points", str(points), "--out", str(out), "--rerun", str(rerun),
        "--workers", str(workers)])


def test_the_features_are_byte_identical_with_one_worker_and_a_pool_of_two(tmp_path, tiny_params,
                                                                           monkeypatch):
    import meansend.parallel

    pools = []

    class Recorded(meansend.parallel.ProcessPoolExecutor):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            pools.append(kwargs["max_workers"])

    monkeypatch.setattr(meansend.parallel, "ProcessPoolExecutor", Recorded)
    monkeypatch.setattr("meansend.features.table.SCENES_PER_WORKER", 1)  # 19 scenes for 2 workers
    trials, points = write_inputs(tmp_path, scenes(20), tiny_params)
    run(tiny_params, trials, points, tmp_path / "one.parquet", tmp_path / "rerun", 1)
    assert pools == []  # in this process
    run(tiny_params, trials, points, tmp_path / "two.parquet", tmp_path / "rerun2", 2)
    assert pools == [2]  # 19 kept scenes in three chunks over a pool of two workers
    assert (tmp_path / "one.parquet").read_bytes() == (tmp_path / "two.parquet").read_bytes()
    assert read_table(tmp_path / "two.parquet", FEATURES_SCHEMA).num_rows == 19


def test_stage_writes_one_row_per_kept_scene(tmp_path, tiny_params):
    clouds = scenes()
    trials, points = write_inputs(tmp_path, clouds, tiny_params)
    run(tiny_params, trials, points, tmp_path / "one.parquet", tmp_path / "rerun", 1)
    table = read_table(tmp_path / "one.parquet", FEATURES_SCHEMA)
    assert table.schema.remove_metadata().equals(FEATURES_SCHEMA)
    assert table.column("scene_id").to_pylist() == [0, 1, 2, 4]
    assert table.column("success").to_pylist() == [True, False, True, True]
    assert table.column("relation").to_pylist() == ["inside", "ontop", "beside", "ontop"]
    row = table.slice(1, 1).to_pylist()[0]
    a, b = (c.astype(np.float32).astype(np.float64) for c in clouds[1])
    expected = relational_features(a, b, FeaturizeConfig())
    np.testing.assert_allclose(row["pca"], expected["pca"])
    np.testing.assert_allclose(row["hist2d"], expected["hist2d"], atol=1e-7)
    assert row["cog_distance"] == pytest.approx(np.linalg.norm(a.mean(0) - b.mean(0)))
    assert pq.read_schema(tmp_path / "one.parquet").metadata[b"meansend.action"] == b"pull"


def test_stage_records_pca_boxes_that_rerun_accepts(tmp_path, tiny_params):
    trials, points = write_inputs(tmp_path, scenes(2), tiny_params)
    run(tiny_params, trials, points, tmp_path / "f.parquet", tmp_path / "rerun", 1)
    files = sorted(p.name for p in (tmp_path / "rerun").iterdir())
    assert files == ["scene-0.rrd"]  # the tiny profile records one sample scene
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify",
                             str(tmp_path / "rerun" / "scene-0.rrd")],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr


def test_a_scene_unknown_to_the_trials_is_a_one_line_error(tmp_path, tiny_params, capsys):
    clouds = scenes(3)
    trials, points = write_inputs(tmp_path, clouds, tiny_params)
    short = pq.read_table(trials).slice(0, 2)
    write_table(trials, short.cast(TRIALS), params=stamp(tiny_params, "simulate", "pull"),
                metadata={ACTION_KEY: "pull"})
    with pytest.raises(SystemExit) as exit_info:
        run(tiny_params, trials, points, tmp_path / "f.parquet", tmp_path / "rerun", 1)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"error: {points}: scene 2 is not in the trials table"
    assert not (tmp_path / "f.parquet").exists()


def test_unknown_roles_and_empty_inputs(tmp_path):
    trials, points = write_inputs(tmp_path, scenes(2))
    trials, points = pq.read_table(trials), pq.read_table(points)
    roles = points.column("role").to_pylist()
    renamed = points.set_column(1, "role", pa.array(["base"] + roles[1:]))
    with pytest.raises(ArtifactError, match=r"points: unknown role 'base' \(expected other, toy\)"):
        featurize(trials, renamed, FeaturizeConfig(), workers=1)
    table, kept, _ = featurize(trials, points.slice(0, 0), FeaturizeConfig(), workers=1)
    assert table.num_rows == 0 and kept == [] and table.schema.equals(FEATURES_SCHEMA)
