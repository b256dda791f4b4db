"""Benchmark of the simulate stage: core-seconds and physics steps per trial, and where they go.

Runs `--trials` scenes of each action in this process (one core) and prints, per action
and in all, the core-seconds and physics steps per trial spent settling the scene (drawing,
building, settling, relation) and acting (the motion and the measurement), and trials per
core-second. The reference workload (`benchmarks/reference.py`) is timed before and after
the trials, and the core-seconds per trial are also given in its units (the better of the
two timings). Usage: python benchmarks/simulate.py [--params params.yaml] [--trials 8]
[--actions pull,push].
"""

from __future__ import annotations

import argparse
import time

from reference import reference_unit_seconds

from meansend.config import load_params
from meansend.simulate import SimulateJob, simulate_trials


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--trials", type=int, default=8, help="trials per action")
    parser.add_argument("--actions", default="", help="comma-separated (default: all)")
    args = parser.parse_args()
    cfg = load_params(args.params)
    actions = args.actions.split(",") if args.actions else list(cfg.actions)
    unit = reference_unit_seconds()
    print(f"{'action':<12} {'trials':>6} {'settle s':>9} {'act s':>7} {'core-s':>7} "
          f"{'trials/core-s':>13} {'settle steps':>12} {'act steps':>9}")
    sums = {"settle_s": 0.0, "act_s": 0.0, "settle_steps": 0, "act_steps": 0}
    total = 0
    start = time.process_time()
    for action in actions:
        job = SimulateJob(cfg.seed, action, cfg.action(action), cfg.simulate)
        results = simulate_trials(job, args.trials, workers=1)
        mean = {k: sum(getattr(r, k) for r in results) / len(results) for k in sums}
        for k in sums:
            sums[k] += mean[k] * len(results)
        total += len(results)
        _row(action, len(results), mean)
    _row("all", total, {k: v / total for k, v in sums.items()})
    core = time.process_time() - start
    print(f"process time including set-up: {core:.1f} core-s, {total / core:.1f} trials/core-s")
    unit = min(unit, reference_unit_seconds())
    per_trial = (sums["settle_s"] + sums["act_s"]) / total
    print(f"reference unit {unit * 1e3:.2f} ms; per trial: {per_trial:.4f} core-s, "
          f"{per_trial / unit:.2f} reference units")


def _row(name: str, trials: int, mean: dict[str, float]) -> None:
    core = mean["settle_s"] + mean["act_s"]
    print(f"{name:<12} {trials:>6} {mean['settle_s']:>9.3f} {mean['act_s']:>7.3f} {core:>7.3f} "
          f"{1.0 / core:>13.1f} {mean['settle_steps']:>12.0f} {mean['act_steps']:>9.0f}")


if __name__ == "__main__":
    main()
