"""Stage `simulate`: scenes drawn, settled and acted on in pybullet; one row per trial."""

from __future__ import annotations

import argparse
import logging
from collections import Counter

from meansend.stage import run_stage, stage_parser

log = logging.getLogger("simulate")


def main(args: argparse.Namespace) -> None:
    # Imported here, not at the top: the pool's spawned workers re-import this script,
    # and should not each pay for rerun and the rest (see meansend.parallel).
    from meansend.artifacts import ACTION_KEY, write_json, write_table
    from meansend.config import load_params, stamp_params
    from meansend.recording import rerun_layer
    from meansend.recording.world import write_world_recording
    from meansend.simulate import SimulateJob, report, simulate_trials, trials_table

    cfg = load_params(args.params)
    job = SimulateJob(cfg.seed, args.action, cfg.action(args.action), cfg.simulate,
                      trace_scenes=cfg.rerun.samples)
    results = simulate_trials(job, cfg.trials(args.action), workers=args.workers)
    table = trials_table(results)
    params = stamp_params(cfg, "simulate", args.action)
    write_table(args.out, table, params=params, metadata={ACTION_KEY: args.action})
    metrics = report(table)
    write_json(args.report, metrics)
    with rerun_layer(args.rerun) as layer:
        for result in results:
            if result.trace is not None:
                write_world_recording(layer, result.row, result.trace)
    failures = Counter(r.row["failure"] for r in results)
    log.info("%s: simulated %d trials, success rate %.2f, wrote %s, %s and %d sample "
             "recordings; failures %s", args.action, len(table), metrics["success_rate"],
             args.out, args.report, sum(r.trace is not None for r in results),
             dict(sorted(failures.items())))


def parser() -> argparse.ArgumentParser:
    p = stage_parser(__doc__)
    p.add_argument("--out", required=True, help="data/simulate/<a>/trials.parquet")
    p.add_argument("--report", required=True, help="reports/simulate/<a>.json")
    p.add_argument("--rerun", required=True, help="reports/rerun/simulate/<a> (a folder)")
    return p


if __name__ == "__main__":
    run_stage(main, parser(), worker_modules=("meansend.simulate",))
