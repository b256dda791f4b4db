"""Benchmark of the render stage: milliseconds per Kinect frame, split into its parts.

    .venv/bin/python benchmarks/render.py [--frames 5] [--params params.yaml] [--trials PATH]

Renders scenes (the first rows of a trials.parquet, or hand-made ones on the table) at the
params' resolution in one process and prints the time per frame of the rebuild, the
TinyRenderer call, the depth noise model and the colour noise. TinyRenderer is timed both
ways, as a ratio measured on the same scenes: one pass over the whole world (the baseline),
and the render stage's way, the robot and objects alone composited over the table and floor
drawn once (`meansend.render.static_background`).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from meansend.artifacts import read_table
from meansend.config import load_params
from meansend.render import RenderJob, capture_scene, static_background
from meansend.seeding import scene_rng
from meansend.sensor import camera_from_config, render_view, true_view
from meansend.sensor.noise import kinect_depth, noisy_colour
from meansend.world import Simulator, palette, rebuild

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--trials", default=None, help="a trials.parquet to take scenes from")
    args = parser.parse_args()
    cfg = load_params(args.params)
    if args.trials:
        from meansend.simulate import TRIALS_SCHEMA

        trials = read_table(args.trials, TRIALS_SCHEMA).slice(0, args.frames).to_pylist()
    else:
        trials = handmade_trials(args.frames)
    camera = camera_from_config(cfg.render.camera)
    job = RenderJob(cfg.seed, "benchmark", cfg.simulate, cfg.render)
    t0 = time.perf_counter()
    background = static_background(job, camera)
    once = time.perf_counter() - t0
    times = {"rebuild": [], "tinyrenderer": [], "two-pass": [], "depth noise": [],
             "colour noise": []}
    with Simulator(cfg.simulate, visual=True) as sim, \
            Simulator(cfg.simulate, visual=True) as moving:
        for trial in trials:
            rng = scene_rng(cfg.seed, "benchmark", int(trial["scene_id"]), stream="render")
            t0 = time.perf_counter()
            rebuild(sim, trial)
            t1 = time.perf_counter()
            view = render_view(sim.client, camera, cfg.render.light)
            t2 = time.perf_counter()
            kinect_depth(view.depth, camera.intrinsics, cfg.render.noise, rng)
            t3 = time.perf_counter()
            noisy_colour(view.colour, cfg.render.noise.colour, rng)
            t4 = time.perf_counter()
            bodies = rebuild(moving, trial)
            t5 = time.perf_counter()
            if background is not None:
                true_view(capture_scene(moving, bodies, camera, cfg.render.light, background),
                          camera)
            t6 = time.perf_counter()
            for key, dt in zip(times, (t1 - t0, t2 - t1, t6 - t5, t3 - t2, t4 - t3), strict=True):
                times[key].append(1000.0 * dt)
    k = camera.intrinsics
    median = {key: float(np.median(values)) for key, values in times.items()}
    print(f"render: {len(trials)} frames at {k.width} x {k.height}, one process")
    for key, value in median.items():
        note = "  (robot and objects, over the table and floor)" if key == "two-pass" else ""
        print(f"  {key:<14} {value:7.1f} ms/frame (median){note}")
    if background is None:
        print("  shadows are on: the render stage draws every frame in one pass")
        return
    print(f"  background     {1000.0 * once:7.1f} ms once per worker")
    print(f"  one pass / two-pass: {median['tinyrenderer'] / median['two-pass']:.2f}x")
    stage = median["rebuild"] + median["two-pass"] + median["depth noise"] + median["colour noise"]
    print(f"  total          {stage:7.1f} ms/frame as the render stage does it "
          f"({stage + median['tinyrenderer'] - median['two-pass']:.1f} in one pass)")


if __name__ == "__main__":
    main()
