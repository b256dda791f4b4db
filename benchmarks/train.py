"""Benchmark of the learning stages: train (every action), evaluate and correlate, timed.

Synthetic features of the default size (`meansend.learning.synthetic`: the relation decides
the outcome by a per-action table) stand in for featurize's output, so the benchmark runs
without the simulator. The stage scripts run as `dvc repro` runs them, one process each,
with the default profile's params composed from conf/. Usage:

    python benchmarks/train.py [--scenes 300] [--workers 2] [--keep DIR]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from meansend.artifacts import ACTION_KEY, write_table, write_text
from meansend.config import load_params, stamp_params
from meansend.config.compose import compose_params
from meansend.learning.balance import OBJECTS_SCHEMA
from meansend.learning.seeds import learning_rng
from meansend.world.objects import CATEGORIES

# The synthetic scenes and tables the tests use too (tests/fixtures, not part of the package).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.synthetic_features import synthetic_features  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(stage: str, *args: str) -> tuple[float, float]:
    """Run `stages/<stage>.py` with `args`; its wall time and CPU time (its processes' user
    + system, in core-seconds), in seconds. On a shared machine the CPU time is the figure
    to compare: the wall time grows with the other users' load."""
    start, before = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, str(ROOT / "stages" / f"{stage}.py"), *args], check=True,
                   stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return time.perf_counter() - start, cpu


def synthetic_objects(action: str, partner: str, scenes: int, seed: int) -> pa.Table:
    """The two objects of each synthetic scene (OBJECTS_SCHEMA), drawn uniformly as simulate
    draws them, so that balance sets apart its share of unseen-object scenes."""
    rng = learning_rng(seed, action, "synthetic-objects")
    others = rng.choice(CATEGORIES[partner], scenes).tolist()
    toys = rng.choice(CATEGORIES["toy"], scenes).tolist()
    return pa.table({"scene_id": pa.array(range(scenes), pa.int64()),
                     "other_name": others, "toy_name": toys}, schema=OBJECTS_SCHEMA)


def benchmark(root: Path, scenes: int, workers: int, overrides: list[str]) -> None:
    params = root / "params.yaml"
    write_text(params, compose_params(ROOT / "conf", overrides, plugins_path=ROOT))
    cfg = load_params(params)
    actions = list(cfg.actions)
    common = ["--params", str(params), "--workers", str(workers)]
    balanced = {"train": 0, "test": 0, "unseen": 0}
    for action in actions:
        features = root / "featurize" / action / "features.parquet"
        write_table(features, synthetic_features(action, scenes, cfg.seed),
                    params=stamp_params(cfg, "featurize", action), metadata={ACTION_KEY: action})
        trials = root / "simulate" / action / "trials.parquet"
        write_table(trials, synthetic_objects(action, cfg.actions[action].partner, scenes,
                                              cfg.seed),
                    params=stamp_params(cfg, "simulate", action), metadata={ACTION_KEY: action})
        run("balance", *common, "--action", action, "--features", str(features),
            "--trials", str(trials),
            "--out", str(root / "balance" / action / "split.parquet"),
            "--report", str(root / "reports" / "balance" / f"{action}.json"))
        split = pq.read_table(root / "balance" / action / "split.parquet").column("split")
        for part in balanced:
            balanced[part] += split.to_pylist().count(part)
    times = {}
    for action in actions:
        times[f"train {action}"] = run(
            "train", *common, "--action", action,
            "--features", str(root / "featurize" / action / "features.parquet"),
            "--split", str(root / "balance" / action / "split.parquet"),
            "--curve", str(root / "reports" / "train" / action / "curve.csv"),
            "--curve-predictions", str(root / "train" / action / "curve_predictions.parquet"),
            "--models", str(root / "models" / action),
            "--calibration", str(root / "reports" / "train" / action / "calibration.json"),
            "--predictions", str(root / "train" / action / "predictions.parquet"),
            "--rerun", str(root / "rerun" / action))
    times["evaluate"] = run("evaluate", *common, "--curves", str(root / "train"),
                            "--metrics", str(root / "reports" / "metrics.json"),
                            "--unseen", str(root / "reports" / "unseen.json"),
                            "--claims", str(root / "reports" / "claims.json"),
                            "--plot", str(root / "reports" / "curves.csv"),
                            "--figure", str(root / "reports" / "learning_curves.png"),
                            "--reliability", str(root / "reports" / "reliability.png"),
                            "--unseen-figure", str(root / "reports" / "unseen.png"))
    times["correlate"] = run("correlate", *common, "--predictions", str(root / "train"),
                             "--features", str(root / "featurize"),
                             "--phi", str(root / "reports" / "phi.json"),
                             "--csv", str(root / "reports" / "phi.csv"),
                             "--figure", str(root / "reports" / "relations.png"))
    t = cfg.train
    print(f"{len(actions)} actions x {scenes} synthetic scenes (balanced, all actions: "
          f"{balanced['train']} train, {balanced['test']} test, {balanced['unseen']} unseen), "
          f"{len(t.spaces)} spaces, {t.sizes} sizes x {t.repeats} repeats, "
          f"{t.estimator['_target_'].rsplit('.', 1)[-1]} {dict(list(t.estimator.items())[1:])}, "
          f"{workers} workers")
    print(f"  {'stage':<20} {'wall s':>8} {'core-s':>8}")
    for name, (wall, cpu) in times.items():
        print(f"  {name:<20} {wall:8.1f} {cpu:8.1f}")
    chosen = [v for k, v in times.items() if k.startswith("train") or k == "evaluate"]
    wall, cpu = sum(v[0] for v in chosen), sum(v[1] for v in chosen)
    print(f"  {'train + evaluate':<20} {wall:8.1f} {cpu:8.1f}  (budget about 150 s wall on two "
          f"cores: {cpu / 2:.0f} s at full use of two idle cores)")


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
