"""Stage `balance`: set apart unseen-object scenes, split off a test set, balance by COG distance."""

from __future__ import annotations

import argparse
import logging

from meansend.artifacts import ACTION_KEY, read_table, unique_ids, write_json, write_table
from meansend.config import load_params, stamp_params
from meansend.learning.balance import OBJECTS_SCHEMA, balance, check_objects, unseen_mask
from meansend.learning.spaces import read_features
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("balance")


def main(args: argparse.Namespace) -> None:
    cfg = load_params(args.params)
    cfg.action(args.action)
    check_objects(cfg.balance.unseen_objects)
    features = read_features(args.features, params=stamp_params(cfg, "featurize", args.action),
                             action=args.action)
    objects = read_table(args.trials, OBJECTS_SCHEMA, params=stamp_params(cfg, "simulate", args.action),
                         action=args.action).select(OBJECTS_SCHEMA.names)
    unique_ids(args.trials, objects.column("scene_id").to_pylist())
    unseen = unseen_mask(objects, features.scene_id, cfg.balance.unseen_objects, args.trials)
    result = balance(features.scene_id, features.success, features.cog_distance,
                     action=args.action, seed=cfg.seed, test_fraction=cfg.balance.test_fraction,
                     caliper=cfg.balance.caliper, unseen=unseen)
    params = stamp_params(cfg, "balance", args.action)
    write_table(args.out, result.table(), params=params, metadata={ACTION_KEY: args.action})
    write_json(args.report, {"action": args.action,
                             "unseen_objects": list(cfg.balance.unseen_objects), **result.report})
    r = result.report
    log.info("%s: read %d scenes (%d successes, %d with an unseen object), kept %d (train %d, "
             "test %d, unseen %d); KS of COG distance %.3f before, %.3f after", args.action,
             r["available"], r["available_positives"], r["available_unseen"],
             r["train"] + r["test"] + r["unseen"], r["train"], r["test"], r["unseen"],
             r["ks_before"], r["ks_after"])


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--features", required=True, help="data/featurize/<a>/features.parquet")
    p.add_argument("--trials", required=True,
                   help="data/simulate/<a>/trials.parquet (which objects each scene holds)")
    p.add_argument("--out", required=True, help="data/balance/<a>/split.parquet")
    p.add_argument("--report", required=True, help="reports/balance/<a>.json")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
