"""Learning curves, estimators from config, final models, predictions and the Rerun layer."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fixtures.synthetic_features import synthetic_features
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, read_table, write_table
from meansend.errors import ConfigError
from meansend.learning.balance import SPLIT_SCHEMA, Balanced, balance
from meansend.learning.curves import (
    CURVE_COLUMNS,
    CURVE_PREDICTIONS_SCHEMA,
    FITS_PER_WORKER,
    CurveData,
    learning_curves,
    plan_fits,
    stratified_subset,
    training_sizes,
)
from meansend.learning.estimators import build_estimator, check_estimator
from meansend.learning.models import PREDICTIONS_SCHEMA
from meansend.learning.spaces import SPACES, features_from_table

ROOT = Path(__file__).resolve().parents[1]
FOREST = {"_target_": "sklearn.ensemble.RandomForestClassifier", "n_estimators": 5}


def curve_data(n: int = 120, action: str = "lift") -> CurveData:
    features = features_from_table(synthetic_features(action, n))
    split = balance(features.scene_id, features.success, features.cog_distance, action=action,
                    seed=0, test_fraction=0.25)
    rows = features.rows_of(split.scene_id, "split")
    pool, test = rows[split.split == "train"], rows[split.split == "test"]
    return CurveData({s: features.matrix(s, pool) for s in SPACES},
                     {s: features.matrix(s, test) for s in SPACES},
                     features.success[pool], features.success[test])


def test_training_sizes_are_log_spaced_and_capped_by_the_pool():
    assert training_sizes(5000, 10, 3000, 6) == [10, 31, 98, 306, 959, 3000]
    assert training_sizes(100, 10, 3000, 3) == [10, 32, 100]
    assert training_sizes(7, 10, 3000, 5) == [7]
    assert training_sizes(1, 10, 3000, 5) == []
    assert training_sizes(12, 10, 3000, 8) == [10, 11, 12]  # rounding merges repeats


def test_stratified_subsets_hold_both_outcomes_in_proportion():
    label = np.array([True] * 30 + [False] * 30)
    for seed in range(20):
        rows = stratified_subset(label, 10, np.random.default_rng(seed))
        assert len(rows) == len(set(rows.tolist())) == 10
        assert label[rows].sum() == 5
    assert label[stratified_subset(label, 2, np.random.default_rng(0))].sum() == 1


def test_every_space_trains_on_the_same_scenes_at_a_size_and_repeat():
    label = np.array([True, False] * 40)
    fits = plan_fits(label, list(SPACES), action="push", seed=0, min_size=10, max_size=3000,
                     sizes=3, repeats=2)
    assert len(fits) == 3 * 2 * len(SPACES)
    for i in range(0, len(fits), len(SPACES)):
        group = fits[i:i + len(SPACES)]
        assert [f.space for f in group] == list(SPACES)
        assert all(np.array_equal(f.rows, group[0].rows) for f in group)
        assert len({f.random_state for f in group}) == 1
    again = plan_fits(label, list(SPACES), action="push", seed=0, min_size=10, max_size=3000,
                      sizes=3, repeats=2)
    assert all(np.array_equal(a.rows, b.rows) for a, b in zip(fits, again, strict=True))
    repeats = [f.rows for f in fits if f.space == "pca" and f.n_train == 10]
    assert not np.array_equal(repeats[0], repeats[1])


def test_learning_curves_do_not_depend_on_the_number_of_workers():
    data = curve_data()
    fits = plan_fits(data.pool_label, list(SPACES), action="lift", seed=0, min_size=10,
                     max_size=3000, sizes=3, repeats=3)
    assert len(fits) >= 2 * FITS_PER_WORKER  # so that two workers are really spawned
    one = learning_curves(data, fits, FOREST, workers=1)
    two = learning_curves(data, fits, FOREST, workers=2)
    assert [(r.space, r.n_train, r.repeat, r.scores) for r in one] == \
        [(r.space, r.n_train, r.repeat, r.scores) for r in two]
    assert all(np.array_equal(a.test_probability, b.test_probability)
               for a, b in zip(one, two, strict=True))
    assert all(0 <= r.scores["accuracy"] <= 1 and 0 <= r.scores["brier"] <= 1 for r in one)


@pytest.mark.parametrize("workers", [1, 2])
def test_an_estimator_that_cannot_fit_a_training_set_is_a_config_error(workers):
    # check_estimator's 20 scenes pass: a neighbour count above a curve's 10 scenes fails
    # only at its fits, in the workers (a traceback before)
    knn = {"_target_": "sklearn.neighbors.KNeighborsClassifier", "n_neighbors": 15}
    check_estimator(knn)
    data = curve_data()
    fits = plan_fits(data.pool_label, ["pca", "1d"], action="lift", seed=0, min_size=10,
                     max_size=3000, sizes=2, repeats=FITS_PER_WORKER)
    with pytest.raises(ConfigError, match=r"^train\.estimator: 'sklearn\.neighbors\."
                                          r"KNeighborsClassifier' failed on 10 training scenes "
                                          r"of space 'pca' \(learning curve, repeat 0\): "
                                          r"Expected n_neighbors <= n_samples_fit"):
        learning_curves(data, fits, knn, workers=workers)


@pytest.mark.parametrize(("folds", "fitted"), [
    (5, r"the 12 scenes of the pool, or 2 calibration fits of about 6 of them"),
    (0, r"9 scenes of the pool \(and its probabilities of 3 more\)"),
])
def test_a_final_model_the_estimator_cannot_fit_is_a_config_error(folds, fitted):
    from meansend.config.learning import TrainConfig
    from meansend.learning.models import fit_final

    features = features_from_table(synthetic_features("lift", 40))
    pool = np.arange(12)
    train = TrainConfig(spaces=["pca"], calibration_folds=folds, estimator={
        "_target_": "sklearn.neighbors.KNeighborsClassifier", "n_neighbors": 15})
    assert features.success[pool].sum() == 2  # so 2 calibration folds, not 5
    with pytest.raises(ConfigError, match=r"^train\.estimator: 'sklearn\.neighbors\."
                                          rf"KNeighborsClassifier' failed on {fitted}, space "
                                          r"'pca' \(final model\): Expected n_neighbors <= "
                                          r"n_samples_fit"):
        fit_final(features, pool, train, action="lift", seed=0)


def test_the_estimator_comes_from_config_with_its_random_state():
    forest = build_estimator(FOREST, 7)
    assert forest.random_state == 7 and forest.n_estimators == 5
    pipeline = build_estimator({"_target_": "sklearn.pipeline.make_pipeline", "_args_": [
        {"_target_": "sklearn.preprocessing.StandardScaler"},
        {"_target_": "sklearn.linear_model.LogisticRegression"}]}, 3)
    assert pipeline.get_params()["logisticregression__random_state"] == 3
    knn = build_estimator({"_target_": "sklearn.neighbors.KNeighborsClassifier"}, 3)
    assert "random_state" not in knn.get_params()


@pytest.mark.parametrize("config, message", [
    ({"_target_": "sklearn.ensemble.NoSuchForest"}, "train.estimator: cannot build"),
    ({"_target_": "sklearn.ensemble.RandomForestClassifier", "trees": 3}, "trees"),
    ({"_target_": "sklearn.linear_model.LinearRegression"}, "is not a classifier"),
    ({"_target_": "sklearn.svm.SVC"}, "gives no probabilities"),
])
def test_a_bad_estimator_is_a_config_error_naming_the_key(config, message):
    with pytest.raises(ConfigError, match=message):
        build_estimator(config, 0)


@pytest.mark.parametrize("setting, message", [
    ({"n_estimators": -5}, r"^train\.estimator\.n_estimators: The 'n_estimators' parameter"),
    ({"max_depth": "deep"}, r"^train\.estimator\.max_depth: .*Got 'deep' instead"),
])
def test_a_setting_refused_only_when_fitting_is_a_config_error_before_any_fit(setting, message):
    config = {"_target_": "sklearn.ensemble.RandomForestClassifier", **setting}
    build_estimator(config, 0)  # scikit-learn builds it
    with pytest.raises(ConfigError, match=message):
        check_estimator(config)
    check_estimator(FOREST)
    check_estimator({"_target_": "sklearn.neighbors.KNeighborsClassifier"})


def test_params_refuses_an_estimator_setting_in_one_line(tmp_path, capsys, monkeypatch):
    from meansend.cli import main

    monkeypatch.chdir(ROOT)
    with pytest.raises(SystemExit) as done:
        main(["params", "--out", str(tmp_path / "p.yaml"), "train.estimator.n_estimators=-5"])
    assert done.value.code == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "error: train.estimator.n_estimators: The 'n_estimators' parameter of "
        "RandomForestClassifier must be an int in the range [1, inf). Got -5 instead."]
    assert not (tmp_path / "p.yaml").exists()


def run_train(tmp_path: Path, params: Path, split: Balanced, features_path: Path):
    split_path = tmp_path / "split.parquet"
    write_table(split_path, split.table(), params=stamp(params, "balance", "lift"),
                metadata={ACTION_KEY: "lift"})
    out = {"curve": tmp_path / "curve.csv",
           "curve-predictions": tmp_path / "curve_predictions.parquet",
           "models": tmp_path / "models",
           "calibration": tmp_path / "calibration.json",
           "predictions": tmp_path / "predictions.parquet", "rerun": tmp_path / "rerun"}
    stage = load_stage("train")
    stage.run_stage(stage.main, stage.parser(), [
        "--params", str(params), "--action", "lift", "--features", str(features_path),
        "--split", str(split_path), "--workers", "1",
        *[a for k, v in out.items() for a in (f"--{k}", str(v))]])
    return out


def test_train_stage_writes_curves_models_predictions_and_recordings(tmp_path, tiny_params):
    table = synthetic_features("lift", 60)
    features_path = tmp_path / "features.parquet"
    write_table(features_path, table, params=stamp(tiny_params, "featurize", "lift"),
                metadata={ACTION_KEY: "lift"})
    features = features_from_table(table)
    split = balance(features.scene_id, features.success, features.cog_distance, action="lift",
                    seed=0, test_fraction=0.25, unseen=features.scene_id % 4 == 0)
    out = run_train(tmp_path, tiny_params, split, features_path)
    header, *lines = out["curve"].read_text().splitlines()
    assert tuple(header.split(",")) == CURVE_COLUMNS and lines
    curve = read_table(out["curve-predictions"], CURVE_PREDICTIONS_SCHEMA)
    parts = dict(zip(split.scene_id.tolist(), split.split.tolist(), strict=True))
    seen = {p: {i for i, q in parts.items() if q == p} for p in ("train", "test", "unseen")}
    part_of = curve.column("part").to_pylist()
    ids = curve.column("scene_id").to_pylist()
    assert {i for i, p in zip(ids, part_of, strict=True) if p == "test"} == seen["test"]
    assert {i for i, p in zip(ids, part_of, strict=True) if p == "unseen"} == seen["unseen"]
    assert len(seen["unseen"]) > 0
    card = json.loads((out["models"] / "card.json").read_text())
    manifest = card["spaces"]
    assert set(manifest) == set(SPACES)
    assert all(m["fitted"] and (out["models"] / m["file"]).is_file() for m in manifest.values())
    assert manifest["3d"]["n_features"] == 1018
    assert manifest["3d"]["order"] == ["pca[0:18]", "hist3d[0:1000]"]
    assert card["default_space"] in SPACES
    calibration = json.loads(out["calibration"].read_text())
    assert set(calibration["spaces"]) == set(SPACES)
    assert all(0 <= v["brier_after"] <= 1 and 0 <= v["ece_after"] <= 1
               for v in calibration["spaces"].values())
    predictions = read_table(out["predictions"], PREDICTIONS_SCHEMA)
    n_test = int((split.split == "test").sum())
    assert len(predictions) == n_test * len(SPACES)
    probability = np.array(predictions.column("probability").to_pylist())
    assert np.all((probability >= 0) & (probability <= 1))
    test_ids = set(split.scene_id[split.split == "test"].tolist())
    assert set(predictions.column("scene_id").to_pylist()) == test_ids
    recording = out["rerun"] / "scene-0.rrd"
    assert recording.is_file()
    rerun = shutil.which("rerun", path=str(ROOT / ".venv" / "bin")) or shutil.which("rerun")
    if rerun:
        subprocess.run([rerun, "rrd", "verify", str(recording)], check=True, capture_output=True)
        printed = subprocess.run([rerun, "rrd", "print", str(recording)], check=True,
                                 capture_output=True, text=True).stdout
        assert "meansend/lift/scene-0" in printed
        assert all(f"/scene/prediction/{s} - data columns: [Scalars" in printed for s in SPACES)


def test_train_stage_handles_an_empty_split(tmp_path, tiny_params):
    table = synthetic_features("lift", 20)
    features_path = tmp_path / "features.parquet"
    write_table(features_path, table, params=stamp(tiny_params, "featurize", "lift"),
                metadata={ACTION_KEY: "lift"})
    empty = Balanced(np.zeros(0, np.int64), np.zeros(0, str), {})
    out = run_train(tmp_path, tiny_params, empty, features_path)
    assert out["curve"].read_text().splitlines() == [",".join(CURVE_COLUMNS)]
    card = json.loads((out["models"] / "card.json").read_text())
    assert not any(m["fitted"] for m in card["spaces"].values())
    assert card["default_space"] is None
    assert len(read_table(out["predictions"], PREDICTIONS_SCHEMA)) == 0
    assert len(read_table(out["curve-predictions"], CURVE_PREDICTIONS_SCHEMA)) == 0
    assert (out["rerun"] / "scene-0.rrd").is_file()
    assert read_table(tmp_path / "split.parquet", SPLIT_SCHEMA).num_rows == 0
