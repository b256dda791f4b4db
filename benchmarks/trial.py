"""Benchmark of one trial's whole cost: core-seconds and bytes stored, stage by stage.

    .venv/bin/python benchmarks/trial.py [--trials 12] [--actions pull,lift] [--conf conf]

Composes the default profile from `conf/` (with `simulate.trials` set to `--trials` and no
Rerun samples), then runs the real stage scripts (`stages/<stage>.py`, their `main`) of
simulate, render, segment and featurize for each action in this process, one worker, in a
temporary folder. A warm-up chain on two trials comes first, so that imports and numba's
compilation are not counted. Each chain runs twice, on one trial per action and on
`--trials`: the difference is the cost of the extra trials (what a stage pays per trial at
the pipeline's scale), the one-trial run less one trial's share is the stage's fixed cost
(reading params and inputs, writing outputs). It prints, per stage, the core-seconds per
trial (also in reference units: `benchmarks/reference.py`, timed in the same run), the fixed
core-seconds per stage run, and the bytes per trial that the stage stores under `data/`
(at `--trials`), and ends with the line
`per trial: <X> core-s, <U> reference units, <Y> KB stored`.
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import os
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

ROOT = Path(__file__).resolve().parent.parent
STAGES = ("simulate", "render", "segment", "featurize")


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


def run_chain(modules: dict, actions: list[str], data: Path, params: Path,
              seconds: dict[str, float], stored: dict[str, int]) -> None:
    for action in actions:
        for stage in STAGES:
            argv, files = stage_argv(stage, action, data, params)
            args = modules[stage].parser().parse_args(argv)
            start = time.process_time()
            modules[stage].main(args)
            seconds[stage] += time.process_time() - start
            stored[stage] += sum(f.stat().st_size for f in files)


def compose(conf: Path, trials: int, out: Path) -> None:
    overrides = [f"simulate.trials={trials}", "rerun.samples=0"]
    out.write_text(compose_params(conf, overrides, plugins_path=ROOT), encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=12, help="trials per action (at least 2)")
    parser.add_argument("--actions", default="", help="comma-separated (default: all nine)")
    parser.add_argument("--conf", default=str(ROOT / "conf"))
    args = parser.parse_args()
    if args.trials < 2:
        parser.error("--trials: at least 2 (the cost per trial is a difference of two runs)")
    logging.basicConfig(level=logging.WARNING)
    os.environ.setdefault("TQDM_DISABLE", "1")
    modules = {stage: load_stage(stage) for stage in STAGES}
    with tempfile.TemporaryDirectory(prefix="meansend-trial-") as tmp:
        tmp = Path(tmp)
        warm, params = tmp / "warm.yaml", tmp / "params.yaml"
        compose(Path(args.conf), 2, warm)
        compose(Path(args.conf), args.trials, params)
        from meansend.config import load_params

        actions = args.actions.split(",") if args.actions else list(load_params(params).actions)
        run_chain(modules, actions[:1], tmp / "warm", warm, dict.fromkeys(STAGES, 0.0),
                  dict.fromkeys(STAGES, 0))
        one = tmp / "one.yaml"
        compose(Path(args.conf), 1, one)
        unit_before = reference_unit_seconds()
        single, _ = dict.fromkeys(STAGES, 0.0), dict.fromkeys(STAGES, 0)
        run_chain(modules, actions, tmp / "one", one, single, _)
        seconds, stored = dict.fromkeys(STAGES, 0.0), dict.fromkeys(STAGES, 0)
        run_chain(modules, actions, tmp / "data", params, seconds, stored)
        unit = min(unit_before, reference_unit_seconds())
    n = args.trials * len(actions)
    extra = n - len(actions)
    per_trial = {s: (seconds[s] - single[s]) / extra for s in STAGES}
    print(f"{n} trials ({args.trials} of each of {len(actions)} actions), one core; "
          f"reference unit {1e3 * unit:.2f} ms")
    print(f"{'stage':<10} {'core-s/trial':>12} {'ref. units':>10} {'fixed core-s/run':>16} "
          f"{'KB stored/trial':>15}")
    for stage in STAGES:
        fixed = single[stage] / len(actions) - per_trial[stage]
        print(f"{stage:<10} {per_trial[stage]:>12.4f} {per_trial[stage] / unit:>10.2f} "
              f"{fixed:>16.3f} {stored[stage] / n / 1e3:>15.1f}")
    total_s, total_b = sum(per_trial.values()), sum(stored.values()) / n
    print(f"per trial: {total_s:.4f} core-s, {total_s / unit:.2f} reference units, "
          f"{total_b / 1e3:.1f} KB stored")


if __name__ == "__main__":
    sys.exit(main())
