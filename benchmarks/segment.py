"""Benchmark of the segment stage: milliseconds per frame, colour segmentation and clouds.

    .venv/bin/python benchmarks/segment.py --frames data/render/<a>/frames.parquet
        --trials data/simulate/<a>/trials.parquet [--params params.yaml] [--count 10]

Segments the first frames of a rendered action in one process and prints the time per
frame of decoding, colour segmentation, and the whole per-scene work (with the rim filter
and back-projection).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from meansend.artifacts import iter_batches, read_metadata, read_table
from meansend.config import load_params
from meansend.render import FRAMES_SCHEMA, camera_from_metadata, decode_frame
from meansend.segmentation import (
    SegmentJob,
    known_colours,
    scene_inputs,
    segment_colours,
    segment_scene,
    trial_inputs,
)
from meansend.simulate import TRIALS_SCHEMA


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", required=True)
    parser.add_argument("--trials", required=True)
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--count", type=int, default=10)
    args = parser.parse_args()
    cfg = load_params(args.params)
    trials = trial_inputs(read_table(args.trials, TRIALS_SCHEMA), args.trials)
    job = SegmentJob(camera_from_metadata(read_metadata(args.frames), args.frames), cfg.segment,
                     known_colours())
    batch = next(iter_batches(args.frames, FRAMES_SCHEMA, batch_size=args.count))
    items = scene_inputs(batch, trials, args.frames)
    times = {"decode": [], "colour segmentation": [], "scene total": []}
    for item in items:
        t0 = time.perf_counter()
        frame = decode_frame(item.row, job.camera.intrinsics)
        t1 = time.perf_counter()
        segment_colours(frame.colour, item.targets, job.known, job.cfg)
        t2 = time.perf_counter()
        segment_scene(job, item)
        t3 = time.perf_counter()
        for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2), strict=True):
            times[key].append(1000.0 * dt)
    k = job.camera.intrinsics
    print(f"segment: {len(items)} frames at {k.width} x {k.height}, one process")
    for key, values in times.items():
        print(f"  {key:<20} {np.median(values):7.1f} ms/frame (median)")


if __name__ == "__main__":
    main()
