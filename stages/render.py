"""Stage `render`: each scene's initial state seen by the simulated Kinect v1."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("render")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    import numpy as np

    from meansend.artifacts import ACTION_KEY, TableWriter, check_finite, read_table, unique_ids
    from meansend.config import load_params, stamp_params
    from meansend.recording import open_recording, recording_path, rerun_layer
    from meansend.recording.camera import log_camera, log_images
    from meansend.render import RenderJob, render_frames
    from meansend.sensor import camera_from_config
    from meansend.sensor.frames import (
        FRAMES_OPTIONS,
        FRAMES_SCHEMA,
        WINDOWS_PER_ROW_GROUP,
        DepthCodec,
        frames_metadata,
        frames_table,
    )
    from meansend.simulate import TRIALS_SCHEMA

    cfg = load_params(args.params)
    cfg.action(args.action)
    trials = read_table(args.trials, TRIALS_SCHEMA, params=stamp_params(cfg, "simulate", args.action),
                        action=args.action)
    unique_ids(args.trials, trials.column("scene_id").to_pylist())
    check_finite(args.trials, trials)  # poses and joints are drawn as they are
    trials = trials.to_pylist()
    camera = camera_from_config(cfg.render.camera)
    job = RenderJob(cfg.seed, args.action, cfg.simulate, cfg.render)
    params = stamp_params(cfg, "render", args.action)
    k = camera.intrinsics
    codec = DepthCodec.of(cfg.render)
    drawn, kept = [], []  # fractions of the image, per frame
    metadata = {**frames_metadata(camera, codec), ACTION_KEY: args.action}
    with rerun_layer(args.rerun) as layer, \
            TableWriter(args.out, FRAMES_SCHEMA, params=params, metadata=metadata,
                        rows_per_group=WINDOWS_PER_ROW_GROUP, options=FRAMES_OPTIONS) as out:
        for frames in render_frames(trials, job, workers=args.workers):
            out.write(frames_table(frames, codec))
            drawn.extend(sum(w.pixels for w in f.drawn) / (k.width * k.height) for f in frames)
            kept.extend(sum(w.window.pixels for w in f.windows) / (k.width * k.height)
                        for f in frames)
            for frame in frames:
                if frame.scene_id < cfg.rerun.samples:
                    path = recording_path(layer, frame.scene_id)
                    with open_recording(args.action, frame.scene_id, path) as rec:
                        log_camera(rec, camera)
                        image = frame.whole(k)
                        log_images(rec, image.colour, image.depth, image.mask)
    log.info("%s: read %d trials, wrote %d frames (%d x %d; drew %.1f%% of the image, kept "
             "%.1f%%, medians) to %s", args.action, len(trials), len(kept), k.width, k.height,
             100 * float(np.median(drawn)) if drawn else 0.0,
             100 * float(np.median(kept)) if kept else 0.0, Path(args.out))


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--trials", required=True, help="data/simulate/<a>/trials.parquet")
    p.add_argument("--out", required=True, help="data/render/<a>/frames.parquet")
    p.add_argument("--rerun", required=True, help="reports/rerun/render/<a> (one .rrd per sample)")
    return p


if __name__ == "__main__":
    run_stage(main, parser(), worker_modules=("meansend.render",))
