"""The `distance` baseline against the best single threshold on the same number.

    .venv/bin/python benchmarks/distance_threshold.py [--params params.yaml] [--actions lift,pull]

Reads a finished run's data (`data/featurize`, `data/balance`, `data/train`, of the profile
that `--params` describes) and fits, on exactly the training subsets of the run's learning
curves, a decision stump on the centroid distance: the one threshold that best splits the
training scenes. It also refits the run's own estimator on the distance (its predictions must
equal the run's, which checks the alignment) and a 1-nearest-neighbour rule, the limit that a
forest of fully grown trees on one feature approaches. For each action it prints the learning
AUC and the accuracy at the largest size of 1d, 2d, 3d, `distance` and the stump, and the
paired differences `h - distance` and `h - threshold` (h = 1d, 2d, 3d) with the bootstrap
intervals and verdicts that `stages/evaluate.py` gives its claims (`claims.contrast_test`).
"""

from __future__ import annotations

import argparse

import numpy as np

from meansend.config import load_params, stamp_params
from meansend.learning.balance import read_split, split_rows
from meansend.learning.claims import Contrast, contrast_test
from meansend.learning.curves import CurveData, learning_curves, plan_fits
from meansend.learning.evaluate import read_curve_predictions, summarise_action
from meansend.learning.spaces import read_features

STUMP = {"_target_": "sklearn.tree.DecisionTreeClassifier", "max_depth": 1}
NEAREST = {"_target_": "sklearn.neighbors.KNeighborsClassifier", "n_neighbors": 1}
HISTOGRAMS = ("1d", "2d", "3d")


def distance_curves(cfg, action: str, estimators: dict[str, dict]) -> tuple[dict, dict]:
    """The run's test predictions (evaluate's PartArrays of 1d, 2d, 3d, distance) with one
    more space per `estimators` entry: that estimator's curve on the distance, fitted on the
    run's subsets with the run's random states. Returns (parts, the estimators' grids)."""
    train = cfg.train
    features = read_features(f"{cfg.paths.featurize}/{action}/features.parquet",
                             params=stamp_params(cfg, "featurize", action))
    split_path = f"{cfg.paths.balance}/{action}/split.parquet"
    split = read_split(split_path, params=stamp_params(cfg, "balance", action))
    parts = split_rows(split, features.rows_of, split_path)
    data = CurveData.from_features(features, ["distance"], parts.pool, parts.test, parts.unseen)
    fits = plan_fits(data.pool_label, ["distance"], action=action, seed=cfg.seed,
                     min_size=train.min_size, max_size=train.max_size, sizes=train.sizes,
                     repeats=train.repeats)
    run = read_curve_predictions(f"{cfg.paths.train}/{action}/curve_predictions.parquet",
                                 [*HISTOGRAMS, "distance"])
    test = run.get("test")
    if test is None:
        return {}, {}
    order = np.argsort(data.test_id, kind="stable")
    if not np.array_equal(data.test_id[order], test.scene_id):
        raise SystemExit(f"{action}: the run's test scenes are not the split's")
    sizes = list(test.sizes)
    grids = {}
    for name, estimator in estimators.items():
        grid = np.zeros((len(sizes), train.repeats, len(order)))
        for r in learning_curves(data, fits, estimator, workers=1):
            grid[sizes.index(r.n_train), r.repeat] = r.test_probability[order]
        grids[name] = grid
    return {"test": test}, grids


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--actions", default="", help="comma-separated (default: all)")
    args = parser.parse_args()
    cfg = load_params(args.params)
    actions = args.actions.split(",") if args.actions else list(cfg.actions)
    estimators = {"run": dict(cfg.train.estimator), "threshold": STUMP, "1-nn": NEAREST}
    spaces = [*HISTOGRAMS, "distance", "threshold", "1-nn"]
    for action in actions:
        parts, grids = distance_curves(cfg, action, estimators)
        if not parts:
            print(f"{action}: no learning curve (too few balanced scenes)", flush=True)
            continue
        test = parts["test"]
        if not np.allclose(grids.pop("run"), test.probability["distance"]):
            raise SystemExit(f"{action}: refitting the run's distance curve gives other "
                             "predictions (another run's data, or other params?)")
        test.probability.update(grids)
        summary = summarise_action(parts, spaces, action=action, seed=cfg.seed,
                                   level=cfg.evaluate.ci, replicates=cfg.evaluate.bootstrap,
                                   bins=cfg.evaluate.ece_bins)
        metric = {s: summary.spaces[s].metrics for s in spaces}
        print(f"{action}: {len(test.label)} test scenes; learning AUC "
              + ", ".join(f"{s} {metric[s]['learning_auc']:.3f}" for s in spaces)
              + f"; at {int(test.sizes[-1])} training scenes "
              + ", ".join(f"{s} {metric[s]['accuracy']:.3f}" for s in spaces), flush=True)
        for other in ("distance", "threshold"):
            tests = []
            for h in HISTOGRAMS:
                t = contrast_test({action: summary}, Contrast(h, other, "greater", action),
                                  action, cfg.evaluate.ci, cfg.evaluate.margin)
                low, high = t["ci95"]
                tests.append(f"{h} {t['difference']:+.3f} [{low:+.3f}, {high:+.3f}] {t['verdict']}")
            print(f"  - {other}: " + "; ".join(tests), flush=True)


if __name__ == "__main__":
    main()
