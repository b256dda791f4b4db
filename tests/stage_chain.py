"""One action's chain of stages, simulate to train, run from their scripts' main functions.

Used by tests/test_ray.py in its own process and, for a Ray with one worker that the stage
starts itself, in a child process: `python tests/stage_chain.py PARAMS OUT ACTION WORKERS`.
"""

from __future__ import annotations

import sys
from pathlib import Path

from stage_scripts import load_stage

from meansend.stage import run_stage

STAGES = ("simulate", "render", "segment", "featurize", "balance", "train")
# the Parquet outputs of the chain, by stage (relative to its folder)
PARQUET = {"simulate": ["trials.parquet"], "render": ["frames.parquet"],
           "segment": ["points.parquet", "dropped.parquet"], "featurize": ["features.parquet"],
           "balance": ["split.parquet"], "train": ["predictions.parquet"]}


def stage_argv(name: str, params: Path, out: Path, action: str, workers: int) -> list[str]:
    """The arguments of stage `name`, its inputs and outputs under `out` as dvc.yaml lays them."""
    common = ["--params", str(params), "--action", action, "--workers", str(workers)]
    trials, frames = out / "trials.parquet", out / "frames.parquet"
    features = out / "features.parquet"
    extra = {
        "simulate": ["--out", trials, "--report", out / "simulate.json",
                     "--rerun", out / "rerun-simulate"],
        "render": ["--trials", trials, "--out", frames, "--rerun", out / "rerun-render"],
        "segment": ["--trials", trials, "--frames", frames, "--out", out / "points.parquet",
                    "--dropped", out / "dropped.parquet", "--report", out / "segment.json",
                    "--rerun", out / "rerun-segment"],
        "featurize": ["--trials", trials, "--points", out / "points.parquet", "--out", features,
                      "--rerun", out / "rerun-featurize"],
        "balance": ["--features", features, "--trials", trials, "--out", out / "split.parquet",
                    "--report", out / "balance.json"],
        "train": ["--features", features, "--split", out / "split.parquet",
                  "--curve", out / "curve.csv", "--models", out / "models",
                  "--curve-predictions", out / "curve_predictions.parquet",
                  "--calibration", out / "calibration.json",
                  "--predictions", out / "predictions.parquet", "--rerun", out / "rerun-train"],
    }[name]
    return common + [str(a) for a in extra]


def run_chain(params: Path, out: Path, action: str, workers: int,
              stages: tuple[str, ...] = STAGES) -> None:
    """Run `stages` in order, each writing under `out` (created)."""
    out.mkdir(parents=True, exist_ok=True)
    for name in stages:
        module = load_stage(name)
        run_stage(module.main, module.parser(), stage_argv(name, params, out, action, workers))


if __name__ == "__main__":
    run_chain(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], int(sys.argv[4]))
