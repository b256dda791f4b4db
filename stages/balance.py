"""Stage `balance`: balance one action's scenes by COG distance, then split off a test set."""

from __future__ import annotations

import argparse
import logging

from meansend.artifacts import write_json, write_table
from meansend.config import load_params, stamp_params
from meansend.learning.balance import balance
from meansend.learning.spaces import read_features
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("balance")


def main(args: argparse.Namespace) -> None:
    cfg = load_params(args.params)
    cfg.action(args.action)
    features = read_features(args.features, params=stamp_params(cfg, "featurize", args.action))
    result = balance(features.scene_id, features.success, features.cog_distance,
                     action=args.action, seed=cfg.seed, test_fraction=cfg.balance.test_fraction,
                     caliper=cfg.balance.caliper)
    params = stamp_params(cfg, "balance", args.action)
    write_table(args.out, result.table(), params=params, metadata={"meansend.action": args.action})
    write_json(args.report, {"action": args.action, **result.report})
    r = result.report
    log.info("%s: read %d scenes (%d successes), kept %d (train %d, test %d); "
             "KS of COG distance %.3f before, %.3f after", args.action, r["available"],
             r["available_positives"], r["train"] + r["test"], r["train"], r["test"],
             r["ks_before"], r["ks_after"])


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--features", required=True, help="data/featurize/<a>/features.parquet")
    p.add_argument("--out", required=True, help="data/balance/<a>/split.parquet")
    p.add_argument("--report", required=True, help="reports/balance/<a>.json")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
