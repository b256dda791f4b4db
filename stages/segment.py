"""Stage `segment`: colour segmentation of each frame, one point cloud per object (robot frame)."""

from __future__ import annotations

import argparse
import logging

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("segment")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    from meansend.artifacts import (
        ACTION_KEY,
        read_table,
        write_json,
        write_table,
    )
    from meansend.config import load_params, stamp_params
    from meansend.recording import open_recording, recording_path, rerun_layer
    from meansend.recording.camera import log_colour_segmentation, log_points
    from meansend.segmentation import (
        POINTS_OPTIONS,
        SegmentJob,
        dropped_table,
        known_colours,
        points_table,
        scene_labels,
        segment_frames,
        segment_report,
        trial_inputs,
    )
    from meansend.sensor.frames import camera_from_metadata, codec_from_metadata, read_frames_metadata
    from meansend.simulate import TRIALS_SCHEMA

    cfg = load_params(args.params)
    cfg.action(args.action)
    trials = trial_inputs(read_table(args.trials, TRIALS_SCHEMA,
                                     params=stamp_params(cfg, "simulate", args.action),
                                     action=args.action),
                          args.trials)
    metadata = read_frames_metadata(args.frames, action=args.action,
                                    params=stamp_params(cfg, "render", args.action))
    job = SegmentJob(camera_from_metadata(metadata, args.frames), cfg.segment, known_colours(),
                     codec_from_metadata(metadata, args.frames))
    scenes = []
    with rerun_layer(args.rerun) as layer:  # replaced last: after the outputs below
        for batch in segment_frames(args.frames, trials, job, workers=args.workers,
                                    desc=f"segment {args.action}"):
            scenes.extend((item.scene_id, clouds) for item, clouds in batch)
            for item, clouds in batch:
                if item.scene_id < cfg.rerun.samples:  # dropped ones too: the images show why
                    with open_recording(args.action, item.scene_id,
                                        recording_path(layer, item.scene_id)) as rec:
                        log_colour_segmentation(rec, scene_labels(job, item))
                        for cloud in clouds:
                            log_points(rec, cloud.role, cloud.points)
        params = stamp_params(cfg, "segment", args.action)
        metadata = {ACTION_KEY: args.action}
        write_table(args.out, points_table(scenes), params=params, metadata=metadata,
                    options=POINTS_OPTIONS)
        dropped = dropped_table(scenes)
        write_table(args.dropped, dropped, params=params, metadata=metadata)
        report = segment_report(scenes)
        write_json(args.report, {"action": args.action, **report})
    log.info("%s: read %d frames, kept %d scenes, dropped %d objects %s; IoU median %.3f, "
             "5th percentile %.3f", args.action, len(scenes), report["kept_scenes"],
             dropped.num_rows, report["dropped"], report["iou"]["all"]["median"],
             report["iou"]["all"]["p5"])


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--trials", required=True, help="data/simulate/<a>/trials.parquet")
    p.add_argument("--frames", required=True, help="data/render/<a>/frames.parquet")
    p.add_argument("--out", required=True, help="data/segment/<a>/points.parquet")
    p.add_argument("--dropped", required=True, help="data/segment/<a>/dropped.parquet")
    p.add_argument("--report", required=True, help="reports/segment/<a>.json")
    p.add_argument("--rerun", required=True, help="reports/rerun/segment/<a> (one .rrd per sample)")
    return p


if __name__ == "__main__":
    run_stage(main, parser(), worker_modules=("meansend.segmentation",))
