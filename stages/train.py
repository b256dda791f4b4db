"""Stage `train`: learning curves per state space, final models, test predictions, Rerun layer."""

from __future__ import annotations

import argparse
import logging

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("train")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    from meansend.artifacts import read_table, write_table, write_text
    from meansend.config import load_params, section_hash_input
    from meansend.learning.balance import SPLIT_SCHEMA, split_rows
    from meansend.learning.curves import (
        CurveData,
        curve_csv,
        curve_predictions_table,
        learning_curves,
        plan_fits,
    )
    from meansend.learning.models import fit_final, predictions_table, save_models
    from meansend.learning.spaces import read_features
    from meansend.recording.predictions import log_sample_predictions

    cfg = load_params(args.params)
    cfg.action(args.action)
    train = cfg.train
    features = read_features(args.features)
    split = read_table(args.split, SPLIT_SCHEMA)
    parts = split_rows(split, features.rows_of, args.split)
    pool, test = parts.pool, parts.test  # never the unseen scenes: they test generalisation

    data = CurveData.from_features(features, train.spaces, pool, test, parts.unseen)
    fits = plan_fits(data.pool_label, train.spaces, action=args.action, seed=cfg.seed,
                     min_size=train.min_size, max_size=train.max_size, sizes=train.sizes,
                     repeats=train.repeats)
    curve = learning_curves(data, fits, train.estimator, workers=args.workers)
    write_text(args.curve, curve_csv(curve))
    params = section_hash_input(cfg, "seed", "train")
    write_table(args.curve_predictions, curve_predictions_table(curve, data), params=params,
                metadata={"meansend.action": args.action})

    models = fit_final(features, pool, train.spaces, train.estimator, action=args.action,
                       seed=cfg.seed)
    save_models(args.models, models, train.spaces, train.estimator, len(pool), features)
    write_table(args.predictions, predictions_table(features, test, models, train.spaces),
                params=params, metadata={"meansend.action": args.action})
    logged = log_sample_predictions(args.rerun, args.action, features, models, split,
                                    spaces=train.spaces, samples=cfg.rerun.samples, n_train=len(pool),
                                    estimator=str(train.estimator["_target_"]))
    log.info("%s: read %d scenes (pool %d, test %d); wrote %d curve rows, %d models, "
             "%d sample recordings", args.action, len(features), len(pool), len(test),
             len(curve), len(models), logged)


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--features", required=True, help="data/featurize/<a>/features.parquet")
    p.add_argument("--split", required=True, help="data/balance/<a>/split.parquet")
    p.add_argument("--curve", required=True, help="reports/train/<a>/curve.csv")
    p.add_argument("--curve-predictions", required=True,
                   help="data/train/<a>/curve_predictions.parquet (every fit's test probabilities)")
    p.add_argument("--models", required=True, help="models/<a> (a folder)")
    p.add_argument("--predictions", required=True, help="data/train/<a>/predictions.parquet")
    p.add_argument("--rerun", required=True, help="reports/rerun/train/<a> (a folder)")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
