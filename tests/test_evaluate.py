"""Bootstrap intervals, calibration, claims, the unseen-object report and the evaluate stage."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from fixtures.synthetic_features import synthetic_features
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, write_table
from meansend.errors import ArtifactError
from meansend.learning.balance import balance
from meansend.learning.claims import CLAIMS, FAILS, HOLDS, NOT_EVALUATED, OPEN, combine, verdict
from meansend.learning.curves import (
    CURVE_PREDICTIONS_SCHEMA,
    CurveData,
    curve_predictions_table,
    learning_curves,
    plan_fits,
)
from meansend.learning.evaluate import (
    METRICS,
    PLOT_COLUMNS,
    UNSEEN_METRICS,
    PartArrays,
    read_curve_predictions,
    summarise_action,
)
from meansend.learning.metrics import (
    calibration_bins,
    ece,
    percentile_interval,
    replicate_means,
    resample_counts,
)
from meansend.learning.spaces import SPACES, features_from_table

FOREST = {"_target_": "sklearn.ensemble.RandomForestClassifier", "n_estimators": 5}


def test_replicates_are_weighted_means_and_paired_differences_subtract():
    rng = np.random.default_rng(0)
    values = rng.random((3, 40))
    repeats, scenes = resample_counts(3, 200, rng), resample_counts(40, 200, rng)
    assert repeats.shape == (200, 3) and np.all(repeats.sum(axis=1) == 3)
    assert scenes.shape == (200, 40) and np.all(scenes.sum(axis=1) == 40)
    reps = replicate_means(values, repeats, scenes)
    b = 7
    expected = sum(repeats[b, r] * scenes[b, k] * values[r, k]
                   for r in range(3) for k in range(40)) / 120
    assert reps[b] == pytest.approx(expected)
    assert replicate_means(values, np.ones((1, 3)), np.ones((1, 40)))[0] == pytest.approx(
        values.mean())
    other = rng.random((3, 40))
    assert np.allclose(reps - replicate_means(other, repeats, scenes),
                       replicate_means(values - other, repeats, scenes))
    assert percentile_interval(np.full(50, 0.7), 0.95) == (0.7, 0.7)
    assert all(math.isnan(v) for v in percentile_interval(np.array([0.1, np.nan]), 0.95))


def test_the_interval_covers_the_test_sample_not_only_the_repeats():
    # five identical repeats: a t-interval over repeats would have zero width
    rng = np.random.default_rng(1)
    correct = np.tile((rng.random(100) < 0.8).astype(float), (5, 1))
    reps = replicate_means(correct, resample_counts(5, 2000, rng), resample_counts(100, 2000, rng))
    low, high = percentile_interval(reps, 0.95)
    half = 1.96 * math.sqrt(correct.mean() * (1 - correct.mean()) / 100)
    assert high - low == pytest.approx(2 * half, rel=0.2)


def test_ece_and_calibration_bins_of_a_known_case():
    label = np.array([1, 0, 1, 1, 0, 0], bool)
    probability = np.array([0.95, 0.9, 0.9, 0.15, 0.1, 1.0])
    count, mean, rate = calibration_bins(label, probability, 2)
    assert count.tolist() == [2, 4]
    assert mean[0] == pytest.approx(0.125) and rate[0] == pytest.approx(0.5)
    assert mean[1] == pytest.approx(0.9375) and rate[1] == pytest.approx(0.5)
    assert ece(label, probability, 2) == pytest.approx((2 * 0.375 + 4 * 0.4375) / 6)
    assert ece(np.array([1, 0], bool), np.array([1.0, 0.0]), 10) == 0
    assert math.isnan(ece(np.zeros(0, bool), np.zeros(0), 10))


@pytest.mark.parametrize("kind, low, high, expected", [
    ("greater", 0.01, 0.2, HOLDS), ("greater", -0.2, -0.01, FAILS), ("greater", -0.1, 0.1, OPEN),
    ("equal", -0.01, 0.015, HOLDS), ("equal", 0.03, 0.1, FAILS), ("equal", -0.1, -0.025, FAILS),
    ("equal", -0.01, 0.05, OPEN), ("greater", math.nan, 0.1, NOT_EVALUATED),
])
def test_verdicts_read_the_interval_of_the_difference(kind, low, high, expected):
    assert verdict(kind, low, high, margin=0.02) == expected


def test_a_claim_combines_its_tests():
    assert combine([HOLDS, HOLDS]) == HOLDS
    assert combine([HOLDS, OPEN]) == OPEN
    assert combine([HOLDS, OPEN, FAILS]) == FAILS
    assert combine([NOT_EVALUATED, HOLDS]) == HOLDS
    assert combine([NOT_EVALUATED]) == NOT_EVALUATED


def known_parts(spaces: dict[str, float], k: int = 60, repeats: int = 4) -> dict[str, PartArrays]:
    """Two sizes; a space named with accuracy a is right on the first round(a k) scenes."""
    label = np.arange(k) % 2 == 0
    probability = {}
    for space, accuracy in spaces.items():
        right = np.arange(k) < round(accuracy * k)
        p = np.where(right == label, 0.8, 0.2)
        probability[space] = np.broadcast_to(p, (2, repeats, k)).copy()
        probability[space][0] = 0.5 + 0.0 * p  # the smaller size: every scene called success
    return {"test": PartArrays(np.array([10, 40]), probability, label, np.arange(k))}


def test_summaries_of_known_predictions():
    parts = known_parts({"pca": 0.6, "1d": 0.9, "relation": 1.0})
    summary = summarise_action(parts, ["pca", "1d", "relation"], action="lift", seed=0,
                               level=0.95, replicates=500, bins=10)
    m = summary.spaces["1d"].metrics
    assert set(m) == set(METRICS) and m["n_test"] == 60 and m["n_train"] == 40
    assert m["accuracy"] == pytest.approx(0.9) and m["brier"] == pytest.approx(0.04 * 0.9
                                                                               + 0.64 * 0.1)
    assert m["learning_auc"] == pytest.approx((0.5 + 0.9) / 2)
    low, high = m["accuracy_ci95"]
    assert low < 0.9 < high and high - low > 0.05  # 60 scenes: several points either side
    assert m["ece"] == pytest.approx(abs(0.9 - 0.8) * 0.9 + abs(0.1 - 0.2) * 0.1)
    # n_to_90 leaves out the oracle: 90% of 1d's 0.9, reached by 1d at 40, never by pca
    assert m["n_to_90"] == 40 and summary.spaces["pca"].metrics["n_to_90"] is None
    again = summarise_action(parts, ["pca", "1d", "relation"], action="lift", seed=0,
                             level=0.95, replicates=500, bins=10)
    assert again.spaces["1d"].metrics == m


def test_claims_are_judged_from_paired_intervals():
    from meansend.learning.claims import judge

    spaces = {"pca": 0.55, "1d": 0.95, "2d": 0.95, "3d": 0.7, "distance": 0.6, "relation": 1.0}
    summaries = {a: summarise_action(known_parts(spaces, k=200), list(spaces), action=a, seed=0,
                                     level=0.95, replicates=500, bins=10)
                 for a in ("lift", "take")}
    out = judge(summaries, level=0.95, margin=0.02)
    assert out["relation_dependent"] == ["lift", "take"]
    claims = {c["claim"]: c for c in out["claims"]}
    assert set(claims) == {name for name, _, _ in CLAIMS}
    assert claims["histograms_beat_pca"]["verdict"] == HOLDS
    assert len(claims["histograms_beat_pca"]["tests"]) == 3 * 2
    assert claims["1d_equals_2d"]["verdict"] == HOLDS  # identical predictions: difference 0
    assert claims["3d_behind_1d_2d"]["verdict"] == HOLDS
    assert claims["take_gains_nothing"]["verdict"] == FAILS
    test = claims["pca_last"]["tests"][0]
    assert test["scope"] == "mean over actions" and test["n_actions"] == 2
    assert test["difference"] == pytest.approx((0.95 - 0.55) / 2)  # the small size is a tie


def curve_table(n: int = 90, action: str = "lift"):
    """Real curve fits of synthetic scenes, every third scene holding an unseen object."""
    features = features_from_table(synthetic_features(action, n))
    unseen = features.scene_id % 3 == 0
    split = balance(features.scene_id, features.success, features.cog_distance, action=action,
                    seed=0, test_fraction=0.25, unseen=unseen)
    rows = features.rows_of(split.scene_id, "split")
    data = CurveData.from_features(features, list(SPACES), rows[split.split == "train"],
                                   rows[split.split == "test"], rows[split.split == "unseen"])
    fits = plan_fits(data.pool_label, list(SPACES), action=action, seed=0, min_size=10,
                     max_size=3000, sizes=2, repeats=2)
    return curve_predictions_table(learning_curves(data, fits, FOREST, workers=1), data), data


def test_curve_predictions_round_trip_and_keep_unseen_for_the_largest_size(tmp_path):
    table, data = curve_table()
    assert table.schema == CURVE_PREDICTIONS_SCHEMA
    path = tmp_path / "curve_predictions.parquet"
    write_table(path, table, params={})
    parts = read_curve_predictions(path, list(SPACES))
    test, unseen = parts["test"], parts["unseen"]
    assert test.probability["1d"].shape == (2, 2, len(data.test_label))
    assert np.array_equal(test.label, data.test_label)
    assert np.array_equal(test.scene_id, data.test_id)
    assert unseen.probability["pca"].shape == (1, 2, len(data.unseen_label))
    assert unseen.sizes.tolist() == test.sizes[-1:].tolist()
    assert set(data.unseen_id.tolist()).isdisjoint(data.test_id.tolist())
    write_table(path, table.slice(1), params={})
    with pytest.raises(ArtifactError, match="do not cover"):
        read_curve_predictions(path, list(SPACES))
    write_table(path, table, params={})
    with pytest.raises(ArtifactError, match="no test predictions of space 'extra'"):
        read_curve_predictions(path, ["pca", "extra"])


def test_evaluate_writes_metrics_claims_unseen_and_figures(tmp_path, tiny_params):
    table, _ = curve_table()
    write_table(tmp_path / "train" / "lift" / "curve_predictions.parquet", table,
                params=stamp(tiny_params, "train", "lift"), metadata={ACTION_KEY: "lift"})
    empty = table.slice(0, 0)  # no curve: too few balanced scenes
    write_table(tmp_path / "train" / "take" / "curve_predictions.parquet", empty,
                params=stamp(tiny_params, "train", "take"), metadata={ACTION_KEY: "take"})
    out = {k: tmp_path / "out" / v for k, v in (
        ("metrics", "metrics.json"), ("unseen", "unseen.json"), ("claims", "claims.json"),
        ("plot", "curves.csv"), ("figure", "curves.png"), ("reliability", "reliability.png"),
        ("unseen-figure", "unseen.png"))}
    evaluate = load_stage("evaluate")
    argv = ["--params", str(tiny_params), "--actions", "lift", "take",
            "--curves", str(tmp_path / "train"),
            *[a for k, v in out.items() for a in (f"--{k}", str(v))]]
    evaluate.run_stage(evaluate.main, evaluate.parser(), argv)
    metrics = json.loads(out["metrics"].read_text())
    assert list(metrics) == ["lift", "take"]
    assert all(set(m) == set(SPACES) for m in metrics.values())
    assert all(set(v) == set(METRICS) for m in metrics.values() for v in m.values())
    lift = metrics["lift"]["1d"]
    assert lift["accuracy_ci95"][0] <= lift["accuracy"] <= lift["accuracy_ci95"][1]
    assert lift["learning_auc_ci95"][0] <= lift["learning_auc"] <= lift["learning_auc_ci95"][1]
    assert metrics["take"]["pca"]["accuracy"] is None and metrics["take"]["pca"]["n_test"] == 0
    unseen = json.loads(out["unseen"].read_text())
    assert list(unseen) == ["lift"] and set(unseen["lift"]) == set(SPACES)
    assert all(set(v) == set(UNSEEN_METRICS) and v["n_test"] > 0 for v in unseen["lift"].values())
    claims = json.loads(out["claims"].read_text())
    assert {c["verdict"] for c in claims["claims"]} <= {HOLDS, FAILS, OPEN, NOT_EVALUATED}
    plot = out["plot"].read_text().splitlines()
    assert plot[0] == ",".join(PLOT_COLUMNS) and len(plot) == 1 + 2 * len(SPACES)
    for name in ("figure", "reliability", "unseen-figure"):
        assert out[name].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    first = {k: v.read_bytes() for k, v in out.items()}
    evaluate.run_stage(evaluate.main, evaluate.parser(), argv)
    assert {k: v.read_bytes() for k, v in out.items()} == first  # deterministic, figures too


def test_evaluate_refuses_curve_predictions_made_under_other_params(tmp_path, tiny_params, capsys):
    # train's stamp holds every section upstream of it: curve predictions of a run with other
    # balance params (the same train section) are stale for this params.yaml
    table, _ = curve_table()
    path = tmp_path / "train" / "lift" / "curve_predictions.parquet"
    mine = stamp(tiny_params, "train", "lift")
    write_table(path, table, params={**mine, "balance": {**mine["balance"], "caliper": 0.5}},
                metadata={ACTION_KEY: "lift"})
    evaluate = load_stage("evaluate")
    with pytest.raises(SystemExit) as exit_info:
        evaluate.run_stage(evaluate.main, evaluate.parser(), [
            "--params", str(tiny_params), "--actions", "lift", "--curves", str(tmp_path / "train"),
            *[a for k in ("metrics", "unseen", "claims", "plot", "figure", "reliability",
                          "unseen-figure") for a in (f"--{k}", str(tmp_path / "out" / k))]])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}: made with other params") and "\n" not in err, err
    assert not (tmp_path / "out").exists()


def test_evaluate_names_a_missing_curve_file(tmp_path, tiny_params, capsys):
    evaluate = load_stage("evaluate")
    with pytest.raises(SystemExit) as exit_info:
        evaluate.run_stage(evaluate.main, evaluate.parser(), [
            "--params", str(tiny_params), "--actions", "pull", "--curves", str(tmp_path),
            *[a for k in ("metrics", "unseen", "claims", "plot", "figure", "reliability",
                          "unseen-figure") for a in (f"--{k}", str(tmp_path / k))]])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and \
        "pull/curve_predictions.parquet" in err[0], err


def test_figures_draw_an_interval_that_does_not_hold_its_value(tmp_path):
    # a percentile interval of a narrow evaluate.ci can lie beside the mean; error bars
    # measured from the mean would be negative, which matplotlib refuses
    from meansend.learning.evaluate import CurvePoint
    from meansend.learning.figures import learning_curves_figure, unseen_figure

    points = [CurvePoint(10, 0.70, 0.66, 0.75, {}, 4), CurvePoint(40, 0.79, 0.80, 0.82, {}, 4)]
    learning_curves_figure({"lift": {"pca": points, "1d": points[:1]}}, tmp_path / "c.png", 0.01)
    seen = {"lift": {"pca": {"accuracy": 0.5, "accuracy_ci95": [0.55, 0.6], "n_test": 9},
                     "1d": {"accuracy": 0.7, "accuracy_ci95": [0.6, 0.8], "n_test": 9}}}
    unseen = {"lift": {"pca": {"accuracy": 0.4, "accuracy_ci95": [0.2, 0.3], "n_test": 5},
                       "1d": {"accuracy": 0.6, "accuracy_ci95": [math.nan, math.nan],
                              "n_test": 5}}}
    unseen_figure(seen, unseen, tmp_path / "u.png", 0.01)
    for name in ("c.png", "u.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("value", [0.81, 0.79, 0.85])
def test_an_interval_is_drawn_from_low_to_high_with_its_value_as_a_point(value):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from meansend.learning.figures import _point_and_interval

    fig, ax = plt.subplots()
    _point_and_interval(ax, 3.0, value, (0.80, 0.82), fmt="o", color="k", capsize=2)
    bars = [seg for c in ax.collections for seg in c.get_segments()]
    assert len(bars) == 1 and np.allclose(bars[0], [[3.0, 0.80], [3.0, 0.82]])
    points = [line.get_xydata() for line in ax.lines if line.get_marker() == "o"]
    assert len(points) == 1 and np.allclose(points[0], [[3.0, value]])
    plt.close(fig)
