"""Balance by COG distance and the held-out split: matching, determinism, edge cases, stage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from fixtures.synthetic_features import synthetic_features
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, read_json, read_table, write_table
from meansend.errors import ArtifactError, ConfigError
from meansend.learning.balance import (
    OBJECTS_SCHEMA,
    SPLIT_SCHEMA,
    balance,
    ks,
    match_by_distance,
    split_rows,
    stratified_test_mask,
    unseen_mask,
)

ROOT = Path(__file__).resolve().parents[1]
REPORT_KEYS = {"action", "unseen_objects", "available", "available_seen", "available_unseen",
               "unseen", "available_positives", "available_negatives",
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


def objects_table(n: int) -> pa.Table:
    """Scene i holds `plate` (or, every fifth scene, the unseen `pot`) and a toy: `die`, or
    every seventh scene the unseen `duck`."""
    return pa.table({"scene_id": pa.array(range(n), pa.int64()),
                     "other_name": ["pot" if i % 5 == 0 else "plate" for i in range(n)],
                     "toy_name": ["duck" if i % 7 == 0 else "die" for i in range(n)]},
                    schema=OBJECTS_SCHEMA)


def test_scenes_with_an_unseen_object_are_only_in_the_unseen_part():
    ids, success, distance = mixed_scenes(300, 600)
    unseen = unseen_mask(objects_table(len(ids)), ids, ["pot", "duck"], "trials")
    assert unseen.sum() == len({i for i in range(len(ids)) if i % 5 == 0 or i % 7 == 0})
    result = balance(ids, success, distance, action="lift", seed=0, test_fraction=0.25,
                     unseen=unseen)
    held = set(ids[unseen].tolist())
    part = dict(zip(result.scene_id.tolist(), result.split.tolist(), strict=True))
    assert {i for i, p in part.items() if p == "unseen"} <= held
    assert not held & {i for i, p in part.items() if p != "unseen"}
    for name in ("train", "test", "unseen"):
        kept = np.isin(ids, [i for i, p in part.items() if p == name])
        assert success[kept].sum() == (~success[kept]).sum() > 0
    assert result.report["available_unseen"] == int(unseen.sum())
    assert result.report["unseen"] == sum(p == "unseen" for p in part.values())
    with pytest.raises(ArtifactError, match="trials: scene ids \\[900"):
        unseen_mask(objects_table(len(ids)), np.append(ids, 900), ["pot"], "trials")


def test_split_rows_keep_the_unseen_scenes_out_of_the_pool():
    features = synthetic_features("lift", 40)
    from meansend.learning.spaces import features_from_table

    fs = features_from_table(features)
    result = balance(fs.scene_id, fs.success, fs.cog_distance, action="lift", seed=0,
                     test_fraction=0.25, unseen=fs.scene_id % 3 == 0)
    rows = split_rows(result.table(), fs.rows_of, "split")
    assert not np.any(fs.scene_id[rows.pool] % 3 == 0)
    assert np.all(fs.scene_id[rows.unseen] % 3 == 0) and len(rows.unseen)
    bad = pa.table({"scene_id": pa.array([0], pa.int64()), "split": ["validation"]},
                   schema=SPLIT_SCHEMA)
    with pytest.raises(ArtifactError, match="split: unknown split 'validation'"):
        split_rows(bad, fs.rows_of, "split")


def test_an_unknown_unseen_object_is_a_config_error_naming_it(tmp_path, tiny_params, capsys):
    from meansend.config.learning import BalanceConfig
    from meansend.learning.balance import check_objects

    with pytest.raises(ConfigError, match="unseen_objects\\[1\\]: unknown object 'dragon'"):
        check_objects(["pot", "dragon"])
    check_objects(list(BalanceConfig().unseen_objects))
    with pytest.raises(ConfigError, match="must not repeat"):
        BalanceConfig(unseen_objects=["pot", "pot"])
    params = tmp_path / "params.yaml"
    params.write_text(tiny_params.read_text().replace("- L-hook", "- dragon"))
    stage = load_stage("balance")
    with pytest.raises(SystemExit) as exit_:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(params), "--action", "lift", "--features", "f", "--trials", "t",
            "--out", str(tmp_path / "s.parquet"), "--report", str(tmp_path / "r.json")])
    assert exit_.value.code == 2
    assert "balance.unseen_objects[3]: unknown object 'dragon'" in capsys.readouterr().err


def test_balance_stage_writes_the_split_and_the_report(tmp_path, tiny_params):
    features = tmp_path / "features.parquet"
    write_table(features, synthetic_features("lift", 80),
                params=stamp(tiny_params, "featurize", "lift"), metadata={ACTION_KEY: "lift"})
    trials = tmp_path / "trials.parquet"
    write_table(trials, objects_table(80), params=stamp(tiny_params, "simulate", "lift"),
                metadata={ACTION_KEY: "lift"})
    out, report = tmp_path / "split.parquet", tmp_path / "lift.json"
    stage = load_stage("balance")
    argv = ["--params", str(tiny_params), "--action", "lift", "--features", str(features),
            "--trials", str(trials), "--out", str(out), "--report", str(report),
            "--workers", "1"]
    stage.run_stage(stage.main, stage.parser(), argv)
    split = read_table(out, SPLIT_SCHEMA)
    body = read_json(report)
    assert set(body) == REPORT_KEYS
    assert body["train"] + body["test"] + body["unseen"] == len(split) > 0
    assert set(split.column("split").to_pylist()) == {"train", "test", "unseen"}
    first = out.read_bytes()
    stage.run_stage(stage.main, stage.parser(), argv)
    assert out.read_bytes() == first


def test_balance_stage_names_a_missing_features_file(tmp_path, tiny_params, capsys):
    stage = load_stage("balance")
    with pytest.raises(SystemExit) as exit_:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(tiny_params), "--action", "lift",
            "--features", str(tmp_path / "nope.parquet"), "--trials", str(tmp_path / "t.parquet"),
            "--out", str(tmp_path / "s.parquet"),
            "--report", str(tmp_path / "r.json")])
    assert exit_.value.code == 2
    assert "nope.parquet" in capsys.readouterr().err


def test_balance_stage_refuses_a_trial_twice(tmp_path, tiny_params, capsys):
    features = tmp_path / "features.parquet"
    write_table(features, synthetic_features("lift", 20),
                params=stamp(tiny_params, "featurize", "lift"), metadata={ACTION_KEY: "lift"})
    trials = tmp_path / "trials.parquet"
    table = objects_table(20)
    write_table(trials, pa.concat_tables([table, table.slice(4, 1)]),
                params=stamp(tiny_params, "simulate", "lift"), metadata={ACTION_KEY: "lift"})
    stage = load_stage("balance")
    with pytest.raises(SystemExit) as exit_:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(tiny_params), "--action", "lift", "--features", str(features),
            "--trials", str(trials), "--out", str(tmp_path / "s.parquet"),
            "--report", str(tmp_path / "r.json"), "--workers", "1"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {trials}: duplicate scene id 4"
    assert not (tmp_path / "s.parquet").exists()
