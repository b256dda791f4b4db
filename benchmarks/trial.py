"""Benchmark of one trial's whole cost: core-seconds and bytes stored, stage by stage.

    .venv/bin/python benchmarks/trial.py [--trials 16] [--actions pull,lift] [--conf conf]

Composes the default profile from `conf/` (with `simulate.trials` set and no Rerun
samples), then runs the real stage scripts (`stages/<stage>.py`, their `main`) of simulate,
render, segment and featurize for each action in this process, one worker, in a temporary
folder. A warm-up chain on two trials comes first, so that imports and numba's compilation
are not counted. Each action's chain runs on `--trials` trials (the base run) and on twice
as many (the full run): the difference is the cost of the extra trials, whole chunks of
every stage, so that what a stage pays per chunk (a pybullet client, the robot loaded)
counts in its share, as at the pipeline's scale; the base run less its trials' share is the
stage's fixed cost (reading params and inputs, writing outputs). The two runs of an action
go base, full, full, base, back to back, with the reference workload
(`benchmarks/reference.py`) timed before, between and after them, and each run is measured
against the mean of the two timings around it: the machine's speed changes within a run, by
half from one minute to the next on a shared machine, and a drift that is linear over an
action's four runs cancels in the difference (when the base runs of every action came
first and the full runs after them, the fixed costs could come out negative). It prints,
per stage, the core-seconds per trial (also in reference units), the fixed core-seconds per
stage run, and the bytes per trial that the stage stores under `data/` (in the full run),
and ends with the line
`per trial: <X> core-s, <U> reference units, <Y> KB stored`.
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

# One numba thread, as in the pipeline at scale: featurize then runs a worker per core, each
# single-threaded (meansend.features.table); two threads in one process on a busy machine
# spend most of their extra CPU time waiting for each other.
os.environ["NUMBA_NUM_THREADS"] = "1"

from reference import reference_unit_seconds  # noqa: E402

from meansend.config.compose import compose_params  # noqa: E402
from meansend.render import SCENES_PER_CHUNK  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STAGES = ("simulate", "render", "segment", "featurize")
CHUNK = SCENES_PER_CHUNK  # render's and segment's frames a chunk; simulate's 8 trials divide it


def load_stage(name: str):
    spec = importlib.util.spec_from_file_location(f"stage_{name}", ROOT / "stages" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stage_argv(stage: str, action: str, data: Path, params: Path) -> tuple[list[str], list[Path]]:
    """The arguments dvc.yaml gives `stage` for `action`, under `data`, and the files it stores."""
    d = {s: data / s / action for s in STAGES}
    rerun = data / "rerun" / stage / action
    common = ["--action", action, "--params", str(params), "--workers", "1", "--rerun", str(rerun)]
    trials = d["simulate"] / "trials.parquet"
    if stage == "simulate":
        return common + ["--out", str(trials), "--report", str(data / "reports" / f"{action}.json")], \
            [trials]
    frames = d["render"] / "frames.parquet"
    if stage == "render":
        return common + ["--trials", str(trials), "--out", str(frames)], [frames]
    points, dropped = d["segment"] / "points.parquet", d["segment"] / "dropped.parquet"
    if stage == "segment":
        return common + ["--trials", str(trials), "--frames", str(frames), "--out", str(points),
                         "--dropped", str(dropped),
                         "--report", str(data / "reports" / f"segment-{action}.json")], \
            [points, dropped]
    features = d["featurize"] / "features.parquet"
    return common + ["--trials", str(trials), "--points", str(points), "--out", str(features)], \
        [features]


def run_chain(modules: dict, action: str, data: Path, params: Path,
              stored: dict[str, int] | None = None) -> dict[str, float]:
    """Run the four stages of `action`; returns their core-seconds and, given `stored`, adds
    their files' bytes to it."""
    spent = dict.fromkeys(STAGES, 0.0)
    for stage in STAGES:
        argv, files = stage_argv(stage, action, data, params)
        args = modules[stage].parser().parse_args(argv)
        start = time.process_time()
        modules[stage].main(args)
        spent[stage] = time.process_time() - start
        if stored is not None:
            stored[stage] += sum(f.stat().st_size for f in files)
    return spent


def measure_action(modules: dict, action: str, tmp: Path, base: Path, full: Path,
                   stored: dict[str, int]) -> tuple[dict, dict, list[float]]:
    """One action's chain on the base and the full run in the order base, full, full, base,
    the reference timed before, between and after them: a drift of the machine's speed that
    is linear over the four cancels in the difference of the full and the base runs.
    Returns the core-seconds and reference units of each stage ({"base": ..., "full": ...},
    the mean of the two runs of each) and the reference timings."""
    units = [reference_unit_seconds()]
    seconds = {run: dict.fromkeys(STAGES, 0.0) for run in ("base", "full")}
    scaled = {run: dict.fromkeys(STAGES, 0.0) for run in ("base", "full")}
    for i, run in enumerate(("base", "full", "full", "base")):
        params = base if run == "base" else full
        spent = run_chain(modules, action, tmp / f"{run}-{i}", params,
                          stored if (run == "full" and i == 1) else None)
        units.append(reference_unit_seconds())
        unit = statistics.mean(units[-2:])
        for stage in STAGES:
            seconds[run][stage] += spent[stage] / 2
            scaled[run][stage] += spent[stage] / unit / 2
    return seconds, scaled, units


def compose(conf: Path, trials: int, out: Path) -> None:
    overrides = [f"simulate.trials={trials}", "rerun.samples=0"]
    out.write_text(compose_params(conf, overrides, plugins_path=ROOT), encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=CHUNK,
                        help=f"trials per action of the base run, a multiple of {CHUNK} "
                             "(the full run has twice as many)")
    parser.add_argument("--actions", default="", help="comma-separated (default: all nine)")
    parser.add_argument("--conf", default=str(ROOT / "conf"))
    args = parser.parse_args()
    if args.trials < CHUNK or args.trials % CHUNK:
        parser.error(f"--trials: a positive multiple of {CHUNK}, so that the extra trials fill "
                     "whole chunks of every stage (simulate's 8 trials, render's and segment's "
                     f"{CHUNK} frames) and pay their share of what each chunk costs")
    logging.basicConfig(level=logging.WARNING)
    os.environ.setdefault("TQDM_DISABLE", "1")
    modules = {stage: load_stage(stage) for stage in STAGES}
    with tempfile.TemporaryDirectory(prefix="meansend-trial-") as tmp:
        tmp = Path(tmp)
        warm, base, full = tmp / "warm.yaml", tmp / "base.yaml", tmp / "full.yaml"
        compose(Path(args.conf), 2, warm)
        compose(Path(args.conf), args.trials, base)
        compose(Path(args.conf), 2 * args.trials, full)
        from meansend.config import load_params

        actions = args.actions.split(",") if args.actions else list(load_params(full).actions)
        run_chain(modules, actions[0], tmp / "warm", warm)
        first, first_units = dict.fromkeys(STAGES, 0.0), dict.fromkeys(STAGES, 0.0)
        seconds, scaled = dict.fromkeys(STAGES, 0.0), dict.fromkeys(STAGES, 0.0)
        stored, units = dict.fromkeys(STAGES, 0), []
        for action in actions:
            spent, in_units, timings = measure_action(modules, action, tmp / action, base, full,
                                                      stored)
            units += timings
            for stage in STAGES:
                first[stage] += spent["base"][stage]
                seconds[stage] += spent["full"][stage]
                first_units[stage] += in_units["base"][stage]
                scaled[stage] += in_units["full"][stage]
    n = 2 * args.trials * len(actions)
    extra = args.trials * len(actions)
    per_trial = {s: (seconds[s] - first[s]) / extra for s in STAGES}
    per_unit = {s: (scaled[s] - first_units[s]) / extra for s in STAGES}
    which = actions[0] if len(actions) == 1 else f"each of {len(actions)} actions"
    print(f"{extra} trials ({args.trials} of {which}) against {n}, one "
          f"core; reference unit {1e3 * statistics.median(units):.2f} ms (the median of "
          f"{len(units)}, timed around each action's chain: {1e3 * min(units):.2f} to "
          f"{1e3 * max(units):.2f})")
    print(f"{'stage':<10} {'core-s/trial':>12} {'ref. units':>10} {'fixed core-s/run':>16} "
          f"{'KB stored/trial':>15}")
    for stage in STAGES:
        fixed = first[stage] / len(actions) - args.trials * per_trial[stage]
        print(f"{stage:<10} {per_trial[stage]:>12.4f} {per_unit[stage]:>10.2f} "
              f"{fixed:>16.3f} {stored[stage] / n / 1e3:>15.1f}")
    total_s, total_u, total_b = (sum(per_trial.values()), sum(per_unit.values()),
                                 sum(stored.values()) / n)
    print(f"per trial: {total_s:.4f} core-s, {total_u:.2f} reference units, "
          f"{total_b / 1e3:.1f} KB stored")


if __name__ == "__main__":
    sys.exit(main())
