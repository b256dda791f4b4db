"""Benchmark of the render stage: core-seconds per Kinect frame, split into its parts.

    .venv/bin/python benchmarks/render.py [--frames 6] [--params params.yaml] [--trials PATH]

Renders scenes (the first rows of a trials.parquet, or hand-made ones on the table) at the
params' resolution in one process, the render stage's way (`meansend.render.render_scene`:
a window around each object, over the table and floor drawn once), and prints the process
time per frame of the rebuild, TinyRenderer's windows and the noise model, then the same
scenes drawn whole (the region of interest off) as the baseline, each in core-seconds and
in reference units (`benchmarks/reference.py`, timed in the same run).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from meansend.artifacts import read_table
from meansend.config import load_params
from meansend.render import RenderJob, render_scene, static_background
from meansend.sensor import camera_from_config
from meansend.world import Simulator, palette, rebuild

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import reference_unit_seconds  # noqa: E402

OBJECTS = [("board", "small cube"), ("bowl", "die"), ("crate", "ball"), ("plate", "duck"),
           ("tray", "lego brick"), ("pot", "cylinder")]


def handmade_trials(n: int) -> list[dict]:
    """n trial rows with a base and a toy on the table, the arm at rest (joints at zero)."""
    rng = np.random.default_rng(0)
    rows = []
    for i in range(n):
        other, toy = OBJECTS[i % len(OBJECTS)]
        xy = rng.uniform([0.5, -0.5], [1.1, 0.5], size=(2, 2))
        rows.append({"scene_id": i, "other_name": other, "other_category": "base", "toy_name": toy,
                     "other_color": list(palette.OTHER["blue"]),
                     "toy_color": list(palette.TOY["red"]),
                     "other_position": [*xy[0], 0.0], "other_orientation": [0.0, 0.0, 0.0, 1.0],
                     "toy_position": [*xy[1], 0.0], "toy_orientation": [0.0, 0.0, 0.0, 1.0],
                     "robot_joints": [0.0] * 8})
    return rows


def time_frames(job: RenderJob, trials: list[dict]) -> dict[str, float]:
    """Median core-seconds per frame: the rebuild alone, and the whole `render_scene`."""
    camera = camera_from_config(job.render.camera)
    background = static_background(job, camera)
    rebuilds, totals, drawn = [], [], []
    with Simulator(job.simulate, visual=True) as sim:
        for trial in trials:
            t0 = time.process_time()
            rebuild(sim, trial)
            rebuilds.append(time.process_time() - t0)
        for trial in trials:
            t0 = time.process_time()
            frame = render_scene(sim, trial, camera, job, background)
            totals.append(time.process_time() - t0)
            drawn.append(sum(w.pixels for w in frame.drawn))
    k = camera.intrinsics
    return {"rebuild": float(np.median(rebuilds)), "frame": float(np.median(totals)),
            "drawn": float(np.median(drawn)) / (k.width * k.height)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=6)
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--trials", default=None, help="a trials.parquet to take scenes from")
    args = parser.parse_args()
    cfg = load_params(args.params)
    if args.trials:
        from meansend.simulate import TRIALS_SCHEMA

        trials = read_table(args.trials, TRIALS_SCHEMA).slice(0, args.frames).to_pylist()
    else:
        trials = handmade_trials(args.frames)
    job = RenderJob(cfg.seed, "benchmark", cfg.simulate, cfg.render)
    whole = dataclasses.replace(job, render=dataclasses.replace(
        cfg.render, window=dataclasses.replace(cfg.render.window, enabled=False)))
    camera = camera_from_config(cfg.render.camera)
    t0 = time.process_time()
    static_background(job, camera)
    once = time.process_time() - t0
    unit = reference_unit_seconds()
    windows = time_frames(job, trials)
    full = time_frames(whole, trials)
    unit = min(unit, reference_unit_seconds())
    k = camera.intrinsics
    print(f"render: {len(trials)} frames at {k.width} x {k.height}, one process; "
          f"reference unit {unit * 1e3:.2f} ms")

    def line(name: str, seconds: float) -> None:
        print(f"  {name:<34} {seconds:.4f} core-s/frame  {seconds / unit:6.2f} units")

    line("rebuild", windows["rebuild"])
    line(f"frame, windows ({100 * windows['drawn']:.1f}% drawn)", windows["frame"])
    line("frame, whole image (baseline)", full["frame"])
    print(f"  background (table, floor)          {once:.4f} core-s once per worker")
    print(f"  whole / windows: {full['frame'] / windows['frame']:.2f}x")


if __name__ == "__main__":
    main()
