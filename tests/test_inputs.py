"""Readers check what writers stamp, and each input a stage once took unchecked is checked.

A foreign or stale Parquet file, a file made with other params, a split label that is
neither train nor test, a scene id twice, non-finite features: each is one ArtifactError
line naming the file. Non-finite points in featurize drop the scene, with its reason
(scene and role), recorded in the features file. A write the filesystem refuses is one line
naming the path, and the previous file stays.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from fixtures.synthetic_features import synthetic_features
from stage_scripts import load_stage, stamp

from meansend.artifacts import (
    ACTION_KEY,
    PARAMS_KEY,
    VERSION_KEY,
    atomic_dir,
    iter_batches,
    read_table,
    write_table,
    write_text,
)
from meansend.errors import ArtifactError
from meansend.learning.balance import SPLIT_SCHEMA, read_split
from meansend.learning.spaces import read_features

SCHEMA = pa.schema([pa.field("scene_id", pa.int64(), nullable=False)])


def _one_line(info: pytest.ExceptionInfo, *parts: str) -> str:
    text = str(info.value)
    assert "\n" not in text
    for part in parts:
        assert part in text, text
    return text


def test_a_foreign_parquet_file_is_refused(tmp_path):
    path = tmp_path / "trials.parquet"
    pq.write_table(pa.table({"scene_id": pa.array([0, 1], pa.int64())}), path)
    with pytest.raises(ArtifactError) as info:
        read_table(path, SCHEMA)
    _one_line(info, str(path), "not a meansend artifact")
    with pytest.raises(ArtifactError) as info:
        list(iter_batches(path, SCHEMA))
    _one_line(info, str(path), "not a meansend artifact")


def test_a_stale_schema_version_is_refused(tmp_path):
    path = tmp_path / "trials.parquet"
    table = pa.table({"scene_id": pa.array([0], pa.int64())})
    pq.write_table(table.replace_schema_metadata({VERSION_KEY: "0", PARAMS_KEY: "x"}), path)
    with pytest.raises(ArtifactError) as info:
        read_table(path, SCHEMA)
    _one_line(info, str(path), "schema version 0", "stale")


def test_a_file_made_with_other_params_is_refused(tmp_path):
    path = tmp_path / "features.parquet"
    write_table(path, pa.table({"scene_id": pa.array([0], pa.int64())}), params={"seed": 1})
    assert read_table(path, SCHEMA, params={"seed": 1}).num_rows == 1
    with pytest.raises(ArtifactError) as info:
        read_table(path, SCHEMA, params={"seed": 2})
    _one_line(info, str(path), "made with other params")


def test_a_file_made_for_another_action_is_refused(tmp_path):
    path = tmp_path / "features.parquet"
    write_table(path, pa.table({"scene_id": pa.array([0], pa.int64())}), params={},
                metadata={ACTION_KEY: "pour"})
    assert read_table(path, SCHEMA, action="pour").num_rows == 1
    assert read_table(path, SCHEMA).num_rows == 1  # a reader that names no action
    with pytest.raises(ArtifactError) as info:
        read_table(path, SCHEMA, action="lift")
    _one_line(info, str(path), "made for action 'pour', not 'lift'")
    with pytest.raises(ArtifactError) as info:
        list(iter_batches(path, SCHEMA, action="lift"))
    _one_line(info, str(path), "another action's artifact")


@pytest.mark.parametrize(("made_for", "params", "message"), [
    # features made under other featurize params than params.yaml's
    ("lift", {"featurize": "other"}, "made with other params"),
    # pour's features given to lift's balance, all else right
    ("pour", None, "made for action 'pour', not 'lift' (another action's artifact)"),
])
def test_a_stage_refuses_a_foreign_input(tmp_path, tiny_params, capsys, made_for, params, message):
    features = tmp_path / "features.parquet"
    write_table(features, synthetic_features("lift", 40),
                params=params or stamp(tiny_params, "featurize", made_for),
                metadata={ACTION_KEY: made_for})
    stage = load_stage("balance")
    with pytest.raises(SystemExit) as exit_info:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(tiny_params), "--action", "lift", "--features", str(features),
            "--trials", str(tmp_path / "trials.parquet"),
            "--out", str(tmp_path / "split.parquet"), "--report", str(tmp_path / "b.json")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {features}: ") and message in err[0], err
    assert not (tmp_path / "split.parquet").exists()


def test_a_split_label_other_than_train_or_test_is_an_error(tmp_path):
    path = tmp_path / "split.parquet"
    table = pa.table({"scene_id": pa.array([0, 1, 2], pa.int64()),
                      "split": pa.array(["train", "test", "validation"])}, schema=SPLIT_SCHEMA)
    write_table(path, table, params={})
    with pytest.raises(ArtifactError) as info:
        read_split(path)
    _one_line(info, str(path), "scene 2", "'validation'")


def test_duplicate_scene_ids_are_an_error_naming_the_file(tmp_path):
    path = tmp_path / "split.parquet"
    write_table(path, pa.table({"scene_id": pa.array([0, 1, 1], pa.int64()),
                                "split": pa.array(["train", "test", "test"])}, schema=SPLIT_SCHEMA),
                params={})
    with pytest.raises(ArtifactError) as info:
        read_split(path)
    _one_line(info, str(path), "duplicate scene id 1")
    features = synthetic_features("lift", 6)
    ids = features.column("scene_id").to_pylist()
    ids[4] = ids[2]
    features = features.set_column(0, "scene_id", pa.array(ids, pa.int64()))
    path = tmp_path / "features.parquet"
    write_table(path, features, params={})
    with pytest.raises(ArtifactError) as info:
        read_features(path)
    _one_line(info, str(path), f"duplicate scene id {ids[2]}")


@pytest.mark.parametrize("column", ["pca", "hist3d", "cog_distance"])
def test_non_finite_features_reach_no_estimator(tmp_path, column):
    table = synthetic_features("lift", 8)
    index = table.schema.get_field_index(column)
    values = table.column(column).to_pylist()
    if isinstance(values[5], list):
        values[5] = [float("nan"), *values[5][1:]]
    else:
        values[5] = float("inf")
    table = table.set_column(index, column, pa.array(values, table.schema.field(column).type))
    path = tmp_path / "features.parquet"
    write_table(path, table, params={})
    with pytest.raises(ArtifactError) as info:
        read_features(path)
    scene = table.column("scene_id")[5].as_py()
    _one_line(info, str(path), f"scene {scene}", column)


def test_nan_points_drop_the_scene_with_its_reason(tmp_path, tiny_params):
    from test_featurize import run as featurize_run
    from test_featurize import scenes, write_inputs

    clouds = scenes(4)
    other, toy = clouds[1]
    toy = toy.copy()
    toy[:7] = np.nan
    clouds[1] = (other, toy)
    trials, points = write_inputs(tmp_path, clouds, tiny_params)
    out = tmp_path / "features.parquet"
    featurize_run(tiny_params, trials, points, out, tmp_path / "rerun", 1)
    kept = read_table(out, pa.schema([pa.field("scene_id", pa.int64())]))
    assert kept.column("scene_id").to_pylist() == [0, 2]  # 3 has no toy points, 1 has NaNs
    dropped = json.loads(pq.read_schema(out).metadata[b"meansend.dropped"])
    assert dropped == {"1": "toy: 7 non-finite points"}


def test_a_scene_that_never_settled_is_dropped_with_its_reason_not_learned(tmp_path, tiny_params):
    from test_featurize import run as featurize_run
    from test_featurize import scenes, write_inputs

    from meansend import simulate
    from meansend.features import table

    assert table.UNSETTLED == simulate.UNSETTLED  # featurize does not import simulate
    clouds = scenes(6)
    other, toy = clouds[5]
    clouds[5] = (other, np.vstack([toy, [[np.nan, 0.0, 0.0]]]))  # and a NaN point
    trials, points = write_inputs(tmp_path, clouds, tiny_params, unsettled=(2, 3, 4, 5))
    out = tmp_path / "features.parquet"
    featurize_run(tiny_params, trials, points, out, tmp_path / "rerun", 1)
    kept = read_table(out, pa.schema([pa.field("scene_id", pa.int64())]))
    assert kept.column("scene_id").to_pylist() == [0, 1]
    # recorded as unsettled whatever else holds: 3 has no toy points, 5 a NaN point
    dropped = json.loads(pq.read_schema(out).metadata[b"meansend.dropped"])
    assert dropped == dict.fromkeys(["2", "3", "4", "5"], table.UNSETTLED_REASON)


def test_duplicate_trials_are_an_error_in_featurize(tmp_path, tiny_params, capsys):
    from test_featurize import TRIALS, scenes, write_inputs
    from test_featurize import run as featurize_run

    trials, points = write_inputs(tmp_path, scenes(3), tiny_params)
    table = pq.read_table(trials)
    doubled = pa.concat_tables([table, table.slice(1, 1)]).cast(TRIALS)
    write_table(trials, doubled, params=stamp(tiny_params, "simulate", "pull"), metadata={ACTION_KEY: "pull"})
    with pytest.raises(SystemExit) as exit_info:
        featurize_run(tiny_params, trials, points, tmp_path / "f.parquet", tmp_path / "rerun", 1)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {trials}: duplicate scene id 1"]


def test_a_refused_write_is_one_line_naming_the_path(tmp_path):
    blocker = tmp_path / "data"
    blocker.write_text("a file where a folder should be")
    target = blocker / "simulate" / "trials.parquet"
    with pytest.raises(ArtifactError) as info:
        write_table(target, pa.table({"scene_id": pa.array([0], pa.int64())}), params={})
    _one_line(info, str(target), "cannot write")
    # the rename refused (a folder in the way): the temporary file goes, nothing else changes
    folder = tmp_path / "report.json"
    folder.mkdir()
    with pytest.raises(ArtifactError) as info:
        write_text(folder, "{}")
    _one_line(info, str(folder), "cannot write")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "report.json"]


def test_a_folder_is_replaced_whole_or_not_at_all(tmp_path):
    folder = tmp_path / "models"
    with atomic_dir(folder) as tmp:
        (tmp / "pca.joblib").write_text("old")
        (tmp / "3d.joblib").write_text("old")
    with atomic_dir(folder) as tmp:
        (tmp / "pca.joblib").write_text("new")
    assert sorted(p.name for p in folder.iterdir()) == ["pca.joblib"]  # no stale 3d model
    with pytest.raises(RuntimeError), atomic_dir(folder) as tmp:
        (tmp / "pca.joblib").write_text("half")
        raise RuntimeError("the stage failed")
    assert (folder / "pca.joblib").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["models"]


@pytest.mark.parametrize("refused", [1, 2])  # moving the old folder aside, moving the new in
def test_a_refused_folder_rename_keeps_the_old_folder_and_leaves_nothing(tmp_path, monkeypatch,
                                                                       refused):
    import os

    folder = tmp_path / "models"
    with atomic_dir(folder) as tmp:
        (tmp / "pca.skops").write_text("old")
    calls, replace = [], os.replace

    def flaky(src, dst):
        calls.append(src)
        if len(calls) == refused:
            raise PermissionError(13, "Permission denied")
        return replace(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(ArtifactError) as info, atomic_dir(folder) as tmp:
        (tmp / "pca.skops").write_text("new")
    _one_line(info, str(folder), "cannot write (Permission denied)")
    assert (folder / "pca.skops").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["models"]


def test_writes_together_replace_their_targets_all_at_the_end_or_none(tmp_path):
    from meansend.artifacts import written_together

    a, b, folder = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "models"
    for path in (a, b):
        path.write_text("earlier")
    with pytest.raises(RuntimeError), written_together():
        write_text(a, "this run")
        assert a.read_text() == "earlier"  # not yet: at the end of the block
        with atomic_dir(folder) as tmp:
            write_text(tmp / "card.json", "this run")
        raise RuntimeError("the stage failed after its first outputs")
    assert a.read_text() == b.read_text() == "earlier" and not folder.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]  # no temporary
    with written_together():
        write_text(a, "this run")
        with atomic_dir(folder) as tmp:
            write_text(tmp / "card.json", "this run")  # inside a folder written together
        write_text(b, "this run")
    assert a.read_text() == b.read_text() == (folder / "card.json").read_text() == "this run"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json", "models"]


@pytest.mark.parametrize("stop", [PermissionError(13, "Permission denied"), KeyboardInterrupt()])
@pytest.mark.parametrize("refused", [1, 2, 3, 4, 5, 6])  # each rename at the end, in turn
def test_a_rename_refused_or_interrupted_at_the_end_puts_back_every_earlier_one(
        tmp_path, monkeypatch, stop, refused):
    import os

    from meansend.artifacts import written_together

    a, b, folder = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "models"
    write_text(a, "earlier")
    with atomic_dir(folder) as tmp:
        write_text(tmp / "card.json", "earlier")
    calls, replace = [], os.replace

    def flaky(src, dst):
        calls.append(src)
        if len(calls) == refused:
            raise stop
        return replace(src, dst)

    expected = ArtifactError if isinstance(stop, OSError) else KeyboardInterrupt
    with pytest.raises(expected) as info, written_together():
        write_text(a, "this run")
        with atomic_dir(folder) as tmp:
            write_text(tmp / "card.json", "this run")
        write_text(b, "this run")  # a new file
        monkeypatch.setattr(os, "replace", flaky)  # the renames at the end of the block
    monkeypatch.setattr(os, "replace", replace)
    assert len(calls) >= refused
    if expected is ArtifactError:  # the target named as the stage names it, not a temporary
        assert re.fullmatch(rf"{tmp_path}/(a\.json|models/card\.json|models|b\.json): cannot "
                            r"write \(Permission denied\)", str(info.value)), info.value
    assert a.read_text() == "earlier" and (folder / "card.json").read_text() == "earlier"
    assert not b.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "models"]  # nothing aside
    assert [p.name for p in folder.iterdir()] == ["card.json"]


def test_a_folder_that_failed_and_was_caught_leaves_nothing_to_rename(tmp_path):
    from meansend.artifacts import written_together

    with written_together():
        with pytest.raises(RuntimeError), atomic_dir(tmp_path / "layer") as tmp:
            write_text(tmp / "scene-0.rrd", "half of a layer")
            raise RuntimeError("the layer failed, and its caller goes on")
        write_text(tmp_path / "report.json", "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_a_stage_that_fails_after_its_first_output_keeps_every_earlier_one(tmp_path, tiny_params,
                                                                         capsys):
    from test_featurize import run as featurize_run
    from test_featurize import scenes, write_inputs

    trials, points = write_inputs(tmp_path, scenes(4), tiny_params)
    out = tmp_path / "features.parquet"
    out.write_bytes(b"the previous run's features")
    blocker = tmp_path / "rerun"
    blocker.write_text("a file where the Rerun layers' folder goes")
    # featurize writes features.parquet, then its Rerun layer, which cannot be made
    with pytest.raises(SystemExit) as exit_info:
        featurize_run(tiny_params, trials, points, out, blocker / "featurize", 1)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {blocker / 'featurize'}: cannot write (File exists)"], err
    assert out.read_bytes() == b"the previous run's features"  # replaced before: a mix of runs
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "features.parquet", "points.parquet", "rerun", "trials.parquet"]  # no temporary file


def test_a_rerun_layer_that_cannot_be_written_is_one_line(tmp_path):
    from meansend.recording import rerun_layer

    (tmp_path / "rerun").write_text("a file where the layer's folder goes")
    with pytest.raises(ArtifactError) as info, rerun_layer(tmp_path / "rerun" / "lift"):
        pass
    _one_line(info, str(tmp_path / "rerun" / "lift"), "cannot write")


@pytest.mark.parametrize("stop", [KeyboardInterrupt, RuntimeError])
def test_an_interrupted_rerun_layer_keeps_the_earlier_one(tmp_path, stop):
    from meansend.recording import recording_path, rerun_layer

    layer = tmp_path / "rerun" / "segment" / "lift"
    layer.mkdir(parents=True)
    for scene in (0, 5):
        recording_path(layer, scene).write_text(f"earlier {scene}")
    with pytest.raises(stop), rerun_layer(layer) as tmp:
        recording_path(tmp, 0).write_text("half of this run")
        raise stop
    assert {p.name: p.read_text() for p in layer.iterdir()} == {
        "scene-0.rrd": "earlier 0", "scene-5.rrd": "earlier 5"}
    assert [p.name for p in layer.parent.iterdir()] == ["lift"]  # no temporary folder left
    with rerun_layer(layer) as tmp:
        recording_path(tmp, 0).write_text("this run")
    assert {p.name: p.read_text() for p in layer.iterdir()} == {"scene-0.rrd": "this run"}


def test_an_unknown_relation_in_features_is_refused(tmp_path):
    # the oracle space one-hot encoded it as no relation at all
    table = synthetic_features("lift", 6)
    relation = table.column("relation").to_pylist()
    relation[3] = "sideways"
    table = table.set_column(table.schema.get_field_index("relation"), "relation",
                             pa.array(relation, pa.string()))
    path = tmp_path / "features.parquet"
    write_table(path, table, params={})
    with pytest.raises(ArtifactError) as info:
        read_features(path)
    scene = table.column("scene_id")[3].as_py()
    _one_line(info, str(path), f"scene {scene} has relation 'sideways', not one of inside")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 1.7, -0.1])
def test_a_probability_outside_zero_one_is_refused_by_evaluate_and_correlate(tmp_path, bad):
    from meansend.learning.correlate import relation_phi
    from meansend.learning.curves import CURVE_PREDICTIONS_SCHEMA
    from meansend.learning.evaluate import read_curve_predictions
    from meansend.learning.models import PREDICTIONS_SCHEMA
    from meansend.learning.spaces import features_from_table

    features = features_from_table(synthetic_features("lift", 6))
    ids = features.scene_id[:3].tolist()
    label = features.success[:3].tolist()
    path = tmp_path / "curve_predictions.parquet"
    write_table(path, pa.table({
        "n_train": [10] * 3, "space": ["pca"] * 3, "repeat": [0] * 3, "part": ["test"] * 3,
        "scene_id": ids, "probability": [0.2, bad, 0.5], "label": label},
        schema=CURVE_PREDICTIONS_SCHEMA), params={})
    with pytest.raises(ArtifactError) as info:
        read_curve_predictions(path, ["pca"])
    _one_line(info, str(path), f"scene {ids[1]} has probability {bad}, not in [0, 1]")
    predictions = pa.table({"scene_id": ids, "space": ["1d"] * 3, "probability": [0.2, bad, 0.5],
                            "label": label}, schema=PREDICTIONS_SCHEMA)
    with pytest.raises(ArtifactError) as info:
        relation_phi(predictions, features, "1d", 0.5, "predictions.parquet")
    _one_line(info, "predictions.parquet", f"scene {ids[1]} has probability {bad}")
    doubled = pa.table({"scene_id": [ids[0], ids[1], ids[1]], "space": ["1d"] * 3,
                        "probability": [0.2, 0.3, 0.3], "label": [label[0], label[1], label[1]]},
                       schema=PREDICTIONS_SCHEMA)
    with pytest.raises(ArtifactError) as info:
        relation_phi(doubled, features, "1d", 0.5, "predictions.parquet")
    _one_line(info, "predictions.parquet", f"duplicate scene id of space '1d' {ids[1]}")
