"""Benchmark of the segment stage: core-seconds per frame, colour segmentation and clouds.

    .venv/bin/python benchmarks/segment.py --frames data/render/<a>/frames.parquet
        --trials data/simulate/<a>/trials.parquet [--params params.yaml] [--count 10]

Segments the first `--count` frames of a rendered action in one process and prints the
process time per frame of reading and decoding them, the colour segmentation, and the whole
per-scene work (with the rim filter and back-projection), in core-seconds and in reference
units (`benchmarks/reference.py`, timed in the same run).
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

from meansend.artifacts import read_table
from meansend.config import load_params
from meansend.segmentation import (
    SegmentJob,
    known_colours,
    scene_input,
    segment_colours,
    segment_scene,
    trial_inputs,
)
from meansend.sensor.frames import (
    camera_from_metadata,
    codec_from_metadata,
    iter_frames,
    read_frames_metadata,
)
from meansend.simulate import TRIALS_SCHEMA

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import reference_unit_seconds  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", required=True)
    parser.add_argument("--trials", required=True)
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--count", type=int, default=10)
    args = parser.parse_args()
    cfg = load_params(args.params)
    trials = trial_inputs(read_table(args.trials, TRIALS_SCHEMA), args.trials)
    metadata = read_frames_metadata(args.frames)  # any action's, any params': the version checked
    job = SegmentJob(camera_from_metadata(metadata, args.frames), cfg.segment, known_colours(),
                     codec_from_metadata(metadata, args.frames))
    unit = reference_unit_seconds()
    def read(count: int) -> list:
        return list(itertools.islice(iter_frames(args.frames, job.camera.intrinsics, job.codec),
                                     count))

    read(1)  # pyarrow's first read pays for its own start
    t0 = time.process_time()
    frames = read(args.count)
    decode = (time.process_time() - t0) / len(frames)
    items = [scene_input(frame, trials, args.frames) for frame in frames]
    times: dict[str, list[float]] = {"colour segmentation": [], "scene total": []}
    for item in items:
        t0 = time.process_time()
        for window in item.frame.windows:
            segment_colours(window.colour, item.targets, job.known, job.cfg)
        t1 = time.process_time()
        segment_scene(job, item)
        t2 = time.process_time()
        times["colour segmentation"].append(t1 - t0)
        times["scene total"].append(t2 - t1)
    unit = min(unit, reference_unit_seconds())
    k = job.camera.intrinsics
    kept = np.median([sum(w.window.pixels for w in f.windows) for f in frames]) / (k.width * k.height)
    print(f"segment: {len(items)} frames at {k.width} x {k.height} ({100 * kept:.1f}% kept, "
          f"median), one process; reference unit {unit * 1e3:.2f} ms")
    print(f"  {'read and decode':<20} {decode:.4f} core-s/frame  {decode / unit:6.2f} units (mean)")
    for key, values in times.items():
        median = float(np.median(values))
        print(f"  {key:<20} {median:.4f} core-s/frame  {median / unit:6.2f} units (median)")
    total = decode + float(np.median(times["scene total"]))
    print(f"  {'per frame':<20} {total:.4f} core-s/frame  {total / unit:6.2f} units")


if __name__ == "__main__":
    main()
