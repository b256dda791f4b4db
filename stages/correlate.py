"""Stage `correlate`: phi between each action's predicted success and each relation (Fig. 7)."""

from __future__ import annotations

import argparse
import logging
import math
from pathlib import Path

from meansend.artifacts import read_table, write_json, write_text
from meansend.config import load_params, stamp_params
from meansend.learning.correlate import phi_csv, relation_phi
from meansend.learning.figures import relations_figure
from meansend.learning.models import PREDICTIONS_SCHEMA
from meansend.learning.seeds import learning_rng
from meansend.learning.spaces import read_features
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("correlate")


def main(args: argparse.Namespace) -> None:
    cfg = load_params(args.params)
    space, threshold = cfg.correlate.space, cfg.correlate.threshold  # a space of train.spaces
    actions = args.actions or list(cfg.actions)
    table = {}
    for action in actions:
        cfg.action(action)
        source = Path(args.predictions) / action / "predictions.parquet"
        predictions = read_table(source, PREDICTIONS_SCHEMA, params=stamp_params(cfg, "train", action),
                                 action=action)
        features = read_features(Path(args.features) / action / "features.parquet",
                                 params=stamp_params(cfg, "featurize", action), action=action)
        table[action] = relation_phi(predictions, features, space, threshold, str(source),
                                     rng=learning_rng(cfg.seed, action, "bootstrap", 3),
                                     replicates=cfg.evaluate.bootstrap, level=cfg.evaluate.ci)
    phi = {action: {v.relation: round(v.phi, 6) for v in values}
           for action, values in table.items()}
    undefined = [f"{a}/{r}" for a, values in phi.items() for r, v in values.items()
                 if not math.isfinite(v)]
    if undefined:
        log.warning("phi undefined (a constant column on the test scenes), written as null: %s",
                    ", ".join(undefined))
    write_json(args.phi, phi)
    write_text(args.csv, phi_csv(table))
    relations_figure({a: {r: v if math.isfinite(v) else None for r, v in values.items()}
                      for a, values in phi.items()}, args.figure, space)
    log.info("read the %s predictions of %d actions; wrote %s, %s, %s (%d undefined)", space,
             len(actions), args.phi, args.csv, args.figure, len(undefined))


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__, action=False)
    p.add_argument("--actions", nargs="*", default=None,
                   help="action names (default: every action of params)")
    p.add_argument("--predictions", required=True,
                   help="the folder of train's predictions: <dir>/<action>/predictions.parquet")
    p.add_argument("--features", required=True,
                   help="the folder of featurize's outputs: <dir>/<action>/features.parquet")
    p.add_argument("--phi", required=True, help="reports/correlate/phi.json")
    p.add_argument("--csv", required=True, help="reports/correlate/phi.csv")
    p.add_argument("--figure", required=True, help="reports/figures/relations.png")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
