"""Stage `train`: learning curves per state space, final models, test predictions, Rerun layer."""

from __future__ import annotations

import argparse
import functools
import logging
from concurrent.futures import ThreadPoolExecutor

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("train")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    from meansend.artifacts import ACTION_KEY, params_hash, write_json, write_table, write_text
    from meansend.config import load_params, section_hash_input, stamp_params
    from meansend.learning.balance import read_split, split_rows
    from meansend.learning.curves import (
        CurveData,
        curve_csv,
        curve_predictions_table,
        learning_curves,
        plan_fits,
    )
    from meansend.learning.estimators import check_estimator
    from meansend.learning.models import (
        default_space,
        fit_final,
        held_out_scores,
        predictions_table,
        save_models,
    )
    from meansend.learning.spaces import read_features
    from meansend.recording.predictions import log_sample_predictions

    cfg = load_params(args.params)
    cfg.action(args.action)
    train = cfg.train
    check_estimator(train.estimator)  # before anything is read or fitted
    features = read_features(args.features, params=stamp_params(cfg, "featurize", args.action),
                             action=args.action)
    split = read_split(args.split, params=stamp_params(cfg, "balance", args.action),
                       action=args.action)
    parts = split_rows(split, features.rows_of, args.split)
    pool, test = parts.pool, parts.test  # never the unseen scenes: they test generalisation

    data = CurveData.from_features(features, train.spaces, pool, test, parts.unseen)
    fits = plan_fits(data.pool_label, train.spaces, action=args.action, seed=cfg.seed,
                     min_size=train.min_size, max_size=train.max_size, sizes=train.sizes,
                     repeats=train.repeats)
    fit = functools.partial(fit_final, features, pool, train, action=args.action, seed=cfg.seed)
    # With workers, the final models are fitted in a thread of this process while the
    # workers fit the curves (this process would only wait for them); the same models.
    with ThreadPoolExecutor(max_workers=1) as thread:
        pending = thread.submit(fit) if args.workers > 1 else None
        curve = learning_curves(data, fits, train.estimator, workers=args.workers)
    final = pending.result() if pending is not None else fit()
    write_text(args.curve, curve_csv(curve))
    params = stamp_params(cfg, "train", args.action)
    write_table(args.curve_predictions, curve_predictions_table(curve, data), params=params,
                metadata={ACTION_KEY: args.action})

    models = {space: m.model for space, m in final.items()}
    scores = held_out_scores(final, features, test)
    featurize = section_hash_input(cfg, "featurize")
    card = save_models(args.models, final, action=args.action, spaces=train.spaces, train=train,
                       features=features, n_train=len(pool), featurize=featurize["featurize"],
                       params=params_hash(params),  # train's stamp: its featurize section too
                       default=default_space(curve, train.spaces, list(final)), scores=scores)
    write_json(args.calibration, {"action": args.action, "method": train.calibration,
                                  "default_space": card["default_space"], "spaces": scores})
    write_table(args.predictions, predictions_table(features, test, models, train.spaces),
                params=params, metadata={ACTION_KEY: args.action})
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
    p.add_argument("--calibration", required=True, help="reports/train/<a>/calibration.json")
    p.add_argument("--predictions", required=True, help="data/train/<a>/predictions.parquet")
    p.add_argument("--rerun", required=True, help="reports/rerun/train/<a> (a folder)")
    return p


if __name__ == "__main__":
    run_stage(main, parser(), worker_modules=("meansend.learning.curves",))
