"""Stage `evaluate`: metrics.json, the DVC plot table and the learning-curve figure, all actions."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from meansend.artifacts import write_json, write_text
from meansend.config import load_params
from meansend.learning.evaluate import (
    action_metrics,
    plot_csv,
    plot_rows,
    read_curve_csv,
    summarise,
)
from meansend.learning.figures import learning_curves_figure
from meansend.stage import run_stage, stage_parser

log = logging.getLogger("evaluate")


def main(args: argparse.Namespace) -> None:
    cfg = load_params(args.params)
    actions = args.actions or list(cfg.actions)
    spaces, level = cfg.train.spaces, cfg.evaluate.ci
    metrics, plot, curves = {}, [], {}
    for action in actions:
        cfg.action(action)
        rows = read_curve_csv(Path(args.curves) / action / "curve.csv")
        metrics[action] = action_metrics(rows, spaces, level)
        plot.extend(plot_rows(action, rows, spaces, level))
        curves[action] = {space: summarise(rows, space, level) for space in spaces}
        if not rows:
            log.warning("%s: no learning curve (too few balanced scenes): metrics are null",
                        action)
    write_json(args.metrics, metrics)
    write_text(args.plot, plot_csv(plot))
    learning_curves_figure(curves, args.figure, level)
    log.info("read the curves of %d actions; wrote %s, %s (%d points), %s", len(actions),
             args.metrics, args.plot, len(plot), args.figure)


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__, action=False)
    p.add_argument("--actions", nargs="*", default=None,
                   help="action names (default: every action of params)")
    p.add_argument("--curves", required=True,
                   help="the folder of train's curves: <curves>/<action>/curve.csv")
    p.add_argument("--metrics", required=True, help="reports/evaluate/metrics.json")
    p.add_argument("--plot", required=True, help="reports/evaluate/curves.csv (DVC plot)")
    p.add_argument("--figure", required=True, help="reports/figures/learning_curves.png")
    return p


if __name__ == "__main__":
    run_stage(main, parser())
