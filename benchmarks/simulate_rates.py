"""Success by relation of a fresh simulate run against the reports committed at a revision.

    .venv/bin/python benchmarks/simulate_rates.py [--rev HEAD] [--trials 300] [--workers 2]
        [--actions pull,push] [--params params.yaml] [--baseline data/simulate]

Runs `--trials` trials of each action with the library (as the stage does, without writing
anything) and prints, per action and relation, the committed `reports/simulate/<a>.json`
rate of revision `--rev` beside the new one. Cells with at least 30 trials on both sides
that differ by more than 0.05 are marked `!!`; the last line gives the largest difference.
A change to the physics or the motor programs should keep every marked cell explained.

Trajectories are chaotic: a change of the last bit of one joint target flips a few outcomes
in every action, so even a change with no effect moves some cells by about 0.05 at 700
trials. `--baseline DIR` (the old run's `<a>/trials.parquet`, e.g. `data/simulate` after a
`make repro` of the old code) compares scene by scene instead: the old rates are those of
the same scenes, and each cell also gives the outcomes lost and gained among the scenes in
it for both runs, and McNemar's exact two-sided p of the difference (a binomial test of the
lost among the flipped). A change is chance when the flips go both ways about equally; a
marked cell whose p is below 0.05 over the number of cells compared (Bonferroni) is marked
`!! systematic`, and so is one within 0.05 whose p is that low. A change can also move every
cell of an action a little the same way: each action's line also pools its scenes (the same
scene in both runs, whatever relation it settled in), with McNemar's p against the same
level over the number of actions. The last lines give the largest difference, the smallest
p and the flips.
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

import pyarrow.parquet as pq
from scipy.stats import binomtest

from meansend.config import load_params
from meansend.simulate import SimulateJob, report, simulate_trials, trials_table

MIN_TRIALS = 30
TOLERANCE = 0.05


def committed(rev: str, action: str) -> dict:
    done = subprocess.run(["git", "show", f"{rev}:reports/simulate/{action}.json"],
                          capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"--rev {rev}: {(done.stderr.strip().splitlines() or ['git show failed'])[0]}")
    return json.loads(done.stdout)


def paired(old, new) -> dict[str, dict[str, int]]:
    """Per relation of the old run: its scenes (`trials`) that the new run also has with the
    same relation (`both`), their successes in the old and the new run, and the outcomes
    lost and gained. old, new: tables with scene_id, relation and success."""
    before = {scene: (rel, ok) for scene, rel, ok in _outcomes(old)}
    cells: dict[str, dict[str, int]] = {}
    for scene, rel, ok in _outcomes(new):
        if scene not in before:
            continue
        old_rel, old_ok = before[scene]
        cell = cells.setdefault(old_rel, dict.fromkeys(
            ("trials", "both", "old", "new", "lost", "gained"), 0))
        cell["trials"] += 1
        if rel != old_rel:
            continue
        cell["both"] += 1
        cell["old"] += int(old_ok)
        cell["new"] += int(ok)
        cell["lost"] += int(old_ok and not ok)
        cell["gained"] += int(ok and not old_ok)
    return cells


def pooled(old, new) -> dict[str, int]:
    """All scenes of both runs, whatever relation each settled in: `both` (their number),
    `old` and `new` successes, outcomes `lost` and `gained`."""
    before = {scene: ok for scene, _, ok in _outcomes(old)}
    pairs = [(before[scene], ok) for scene, _, ok in _outcomes(new) if scene in before]
    return {"both": len(pairs), "old": sum(o for o, _ in pairs), "new": sum(n for _, n in pairs),
            "lost": sum(o and not n for o, n in pairs),
            "gained": sum(n and not o for o, n in pairs)}


def _outcomes(table):
    """(scene_id, relation, success) of each row of a trials table."""
    return zip(*(table.column(c).to_pylist() for c in ("scene_id", "relation", "success")),
               strict=True)


def fresh_run(cfg, action: str, args):
    """The trials table of `args.trials` new trials of `action`, not written anywhere."""
    job = SimulateJob(cfg.seed, action, cfg.action(action), cfg.simulate)
    return trials_table(simulate_trials(job, args.trials, workers=args.workers))


def mcnemar_p(lost: int, gained: int) -> float:
    """Exact two-sided p of `lost` against `gained` flips under no change (1.0 for none)."""
    flips = lost + gained
    return binomtest(lost, flips, 0.5).pvalue if flips else 1.0


def compare_paired(action: str, old, new) -> list[tuple[str, int, float, float, int, int]]:
    """(relation, scenes, delta, p, lost, gained) of the cells with at least MIN_TRIALS
    scenes of the same relation in both runs; prints the action's line."""
    rows, text = [], []
    for rel, c in paired(old, new).items():
        if not c["both"]:
            continue
        delta = (c["new"] - c["old"]) / c["both"]
        p = mcnemar_p(c["lost"], c["gained"])
        if c["both"] >= MIN_TRIALS:
            rows.append((rel, c["both"], delta, p, c["lost"], c["gained"]))
        moved = c["trials"] - c["both"]
        text.append(f"{rel} {c['old']}/{c['both']} -> {c['new']}/{c['both']} ({delta:+.3f}; "
                    f"-{c['lost']} +{c['gained']}, p {p:.2g}"
                    + (f"; {moved} settled in another relation" if moved else "") + ")")
    print(f"{action:<11} " + " | ".join(text), flush=True)
    return rows


def compare_action(action: str, old, new) -> tuple[int, float, float, int, int]:
    """(scenes, delta, p, lost, gained) of the action's pooled scenes; prints them."""
    c = pooled(old, new)
    delta = (c["new"] - c["old"]) / c["both"] if c["both"] else 0.0
    p = mcnemar_p(c["lost"], c["gained"])
    print(f"{'':<11} all {c['old']}/{c['both']} -> {c['new']}/{c['both']} ({delta:+.3f}; "
          f"-{c['lost']} +{c['gained']}, p {p:.2g})", flush=True)
    return c["both"], delta, p, c["lost"], c["gained"]


def verdicts(rows, alpha: float) -> list[str]:
    """The `!!` lines: rows (name, scenes, delta, p, lost, gained) beyond TOLERANCE, or with
    p below `alpha` (then systematic even within it)."""
    out = []
    for name, n, delta, p, lost, gained in rows:
        if abs(delta) > TOLERANCE or p < alpha:
            verdict = "systematic" if p < alpha else "chance"
            if abs(delta) <= TOLERANCE:
                verdict += f", within {TOLERANCE}"
            out.append(f"!! {name}: {delta:+.3f} of {n} scenes, -{lost} +{gained}, p {p:.2g}: "
                       f"{verdict}")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="HEAD", help="the git revision of the old reports")
    parser.add_argument("--trials", type=int, default=300, help="trials per action")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--actions", default="", help="comma-separated (default: all)")
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="the old run's trials (<a>/trials.parquet): compare scene by scene")
    args = parser.parse_args()
    cfg = load_params(args.params)
    actions = args.actions.split(",") if args.actions else list(cfg.actions)
    if args.baseline is not None:
        return main_paired(args, cfg, actions)
    worst = 0.0
    for action in actions:
        old = committed(args.rev, action)
        new = report(fresh_run(cfg, action, args))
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


def main_paired(args, cfg, actions: list[str]) -> None:
    rows, totals = [], []
    for action in actions:
        path = args.baseline / action / "trials.parquet"
        old = pq.read_table(path, columns=["scene_id", "relation", "success"])
        new = fresh_run(cfg, action, args)
        rows += [(f"{action} {rel}", *row) for rel, *row in compare_paired(action, old, new)]
        totals.append((action, *compare_action(action, old, new)))
    if not rows:
        print(f"no cell with >= {MIN_TRIALS} scenes in both runs")
        return
    alpha = 0.05 / len(rows)
    for line in (*verdicts(rows, alpha), *verdicts(totals, 0.05 / len(totals))):
        print(line)
    worst = max(rows, key=lambda r: abs(r[2]))
    least = min(rows, key=lambda r: r[3])
    flips = sum(r[4] + r[5] for r in rows)
    scenes = sum(r[1] for r in rows)
    print(f"{len(rows)} cells with >= {MIN_TRIALS} scenes: largest difference {worst[2]:+.3f} "
          f"({worst[0]}); smallest p {least[3]:.2g} ({least[0]}; Bonferroni level {alpha:.2g}); "
          f"{flips} of {scenes} outcomes flipped")


if __name__ == "__main__":
    main()
