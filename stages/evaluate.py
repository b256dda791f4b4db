"""Stage `evaluate`: metrics, claims and unseen-object scores with bootstrap intervals, the
DVC plot table and the figures, all actions."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from meansend.artifacts import write_json, write_text
from meansend.config import load_params, stamp_params
from meansend.learning.claims import judge
from meansend.learning.evaluate import (
    plot_csv,
    plot_rows,
    read_curve_predictions,
    summarise_action,
    unseen_report,
)
from meansend.learning.figures import learning_curves_figure, reliability_figure, unseen_figure
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("evaluate")


def main(args: argparse.Namespace) -> None:
    cfg = load_params(args.params)
    actions = args.actions or list(cfg.actions)
    spaces, e = cfg.train.spaces, cfg.evaluate
    summaries = {}
    for action in actions:
        cfg.action(action)
        parts = read_curve_predictions(
            Path(args.curves) / action / "curve_predictions.parquet", spaces, action,
            params=stamp_params(cfg, "train", action))
        summaries[action] = summarise_action(parts, spaces, action=action, seed=cfg.seed,
                                             level=e.ci, replicates=e.bootstrap, bins=e.ece_bins)
        if not summaries[action].n_test:
            log.warning("%s: no learning curve (too few balanced scenes): metrics are null",
                        action)
    metrics = {a: {s: v.metrics for s, v in m.spaces.items()} for a, m in summaries.items()}
    unseen = unseen_report(summaries)
    claims = judge(summaries, level=e.ci, margin=e.margin)
    write_json(args.metrics, metrics)
    write_json(args.unseen, unseen)
    write_json(args.claims, claims)
    write_text(args.plot, plot_csv([r for a, m in summaries.items() for r in plot_rows(a, m)]))
    learning_curves_figure({a: {s: v.points for s, v in m.spaces.items()}
                            for a, m in summaries.items()}, args.figure, e.ci)
    reliability_figure({a: {s: v.reliability for s, v in m.spaces.items()}
                        for a, m in summaries.items()}, args.reliability)
    unseen_figure(metrics, unseen, args.unseen_figure, e.ci)
    verdicts = ", ".join(f"{c['claim']} {c['verdict']}" for c in claims["claims"])
    log.info("read the curves of %d actions (%d with unseen-object scenes); wrote %s, %s, %s, "
             "%s and 3 figures; claims: %s", len(actions), len(unseen), args.metrics,
             args.unseen, args.claims, args.plot, verdicts)


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__, action=False)
    p.add_argument("--actions", nargs="*", default=None,
                   help="action names (default: every action of params)")
    p.add_argument("--curves", required=True, help="the folder of train's curve predictions: "
                   "<curves>/<action>/curve_predictions.parquet")
    p.add_argument("--metrics", required=True, help="reports/evaluate/metrics.json")
    p.add_argument("--unseen", required=True, help="reports/evaluate/unseen.json")
    p.add_argument("--claims", required=True, help="reports/evaluate/claims.json")
    p.add_argument("--plot", required=True, help="reports/evaluate/curves.csv (DVC plot)")
    p.add_argument("--figure", required=True, help="reports/figures/learning_curves.png")
    p.add_argument("--reliability", required=True, help="reports/figures/reliability.png")
    p.add_argument("--unseen-figure", required=True, help="reports/figures/unseen.png")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
