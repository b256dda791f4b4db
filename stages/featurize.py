"""Stage `featurize`: PCA state and relational histograms of each scene's two point clouds."""

from __future__ import annotations

import argparse
import json
import logging

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("featurize")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    from meansend.artifacts import ACTION_KEY, read_table, write_table
    from meansend.config import load_params, stamp_params
    from meansend.features import pca_state
    from meansend.features.table import FEATURES_OPTIONS, TRIALS_COLUMNS, featurize
    from meansend.recording import open_recording, recording_path, rerun_layer
    from meansend.recording.pca import log_pca_box
    from meansend.segmentation import POINTS_SCHEMA

    cfg = load_params(args.params)
    cfg.action(args.action)
    trials = read_table(args.trials, TRIALS_COLUMNS,
                        params=stamp_params(cfg, "simulate", args.action), action=args.action)
    points = read_table(args.points, POINTS_SCHEMA,
                        params=stamp_params(cfg, "segment", args.action), action=args.action)
    table, scenes, dropped = featurize(trials, points, cfg.featurize, workers=args.workers,
                                       points_source=args.points, trials_source=args.trials)
    # the dropped scenes and why, recorded in the file itself (no key when there are none,
    # so that a run without drops writes the bytes it always did)
    metadata = {ACTION_KEY: args.action}
    if dropped:
        metadata["meansend.dropped"] = json.dumps({str(k): v for k, v in dropped.items()})
    write_table(args.out, table, params=stamp_params(cfg, "featurize", args.action),
                metadata=metadata, options=FEATURES_OPTIONS)
    samples = [s for s in scenes if s.scene_id < cfg.rerun.samples]
    with rerun_layer(args.rerun) as layer:
        for scene in samples:
            with open_recording(args.action, scene.scene_id,
                                recording_path(layer, scene.scene_id)) as rec:
                log_pca_box(rec, "other", pca_state(scene.other))
                log_pca_box(rec, "toy", pca_state(scene.toy))
    log.info("%s: read %d trials and %d points; wrote %d scenes' features to %s, "
             "%d recordings to %s", args.action, trials.num_rows, points.num_rows,
             table.num_rows, args.out, len(samples), args.rerun)


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--trials", required=True, help="data/simulate/<a>/trials.parquet")
    p.add_argument("--points", required=True, help="data/segment/<a>/points.parquet")
    p.add_argument("--out", required=True, help="data/featurize/<a>/features.parquet")
    p.add_argument("--rerun", required=True, help="reports/rerun/featurize/<a>")
    return p


if __name__ == "__main__":
    run_stage(main, parser(), worker_modules=("meansend.features.table",))
