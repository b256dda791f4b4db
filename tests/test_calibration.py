"""Calibration of the final models, Brier score and ECE, the default space, skops loading."""

from __future__ import annotations

import numpy as np
import pytest
import skops.io
from fixtures.synthetic_features import synthetic_features
from sklearn.ensemble import RandomForestClassifier

from meansend.config.learning import TrainConfig
from meansend.errors import ArtifactError, ConfigError
from meansend.learning.calibration import calibrate
from meansend.learning.curves import FitResult
from meansend.learning.estimators import build_estimator
from meansend.learning.metrics import brier, ece
from meansend.learning.models import calibration_plan, default_space, fit_final, load_model
from meansend.learning.spaces import features_from_table

FOREST = {"_target_": "sklearn.ensemble.RandomForestClassifier", "n_estimators": 10}


def test_brier_and_ece_by_hand():
    label = np.array([True, False, True, False])
    probability = np.array([0.9, 0.1, 0.6, 0.4])
    assert brier(label, probability) == pytest.approx((0.01 + 0.01 + 0.16 + 0.16) / 4)
    # bins: 0.1 -> [0.1, 0.2) (0 of 1 succeed), 0.4 -> (0 of 1), 0.6 -> (1 of 1), 0.9 -> (1 of 1)
    assert ece(label, probability) == pytest.approx(
        (0.1 + 0.4 + 0.4 + 0.1) / 4)
    assert ece(np.array([True, False]), np.array([0.5, 0.5])) == 0.0
    assert ece(np.array([True]), np.array([1.0])) == 0.0  # last bin
    assert np.isnan(brier(np.zeros(0, bool), np.zeros(0)))
    assert np.isnan(ece(np.zeros(0, bool), np.zeros(0)))


def test_calibration_plans_fall_back_when_the_pool_is_small():
    rng = np.random.default_rng(0)
    label = np.array([True] * 20 + [False] * 3)
    assert calibration_plan(label, TrainConfig(), rng)["folds"] == 3  # the rarer outcome's count
    assert calibration_plan(np.array([True] * 9 + [False]), TrainConfig(), rng)["method"] == "none"
    held = calibration_plan(np.array([True, False] * 20), TrainConfig(calibration_folds=0), rng)
    fit, cal = held["split"]
    assert len(cal) == 10 and len(np.intersect1d(fit, cal)) == 0 and len(fit) + len(cal) == 40
    assert calibration_plan(label, TrainConfig(calibration="none"), rng)["method"] == "none"
    with pytest.raises(ConfigError, match="calibration: unknown method"):
        TrainConfig(calibration="platt")
    with pytest.raises(ConfigError, match="calibration_folds"):
        TrainConfig(calibration_folds=1)


@pytest.mark.parametrize("method", ["sigmoid", "isotonic"])
def test_a_held_out_part_smaller_than_five_of_an_outcome_calibrates(method):
    # calibration_folds 0 on a small pool: 8 held-out scenes, 4 of each outcome; the map is
    # fitted once on all 8 (scikit-learn's default 5 folds refused a class of 4)
    rng = np.random.default_rng(0)
    x, label = rng.normal(size=(40, 3)), rng.random(40) > 0.5
    forest = build_estimator(FOREST, 0).fit(x, label)
    held = rng.normal(size=(8, 3))
    calibrated = calibrate(forest, held, np.array([True, False] * 4), method)
    assert len(calibrated.calibrated_classifiers_) == 1
    p = calibrated.predict_proba(held)[:, 1]
    assert np.all((p >= 0) & (p <= 1))
    np.testing.assert_array_equal(p, calibrate(forest, held, np.array([True, False] * 4),
                                               method).predict_proba(held)[:, 1])


@pytest.mark.parametrize("calibration, folds", [("sigmoid", 5), ("isotonic", 0), ("none", 5)])
def test_final_models_are_calibrated_deterministically(calibration, folds):
    features = features_from_table(synthetic_features("lift", 80))
    pool = np.arange(60)
    train = TrainConfig(spaces=["pca", "1d"], estimator=FOREST, calibration=calibration,
                        calibration_folds=folds)
    models = fit_final(features, pool, train, action="lift", seed=0)
    again = fit_final(features, pool, train, action="lift", seed=0)
    x = features.matrix("1d", np.arange(60, 80))
    for space in ("pca", "1d"):
        assert models[space].calibration["method"] == calibration
        np.testing.assert_array_equal(models["1d"].model.predict_proba(x),
                                      again["1d"].model.predict_proba(x))
    if calibration == "none":
        assert models["1d"].model is models["1d"].raw
    else:
        assert not np.array_equal(models["1d"].model.predict_proba(x),
                                  models["1d"].raw.predict_proba(x))


def test_the_default_space_is_the_best_learning_auc_and_never_an_oracle():
    curve = [FitResult(s, n, r, {"accuracy": acc}, np.empty(0), None)
             for s, base in (("pca", 0.6), ("1d", 0.8), ("relation", 0.99))
             for n, bump in ((10, 0.0), (30, 0.1)) for r, acc in ((0, base + bump),
                                                                  (1, base + bump))]
    assert default_space(curve, ["pca", "1d", "relation"], ["pca", "1d", "relation"]) == "1d"
    assert default_space(curve, ["pca", "1d"], ["pca"]) == "pca"  # 1d not fitted
    assert default_space([], ["pca", "1d"], ["pca", "1d"]) == "pca"
    assert default_space(curve, ["pca"], []) is None


def test_load_model_refuses_types_outside_sklearn_numpy_scipy(tmp_path):
    from collections import Counter

    skops.io.dump({"model": Counter("abc")}, tmp_path / "odd.skops")
    with pytest.raises(ArtifactError, match="odd.skops: refusing to load untrusted type"):
        load_model(tmp_path / "odd.skops")


def test_a_saved_model_has_the_same_bytes_whenever_it_is_written(tmp_path):
    import time

    from meansend.learning.models import load_model, skops_bytes

    x = np.random.default_rng(0).normal(size=(40, 3))
    model = RandomForestClassifier(n_estimators=3, random_state=0).fit(x, x[:, 0] > 0)
    first = skops_bytes(model)
    time.sleep(2.1)  # zip entries carry a two-second clock
    assert skops_bytes(model) == first
    (tmp_path / "m.skops").write_bytes(first)
    np.testing.assert_array_equal(load_model(tmp_path / "m.skops").predict_proba(x),
                                  model.predict_proba(x))
