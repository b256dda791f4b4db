"""Benchmark: `relational_features` (fast method) against the numpy all-pairs reference.

    .venv/bin/python benchmarks/featurize.py [--points 5000] [--repeats 3]

On clouds of `--points` points each (a toy on a plate, a toy in a bowl, and two Gaussian
blobs), times both methods in the same run, after a warm-up call that compiles (timed apart),
and prints the ratio and the L1 distances between their histograms.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

from meansend.config.featurize import FeaturizeConfig
from meansend.features import relational_features

# The synthetic scenes and tables the tests use too (tests/fixtures, not part of the package).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.synthetic_scenes import synthetic_scene  # noqa: E402


def clouds(name: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    if name == "blobs":
        return rng.normal(0, 0.05, (n, 3)), rng.normal(0, 0.05, (n, 3)) + [0.0, 0.0, 0.1]
    return synthetic_scene(rng, name, n, n)


def best_of(repeats: int, fn) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    fast, exact = FeaturizeConfig(method="fast"), FeaturizeConfig(method="exact")
    start = time.perf_counter()
    relational_features(*clouds("blobs", 50), fast)
    print(f"warm-up (compile or load the numba cache): {time.perf_counter() - start:.2f} s; "
          f"{numba.get_num_threads()} threads")
    for name in ("ontop", "inside", "blobs"):
        a, b = clouds(name, args.points)
        t_fast = best_of(args.repeats, lambda a=a, b=b: relational_features(a, b, fast))
        start = time.perf_counter()
        reference = relational_features(a, b, exact)
        t_exact = time.perf_counter() - start
        result = relational_features(a, b, fast)
        l1 = {k: float(np.abs(result[k] - reference[k]).sum()) for k in reference if k != "pca"}
        print(f"{name:7s} 2 x {args.points} points: fast {t_fast * 1e3:7.1f} ms, "
              f"all-pairs numpy {t_exact:6.2f} s, ratio {t_exact / t_fast:5.1f}x; "
              f"L1 " + ", ".join(f"{k} {v:.1e}" for k, v in l1.items()))


if __name__ == "__main__":
    main()
