"""Benchmark of the simulate stage: trials per core-second and where the time goes.

Runs `--trials` scenes of each action in this process (one core) and prints, per action
and in all, the core-seconds per trial spent settling the scene (drawing, building,
settling, relation) and acting (the motion and the measurement), and trials per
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
          f"{'trials/core-s':>13}")
    total_settle = total_act = 0.0
    total = 0
    start = time.process_time()
    for action in actions:
        job = SimulateJob(cfg.seed, action, cfg.action(action), cfg.simulate)
        results = simulate_trials(job, args.trials, workers=1)
        settle = sum(r.settle_s for r in results) / len(results)
        act = sum(r.act_s for r in results) / len(results)
        total_settle += settle * len(results)
        total_act += act * len(results)
        total += len(results)
        print(f"{action:<12} {len(results):>6} {settle:>9.3f} {act:>7.3f} {settle + act:>7.3f} "
              f"{1.0 / (settle + act):>13.1f}")
    core = time.process_time() - start
    print(f"{'all':<12} {total:>6} {total_settle / total:>9.3f} {total_act / total:>7.3f} "
          f"{(total_settle + total_act) / total:>7.3f} {total / (total_settle + total_act):>13.1f}")
    print(f"process time including set-up: {core:.1f} core-s, {total / core:.1f} trials/core-s")
    unit = min(unit, reference_unit_seconds())
    per_trial = (total_settle + total_act) / total
    print(f"reference unit {unit * 1e3:.2f} ms; per trial: {per_trial:.4f} core-s, "
          f"{per_trial / unit:.2f} reference units")


if __name__ == "__main__":
    main()
