"""Do the state spaces tell `inside`, `ontop` and `beside` apart? Synthetic clouds, random forest.

    .venv/bin/python benchmarks/relations.py [--scenes 150] [--folds 5] [--points 600]
    .venv/bin/python benchmarks/relations.py --real TRIALS POINTS [--real TRIALS POINTS ...]

Generates `--scenes` scenes per relation (`meansend.features.synthetic`: a toy in an open
container, on a plate, board or box, or beside one on the table; sampled surfaces with 2 mm
noise), or reads the simulated, segmented scenes of `--real` (trials.parquet and
points.parquet pairs, their `inside`, `ontop` and `beside` scenes), computes
`relational_features`, and prints the cross-validated accuracy of a random forest on each
state space: pca (18), 1d (318), 2d (243), 3d (1018).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from sklearn.model_selection import StratifiedKFold, cross_val_score
from tqdm import tqdm

from meansend.artifacts import read_table
from meansend.features import relational_features
from meansend.features.table import TRIALS_COLUMNS, scene_clouds
from meansend.segmentation import POINTS_SCHEMA

# The synthetic scenes and tables the tests use too (tests/fixtures, not part of the package).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.synthetic_scenes import RELATIONS, synthetic_scene  # noqa: E402


def synthetic(args: argparse.Namespace):
    rng = np.random.default_rng(args.seed)
    for k in tqdm(range(args.scenes * len(RELATIONS)), desc="scenes"):
        relation = RELATIONS[k % len(RELATIONS)]
        yield *synthetic_scene(rng, relation, args.points, args.points // 2), relation


def real_scenes(pairs: list[list[str]]):
    for trials_path, points_path in pairs:
        trials = read_table(trials_path, TRIALS_COLUMNS)
        relation = dict(zip(trials.column("scene_id").to_pylist(),
                            trials.column("relation").to_pylist(), strict=True))
        scenes, _ = scene_clouds(read_table(points_path, POINTS_SCHEMA), points_path)
        for scene in scenes:
            if relation[scene.scene_id] in RELATIONS:
                yield scene.other, scene.toy, relation[scene.scene_id]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=150, help="scenes per relation")
    parser.add_argument("--folds", type=int, default=5)
    parser.add_argument("--points", type=int, default=600, help="points of the other object")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--real", nargs=2, action="append", metavar=("TRIALS", "POINTS"),
                        help="a trials.parquet and points.parquet pair (repeatable)")
    args = parser.parse_args()
    rows, labels = [], []
    for a, b, relation in (real_scenes(args.real) if args.real else synthetic(args)):
        rows.append(relational_features(a, b))
        labels.append(relation)
    y = np.array(labels)
    spaces = {"pca": ("pca",), "1d": ("pca", "hist1d"), "2d": ("pca", "hist2d"),
              "3d": ("pca", "hist3d"), "hist1d alone": ("hist1d",), "hist2d alone": ("hist2d",)}
    folds = StratifiedKFold(args.folds, shuffle=True, random_state=args.seed)
    counts = ", ".join(f"{r} {np.count_nonzero(y == r)}" for r in RELATIONS)
    print(f"{len(y)} scenes ({counts}), {args.folds}-fold CV, random forest")
    for name, keys in spaces.items():
        x = np.stack([np.concatenate([r[k] for k in keys]) for r in rows])
        forest = RandomForestClassifier(n_estimators=200, random_state=args.seed, n_jobs=1)
        scores = cross_val_score(forest, x, y, cv=folds)
        print(f"{name:13s} ({x.shape[1]:4d} values): accuracy {scores.mean():.3f} "
              f"+- {scores.std():.3f}")


if __name__ == "__main__":
    main()
