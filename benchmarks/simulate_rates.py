"""Success by relation of a fresh simulate run against the reports committed at a revision.

    .venv/bin/python benchmarks/simulate_rates.py [--rev HEAD] [--trials 300] [--workers 2]
        [--actions pull,push] [--params params.yaml]

Runs `--trials` trials of each action with the library (as the stage does, without writing
anything) and prints, per action and relation, the committed `reports/simulate/<a>.json`
rate of revision `--rev` beside the new one. Cells with at least 30 trials on both sides
that differ by more than 0.05 are marked `!!`; the last line gives the largest difference.
A change to the physics or the motor programs should keep every marked cell explained.
"""

from __future__ import annotations

import argparse
import json
import subprocess

from meansend.config import load_params
from meansend.simulate import SimulateJob, report, simulate_trials, trials_table

MIN_TRIALS = 30
TOLERANCE = 0.05


def committed(rev: str, action: str) -> dict:
    text = subprocess.run(["git", "show", f"{rev}:reports/simulate/{action}.json"],
                          capture_output=True, text=True, check=True).stdout
    return json.loads(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="HEAD", help="the git revision of the old reports")
    parser.add_argument("--trials", type=int, default=300, help="trials per action")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--actions", default="", help="comma-separated (default: all)")
    parser.add_argument("--params", default="params.yaml")
    args = parser.parse_args()
    cfg = load_params(args.params)
    actions = args.actions.split(",") if args.actions else list(cfg.actions)
    worst = 0.0
    for action in actions:
        old = committed(args.rev, action)
        job = SimulateJob(cfg.seed, action, cfg.action(action), cfg.simulate)
        new = report(trials_table(simulate_trials(job, args.trials, workers=args.workers)))
        cells = []
        for rel, o in old["by_relation"].items():
            n = new["by_relation"][rel]
            if not (o["trials"] and n["trials"]):
                continue
            delta = n["success"] / n["trials"] - o["success"] / o["trials"]
            counted = min(o["trials"], n["trials"]) >= MIN_TRIALS
            if counted:
                worst = max(worst, abs(delta))
            mark = " !!" if counted and abs(delta) > TOLERANCE else ""
            cells.append(f"{rel} {o['success']}/{o['trials']} -> {n['success']}/{n['trials']} "
                         f"({delta:+.3f}){mark}")
        print(f"{action:<11} {old['success_rate']:.3f} -> {new['success_rate']:.3f} | "
              + " | ".join(cells), flush=True)
    print(f"largest difference in cells with >= {MIN_TRIALS} trials: {worst:.3f}")


if __name__ == "__main__":
    main()
