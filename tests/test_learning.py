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

from meansend.artifacts import ACTION_KEY, write_json, write_table
from meansend.config.featurize import FeaturizeConfig
from meansend.errors import ArtifactError
from meansend.features import features_schema
from meansend.learning.correlate import CSV_COLUMNS
from meansend.learning.evaluate import PLOT_COLUMNS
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


def test_features_of_featurize_schema_are_read_whatever_its_bin_counts(tmp_path):
    path = tmp_path / "features.parquet"
    write_table(path, synthetic_features("lift", 12), params={})
    features = read_features(path)
    assert [features.dimension(s) for s in SPACES] == [18, 318, 243, 1018, 300, 225, 1000, 1, 4]
    assert features.matrix("2d").dtype == np.float64
    assert np.array_equal(features.matrix("distance")[:, 0], features.cog_distance)
    onehot = features.matrix("relation")
    assert np.all(onehot.sum(axis=1) == 1)
    assert [RELATIONS[i] for i in onehot.argmax(axis=1)] == features.relation.tolist()
    assert np.array_equal(features.matrix("3d", np.array([2, 0])),
                          np.concatenate([features.matrix("pca"), features.matrix("hist3d")],
                                         axis=1)[[2, 0]])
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


def write_action(root: Path, action: str, n: int, params: Path) -> None:
    """Features and test predictions for one action under `root`."""
    table = synthetic_features(action, n)
    write_table(root / "featurize" / action / "features.parquet", table,
                params=stamp(params, "featurize", action), metadata={ACTION_KEY: action})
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
        params=stamp(params, "train", action), metadata={ACTION_KEY: action})


def test_correlate_writes_the_exact_formats(tmp_path, tiny_params):
    write_action(tmp_path, "lift", 40, tiny_params)
    write_action(tmp_path, "take", 8, tiny_params)
    out = {k: tmp_path / "out" / v for k, v in (
        ("phi", "phi.json"), ("csv", "phi.csv"), ("relations", "relations.png"))}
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


def test_the_config_knows_the_spaces_of_the_learner():
    from meansend.config import learning as config
    from meansend.learning import spaces

    assert config.SPACES == spaces.SPACES == tuple(spaces.COLUMNS)
    assert set(spaces.EXTENDED + spaces.HISTOGRAM_ONLY + spaces.BASELINES + ("pca",)) == \
        set(spaces.SPACES)


def test_phi_replicates_agree_with_phi():
    from meansend.learning.correlate import phi_replicates

    rng = np.random.default_rng(3)
    x, y = rng.random(50) < 0.5, rng.random(50) < 0.4
    counts = np.vstack([np.ones(50, np.int64), rng.multinomial(50, np.full(50, 0.02))])
    reps = phi_replicates(x, y, counts)
    assert reps[0] == pytest.approx(phi(x, y))
    assert reps[1] == pytest.approx(phi(np.repeat(x, counts[1]), np.repeat(y, counts[1])))
    assert np.isnan(phi_replicates(x, np.zeros(50, bool), counts)).all()
