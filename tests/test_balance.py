"""Balance by COG distance and the held-out split: matching, determinism, edge cases, stage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fixtures.synthetic_features import synthetic_features
from stage_scripts import load_stage, stamp

from meansend.artifacts import read_json, read_table, write_table
from meansend.learning.balance import (
    SPLIT_SCHEMA,
    balance,
    ks,
    match_by_distance,
    stratified_test_mask,
)

ROOT = Path(__file__).resolve().parents[1]
REPORT_KEYS = {"action", "available", "available_positives", "available_negatives",
               "dropped_nonfinite_distance", "positives", "negatives", "train", "test",
               "matched_outcome", "caliper", "ks_before", "ks_pvalue_before", "ks_after",
               "ks_pvalue_after", "note"}


def mixed_scenes(n_pos: int = 150, n_neg: int = 1500, seed: int = 1):
    """Positives near (0.3 m) and negatives spread over 0..1 m: distance alone tells them apart."""
    rng = np.random.default_rng(seed)
    distance = np.concatenate([rng.normal(0.3, 0.1, n_pos), rng.uniform(0.0, 1.0, n_neg)])
    success = np.concatenate([np.ones(n_pos, bool), np.zeros(n_neg, bool)])
    return np.arange(n_pos + n_neg, dtype=np.int64), success, distance


def test_matching_makes_the_distance_distributions_agree():
    _, success, distance = mixed_scenes()
    result = balance(np.arange(len(success)), success, distance, action="pull", seed=0,
                     test_fraction=0.25)
    assert result.report["ks_before"] > 0.4
    assert result.report["ks_after"] < 0.1
    assert result.report["positives"] == result.report["negatives"] == 150
    assert result.report["matched_outcome"] == "negatives"


def test_match_by_distance_draws_without_replacement_and_respects_the_caliper():
    rng = np.random.default_rng(0)
    reference, candidates = rng.uniform(0, 1, 50), rng.uniform(0.5, 1.5, 80)
    ref, cand = match_by_distance(reference, candidates, np.random.default_rng(3), caliper=0.05)
    assert len(set(cand.tolist())) == len(cand) == len(ref)
    assert np.all(np.abs(reference[ref] - candidates[cand]) <= 0.05)
    assert len(ref) < 50  # references below 0.45 m have no candidate within the caliper


def test_balance_is_deterministic_and_depends_on_the_seed():
    ids, success, distance = mixed_scenes()
    first = balance(ids, success, distance, action="lift", seed=4, test_fraction=0.25)
    again = balance(ids, success, distance, action="lift", seed=4, test_fraction=0.25)
    other = balance(ids, success, distance, action="lift", seed=5, test_fraction=0.25)
    assert np.array_equal(first.scene_id, again.scene_id)
    assert np.array_equal(first.split, again.split)
    assert first.report == again.report
    assert not (np.array_equal(first.scene_id, other.scene_id)
                and np.array_equal(first.split, other.split))


def test_split_never_overlaps_and_each_part_is_half_and_half():
    ids, success, distance = mixed_scenes()
    result = balance(ids, success, distance, action="push", seed=0, test_fraction=0.25)
    train = set(result.scene_id[result.split == "train"].tolist())
    test = set(result.scene_id[result.split == "test"].tolist())
    assert train and test and not train & test
    assert len(result.scene_id) == len(set(result.scene_id.tolist()))
    for part in (train, test):
        labels = success[np.array(sorted(part))]
        assert labels.sum() == (~labels).sum()
    assert len(test) == 2 * round(0.25 * 150)


def test_stratified_test_mask_takes_the_fraction_of_each_outcome():
    success = np.array([True] * 40 + [False] * 8)
    mask = stratified_test_mask(success, 0.25, np.random.default_rng(0))
    assert mask[success].sum() == 10 and mask[~success].sum() == 2
    single = stratified_test_mask(np.array([True, False, False]), 0.25, np.random.default_rng(0))
    assert not single[0]  # a lone success trains


@pytest.mark.parametrize("success", [np.zeros(20, bool), np.ones(20, bool), np.zeros(0, bool)])
def test_one_outcome_or_no_scenes_gives_an_empty_split_and_a_note(success):
    distance = np.linspace(0.1, 0.5, len(success))
    result = balance(np.arange(len(success)), success, distance, action="take", seed=0,
                     test_fraction=0.25)
    assert len(result.scene_id) == 0 and len(result.table()) == 0
    assert result.report["train"] == result.report["test"] == 0
    assert np.isnan(result.report["ks_after"])
    if len(success):
        assert "one outcome only" in result.report["note"]


def test_scenes_without_a_finite_distance_are_left_out_and_counted():
    ids, success, distance = mixed_scenes(20, 40)
    distance[[0, 25]] = np.nan
    result = balance(ids, success, distance, action="pour", seed=0, test_fraction=0.25)
    assert result.report["dropped_nonfinite_distance"] == 2
    assert 0 not in result.scene_id and 25 not in result.scene_id
    assert "finite" in result.report["note"]


def test_ks_is_nan_without_both_outcomes():
    assert np.isnan(ks(np.ones(5, bool), np.arange(5.0))[0])


def test_balance_stage_writes_the_split_and_the_report(tmp_path, tiny_params):
    features = tmp_path / "features.parquet"
    write_table(features, synthetic_features("lift", 80),
                params=stamp(tiny_params, "featurize", "lift"))
    out, report = tmp_path / "split.parquet", tmp_path / "lift.json"
    stage = load_stage("balance")
    argv = ["--params", str(tiny_params), "--action", "lift", "--features", str(features),
            "--out", str(out), "--report", str(report), "--workers", "1"]
    stage.run_stage(stage.main, stage.parser(), argv)
    split = read_table(out, SPLIT_SCHEMA)
    body = read_json(report)
    assert set(body) == REPORT_KEYS
    assert body["train"] + body["test"] == len(split) > 0
    assert set(split.column("split").to_pylist()) == {"train", "test"}
    first = out.read_bytes()
    stage.run_stage(stage.main, stage.parser(), argv)
    assert out.read_bytes() == first


def test_balance_stage_names_a_missing_features_file(tmp_path, tiny_params, capsys):
    stage = load_stage("balance")
    with pytest.raises(SystemExit) as exit_:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(tiny_params), "--action", "lift",
            "--features", str(tmp_path / "nope.parquet"), "--out", str(tmp_path / "s.parquet"),
            "--report", str(tmp_path / "r.json")])
    assert exit_.value.code == 2
    assert "nope.parquet" in capsys.readouterr().err
