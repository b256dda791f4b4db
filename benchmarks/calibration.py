"""Benchmark of the final models' calibration: its cost against the learning curves, and the
test split's Brier score and ECE before and after, per calibration setting.

On one action's real features and split when given (`--features`, `--split`, e.g. a default
run's data/featurize/<a>/features.parquet and data/balance/<a>/split.parquet), else on
synthetic features. The learning curves of the default profile, timed in the same process,
are the reference workload: costs are printed as a fraction of them. Usage:

    python benchmarks/calibration.py [--features F --split S] [--action lift]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from meansend.artifacts import read_table
from meansend.config.learning import TrainConfig
from meansend.learning.balance import SPLIT_SCHEMA, balance
from meansend.learning.curves import CurveData, learning_curves, plan_fits
from meansend.learning.models import fit_final, held_out_scores
from meansend.learning.spaces import features_from_table, read_features

# The synthetic scenes and tables the tests use too (tests/fixtures, not part of the package).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.synthetic_features import synthetic_features  # noqa: E402

SETTINGS = [("none", 0), ("sigmoid", 5), ("isotonic", 5), ("sigmoid", 0), ("isotonic", 0)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--features")
    p.add_argument("--split")
    p.add_argument("--action", default="lift")
    p.add_argument("--scenes", type=int, default=300, help="synthetic scenes (without --features)")
    args = p.parse_args()
    if args.features:
        features = read_features(args.features)
        split = read_table(args.split, SPLIT_SCHEMA)
        ids = split.column("scene_id").to_numpy()
        part = split.column("split").to_numpy(zero_copy_only=False)
        # the pool is the training part only: unseen scenes never train (docs/CONTRACTS.md)
        ids, is_test = ids[part != "unseen"], part[part != "unseen"] == "test"
    else:
        features = features_from_table(synthetic_features(args.action, args.scenes))
        b = balance(features.scene_id, features.success, features.cog_distance,
                    action=args.action, seed=0, test_fraction=0.25)
        ids, is_test = b.scene_id, b.split == "test"
    rows = features.rows_of(ids, "split")
    pool, test = rows[~is_test], rows[is_test]
    base = TrainConfig()
    data = CurveData({s: features.matrix(s, pool) for s in base.spaces},
                     {s: features.matrix(s, test) for s in base.spaces},
                     features.success[pool], features.success[test])
    fits = plan_fits(data.pool_label, base.spaces, action=args.action, seed=0,
                     min_size=base.min_size, max_size=base.max_size, sizes=base.sizes,
                     repeats=base.repeats)
    start = time.perf_counter()
    learning_curves(data, fits, base.estimator, workers=1)
    reference = time.perf_counter() - start
    print(f"{args.action}: pool {len(pool)}, test {len(test)}; reference: learning curves "
          f"({len(fits)} fits, 1 worker) {reference:.1f} s")
    print(f"{'calibration':<14} {'folds':>5} {'cost':>8}  mean over spaces: Brier before -> "
          "after, ECE before -> after")
    for method, folds in SETTINGS:
        train = dataclasses.replace(base, calibration=method, calibration_folds=folds)
        start = time.perf_counter()
        models = fit_final(features, pool, train, action=args.action, seed=0)
        cost = (time.perf_counter() - start) / reference
        scores = held_out_scores(models, features, test).values()
        mean = {k: float(np.mean([s[k] for s in scores]))
                for k in ("brier_before", "brier_after", "ece_before", "ece_after")}
        print(f"{method:<14} {folds:>5} {cost:8.3f}  {mean['brier_before']:.4f} -> "
              f"{mean['brier_after']:.4f}, {mean['ece_before']:.4f} -> {mean['ece_after']:.4f}")


if __name__ == "__main__":
    main()
