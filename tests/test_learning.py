"""Scores, intervals, phi, the evaluate and correlate summaries, and their exact file formats."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from fixtures.synthetic_features import synthetic_features
from sklearn.metrics import brier_score_loss, roc_auc_score
from stage_scripts import load_stage, stamp

from meansend.artifacts import write_json, write_table, write_text
from meansend.config.featurize import FeaturizeConfig
from meansend.errors import ArtifactError
from meansend.features import features_schema
from meansend.learning.correlate import CSV_COLUMNS
from meansend.learning.curves import curve_csv
from meansend.learning.evaluate import (
    METRICS,
    PLOT_COLUMNS,
    action_metrics,
    read_curve_csv,
)
from meansend.learning.metrics import interval, learning_auc, n_to_fraction, phi, score
from meansend.learning.models import PREDICTIONS_SCHEMA
from meansend.learning.spaces import RELATIONS, SPACES, read_features

ROOT = Path(__file__).resolve().parents[1]


def test_scores_of_a_known_case():
    label = np.array([True, True, False, False])
    probability = np.array([0.9, 0.4, 0.6, 0.1])
    s = score(label, probability)
    assert s["accuracy"] == 0.5 and s["balanced_accuracy"] == 0.5
    assert s["roc_auc"] == pytest.approx(0.75) == roc_auc_score(label, probability)
    assert s["brier"] == pytest.approx(0.185) == pytest.approx(brier_score_loss(label, probability))
    unbalanced = score(np.array([True, False, False, False]), np.array([0.7, 0.2, 0.6, 0.1]))
    assert unbalanced["accuracy"] == 0.75
    assert unbalanced["balanced_accuracy"] == pytest.approx((1 + 2 / 3) / 2)


def test_undefined_scores_are_nan():
    one_class = score(np.array([True, True]), np.array([0.8, 0.3]))
    assert math.isnan(one_class["roc_auc"]) and one_class["accuracy"] == 0.5
    assert all(math.isnan(v) for v in score(np.zeros(0, bool), np.zeros(0)).values())


def test_interval_over_repeats_is_student_t():
    mean, low, high = interval(np.array([0.6, 0.7, 0.8]), 0.95)
    half = 4.302652729911275 * 0.1 / math.sqrt(3)
    assert mean == pytest.approx(0.7)
    assert (low, high) == (pytest.approx(0.7 - half), pytest.approx(0.7 + half))
    assert interval(np.array([0.6, 0.6]), 0.95)[1:] == (0.6, 0.6)
    assert math.isnan(interval(np.array([0.6]), 0.95)[1])


def test_learning_auc_and_n_to_90():
    sizes, accuracy = np.array([10, 32, 100]), np.array([0.5, 0.8, 0.9])
    assert learning_auc(accuracy) == pytest.approx(2.2 / 3)
    assert n_to_fraction(sizes, accuracy, 0.9 * 0.9) == 100
    assert n_to_fraction(sizes, accuracy, 0.7) == 32
    assert n_to_fraction(sizes, accuracy, 0.95) is None


def test_phi_of_a_known_table():
    # n11 = 3, n10 = 1, n01 = 2, n00 = 4: phi = (12 - 2) / sqrt(4 * 6 * 5 * 5)
    x = np.array([1, 1, 1, 1, 0, 0, 0, 0, 0, 0], bool)
    y = np.array([1, 1, 1, 0, 1, 1, 0, 0, 0, 0], bool)
    assert phi(x, y) == pytest.approx(10 / math.sqrt(600))
    assert phi(x, y) == pytest.approx(np.corrcoef(x, y)[0, 1])
    assert phi(x, x) == pytest.approx(1.0) and phi(x, ~x) == pytest.approx(-1.0)
    assert math.isnan(phi(x, np.zeros(10, bool)))


def curve_rows(spaces_accuracy: dict[str, list[list[float]]], sizes: list[int]) -> list[dict]:
    rows = []
    for space, per_size in spaces_accuracy.items():
        for n, values in zip(sizes, per_size, strict=True):
            for repeat, a in enumerate(values):
                rows.append({"n_train": n, "space": space, "repeat": repeat, "accuracy": a,
                             "balanced_accuracy": a, "roc_auc": a, "brier": 1 - a})
    return rows


def test_action_metrics_of_a_known_curve():
    rows = curve_rows({"pca": [[0.5, 0.5], [0.6, 0.6], [0.7, 0.7]],
                       "2d": [[0.6, 0.8], [0.8, 0.9], [0.9, 0.9]]}, [10, 30, 90])
    metrics = action_metrics(rows, ["pca", "2d", "3d"], 0.95)
    assert set(metrics) == {"pca", "2d", "3d"}
    assert all(set(m) == set(METRICS) for m in metrics.values())
    assert metrics["2d"]["accuracy"] == 0.9 and metrics["2d"]["accuracy_ci95"] == [0.9, 0.9]
    assert metrics["pca"]["learning_auc"] == pytest.approx(0.6)
    assert metrics["2d"]["learning_auc"] == pytest.approx((0.7 + 0.85 + 0.9) / 3)
    assert metrics["2d"]["n_to_90"] == 30 and metrics["pca"]["n_to_90"] is None  # 0.81
    assert metrics["2d"]["brier"] == pytest.approx(0.1)
    assert math.isnan(metrics["3d"]["accuracy"]) and metrics["3d"]["n_to_90"] is None


def test_curve_csv_round_trips(tmp_path):
    rows = curve_rows({"1d": [[0.25, 0.5]]}, [10])
    rows[0]["roc_auc"] = math.nan
    path = tmp_path / "curve.csv"
    write_text(path, curve_csv(rows))
    back = read_curve_csv(path)
    assert math.isnan(back[0]["roc_auc"]) and back[1]["accuracy"] == 0.5
    write_text(path, "n,space\n1,pca\n")
    with pytest.raises(ArtifactError, match="curve.csv"):
        read_curve_csv(path)


def test_features_of_featurize_schema_are_read_whatever_its_bin_counts(tmp_path):
    path = tmp_path / "features.parquet"
    write_table(path, synthetic_features("lift", 12), params={})
    features = read_features(path)
    assert [features.dimension(s) for s in SPACES] == [18, 318, 243, 1018]
    assert features.matrix("2d").dtype == np.float64
    coarse = features_schema(FeaturizeConfig(bins_1d=20, bins_2d=5, bins_3d=4))
    table = pa.table({f.name: pa.array([], f.type) for f in coarse}, schema=coarse)
    write_table(path, table, params={})
    assert read_features(path).dimension("3d") == 18 + 64
    wrong = pa.schema([f if f.name != "hist2d" else pa.field("hist2d", pa.string())
                       for f in coarse])
    write_table(path, pa.table({f.name: pa.array([], f.type) for f in wrong}, schema=wrong),
                params={})
    with pytest.raises(ArtifactError, match="features.parquet: column 'hist2d'"):
        read_features(path)


def write_action(root: Path, action: str, rows: list[dict], n: int, params: Path) -> None:
    """A curve.csv, features and test predictions for one action under `root`."""
    write_text(root / "train" / action / "curve.csv", curve_csv(rows))
    table = synthetic_features(action, n)
    write_table(root / "featurize" / action / "features.parquet", table,
                params=stamp(params, "featurize", action))
    ids = table.column("scene_id").to_pylist()
    label = table.column("success").to_pylist()
    relation = table.column("relation").to_pylist()
    # a "model" that says yes exactly on `inside`: phi(inside) is 1 wherever it is defined
    probability = [0.9 if r == "inside" else 0.1 for r in relation]
    write_table(root / "predictions" / action / "predictions.parquet", pa.table({
        "scene_id": pa.array(ids * len(SPACES), pa.int64()),
        "space": pa.array([s for s in SPACES for _ in ids]),
        "probability": pa.array(probability * len(SPACES), pa.float64()),
        "label": pa.array(label * len(SPACES), pa.bool_())}, schema=PREDICTIONS_SCHEMA),
        params=stamp(params, "train", action))


def test_evaluate_and_correlate_write_the_exact_formats(tmp_path, tiny_params):
    rows = curve_rows({s: [[0.55, 0.65], [0.7, 0.8]] for s in SPACES}, [10, 40])
    write_action(tmp_path, "lift", rows, 40, tiny_params)
    write_action(tmp_path, "take", [], 8, tiny_params)  # no curve: too few balanced scenes
    out = {k: tmp_path / "out" / v for k, v in (
        ("metrics", "metrics.json"), ("plot", "curves.csv"), ("figure", "curves.png"),
        ("phi", "phi.json"), ("csv", "phi.csv"), ("relations", "relations.png"))}
    evaluate = load_stage("evaluate")
    evaluate.run_stage(evaluate.main, evaluate.parser(), [
        "--params", str(tiny_params), "--actions", "lift", "take",
        "--curves", str(tmp_path / "train"), "--metrics", str(out["metrics"]),
        "--plot", str(out["plot"]), "--figure", str(out["figure"])])
    metrics = json.loads(out["metrics"].read_text())
    assert list(metrics) == ["lift", "take"]
    assert all(set(m) == set(SPACES) for m in metrics.values())
    assert all(set(v) == set(METRICS) for m in metrics.values() for v in m.values())
    assert metrics["lift"]["2d"]["accuracy"] == 0.75
    assert metrics["take"]["pca"] == {"accuracy": None, "accuracy_ci95": [None, None],
                                      "roc_auc": None, "brier": None, "learning_auc": None,
                                      "n_to_90": None}
    plot = out["plot"].read_text().splitlines()
    assert plot[0] == ",".join(PLOT_COLUMNS) and len(plot) == 1 + 2 * len(SPACES)
    assert out["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    correlate = load_stage("correlate")
    correlate.run_stage(correlate.main, correlate.parser(), [
        "--params", str(tiny_params), "--actions", "lift", "take",
        "--predictions", str(tmp_path / "predictions"), "--features", str(tmp_path / "featurize"),
        "--phi", str(out["phi"]), "--csv", str(out["csv"]), "--figure", str(out["relations"])])
    phis = json.loads(out["phi"].read_text())
    assert set(phis) == {"lift", "take"} and all(list(v) == sorted(RELATIONS) for v in phis.values())
    assert phis["lift"]["inside"] == 1.0
    assert all(v is None or -1 <= v <= 1 for p in phis.values() for v in p.values())
    lines = out["csv"].read_text().splitlines()
    assert lines[0] == ",".join(CSV_COLUMNS) and len(lines) == 1 + 2 * len(RELATIONS)
    assert out["relations"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_json_writes_undefined_values_as_null(tmp_path):
    path = tmp_path / "m.json"
    write_json(path, {"a": {"b": math.nan, "c": [math.nan, 0.5]}})
    assert json.loads(path.read_text()) == {"a": {"b": None, "c": [None, 0.5]}}


def test_the_dvc_plot_template_draws_the_plot_columns():
    text = (ROOT / "meansend" / "learning" / "learning_curves.vega.json").read_text()
    template = json.loads(text)
    assert template["data"] == {"values": "<DVC_METRIC_DATA>"}
    assert "<DVC_METRIC_X>" in text and "<DVC_METRIC_Y>" in text
    fields = set(re.findall(r'"field": "([a-z_]+)"', text))
    assert fields <= set(PLOT_COLUMNS) | {"rev"}


def test_evaluate_names_a_missing_curve_file(tmp_path, tiny_params, capsys):
    evaluate = load_stage("evaluate")
    with pytest.raises(SystemExit):
        evaluate.run_stage(evaluate.main, evaluate.parser(), [
            "--params", str(tiny_params), "--actions", "pull", "--curves", str(tmp_path),
            "--metrics", str(tmp_path / "m.json"), "--plot", str(tmp_path / "c.csv"),
            "--figure", str(tmp_path / "f.png")])
    assert "pull/curve.csv: no such file" in capsys.readouterr().err
