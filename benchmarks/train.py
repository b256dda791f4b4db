"""Benchmark of the learning stages: train (every action), evaluate and correlate, timed.

Synthetic features of the default size (`meansend.learning.synthetic`: the relation decides
the outcome by a per-action table) stand in for featurize's output, so the benchmark runs
without the simulator. The stage scripts run as `dvc repro` runs them, one process each,
with the default profile's params composed from conf/. Usage:

    python benchmarks/train.py [--scenes 300] [--workers 2] [--keep DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from meansend.artifacts import write_table, write_text
from meansend.config import load_params
from meansend.config.compose import compose_params

# The synthetic scenes and tables the tests use too (tests/fixtures, not part of the package).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.synthetic_features import synthetic_features  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(stage: str, *args: str) -> float:
    """Run `stages/<stage>.py` with `args`; its wall time in seconds."""
    start = time.perf_counter()
    subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], check=True,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def benchmark(root: Path, scenes: int, workers: int, overrides: list[str]) -> None:
    params = root / "params.yaml"
    write_text(params, compose_params(ROOT / "conf", overrides, plugins_path=ROOT))
    cfg = load_params(params)
    actions = list(cfg.actions)
    common = ["--params", str(params), "--workers", str(workers)]
    balanced = 0
    for action in actions:
        features = root / "featurize" / action / "features.parquet"
        write_table(features, synthetic_features(action, scenes, cfg.seed), params={})
        run("balance", *common, "--action", action, "--features", str(features),
            "--out", str(root / "balance" / action / "split.parquet"),
            "--report", str(root / "reports" / "balance" / f"{action}.json"))
        balanced += pq.read_metadata(root / "balance" / action / "split.parquet").num_rows
    times = {}
    for action in actions:
        times[f"train {action}"] = run(
            "train", *common, "--action", action,
            "--features", str(root / "featurize" / action / "features.parquet"),
            "--split", str(root / "balance" / action / "split.parquet"),
            "--curve", str(root / "reports" / "train" / action / "curve.csv"),
            "--models", str(root / "models" / action),
            "--calibration", str(root / "reports" / "train" / action / "calibration.json"),
            "--predictions", str(root / "train" / action / "predictions.parquet"),
            "--rerun", str(root / "rerun" / action))
    times["evaluate"] = run("evaluate", *common, "--curves", str(root / "reports" / "train"),
                            "--metrics", str(root / "reports" / "metrics.json"),
                            "--plot", str(root / "reports" / "curves.csv"),
                            "--figure", str(root / "reports" / "learning_curves.png"))
    times["correlate"] = run("correlate", *common, "--predictions", str(root / "train"),
                             "--features", str(root / "featurize"),
                             "--phi", str(root / "reports" / "phi.json"),
                             "--csv", str(root / "reports" / "phi.csv"),
                             "--figure", str(root / "reports" / "relations.png"))
    t = cfg.train
    print(f"{len(actions)} actions x {scenes} synthetic scenes ({balanced} balanced in all), "
          f"{len(t.spaces)} spaces, {t.sizes} sizes x {t.repeats} repeats, "
          f"{t.estimator['_target_'].rsplit('.', 1)[-1]} {dict(list(t.estimator.items())[1:])}, "
          f"{workers} workers")
    for name, seconds in times.items():
        print(f"  {name:<20} {seconds:6.1f} s")
    print(f"  {'total':<20} {sum(times.values()):6.1f} s  (budget 180 s on two cores)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=300, help="synthetic scenes per action")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--keep", default=None, help="write into this folder and keep it")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. train.repeats=3")
    args = parser.parse_args()
    if args.keep:
        benchmark(Path(args.keep), args.scenes, args.workers, args.overrides)
        return
    with tempfile.TemporaryDirectory() as tmp:
        benchmark(Path(tmp), args.scenes, args.workers, args.overrides)


if __name__ == "__main__":
    main()
