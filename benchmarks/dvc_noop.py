"""Benchmark: what the code deps cost a no-op `dvc repro`.

    .venv/bin/python benchmarks/dvc_noop.py WORKSPACE [--rounds 3] [--before REV]

WORKSPACE is a copy of the repository where the pipeline is up to date (a finished tiny
run, e.g. the end-to-end test's). Times `dvc repro` (nothing to run) with the dvc.yaml
files as they are, and with every `meansend/` code dep left out (the reference), taking
turns; after each switch `dvc commit -f` records the locks, so both are no-ops. Prints the
median of each and their ratio; with --before, also the dvc.yaml files of git revision REV
of this repository (an older list of deps). The dvc.yaml files and locks are restored.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml


def step_files(workspace: Path) -> list[Path]:
    return [workspace / "dvc.yaml", *sorted(workspace.glob("pipeline/*/dvc.yaml"))]


def without_code_deps(path: Path) -> str:
    data = yaml.safe_load(path.read_text())
    for stage in data["stages"].values():
        body = stage.get("do", stage)
        body["deps"] = [d for d in body["deps"] if not d.startswith("meansend/")]
    return yaml.safe_dump(data, sort_keys=False)


def dvc(workspace: Path, *args: str) -> subprocess.CompletedProcess:
    exe = str(Path(sys.executable).parent / "dvc")
    return subprocess.run([exe, *args], cwd=workspace, capture_output=True, text=True, check=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workspace", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--before", default=None, help="a git revision whose dvc.yaml files to time too")
    args = parser.parse_args()
    workspace = args.workspace.resolve()
    files = step_files(workspace)
    locks = [workspace / "dvc.lock", *sorted(workspace.glob("pipeline/*/dvc.lock"))]
    with tempfile.TemporaryDirectory() as tmp:
        saved = {p: Path(tmp) / f"{i}" for i, p in enumerate(files + locks)}
        for source, copy in saved.items():
            shutil.copy2(source, copy)
        variants = {"as is": {p: saved[p].read_text() for p in files},
                    "no code deps": {p: without_code_deps(saved[p]) for p in files}}
        if args.before:
            root = Path(__file__).resolve().parents[1]
            variants[args.before] = {p: subprocess.run(
                ["git", "show", f"{args.before}:{p.relative_to(workspace)}"], cwd=root,
                capture_output=True, text=True, check=True).stdout for p in files}
        times: dict[str, list[float]] = {name: [] for name in variants}
        try:
            for _ in range(args.rounds):
                for name, texts in variants.items():
                    for path, text in texts.items():
                        path.write_text(text)
                    dvc(workspace, "commit", "-f", "-q")
                    start = time.perf_counter()
                    ran = dvc(workspace, "repro").stdout.count("Running stage")
                    times[name].append(time.perf_counter() - start)
                    assert ran == 0, f"{name}: dvc repro ran {ran} stages (not up to date)"
        finally:
            for source, copy in saved.items():
                shutil.copy2(copy, source)
    medians = {name: statistics.median(t) for name, t in times.items()}
    for name, t in times.items():
        print(f"{name:>13}: median {medians[name]:.2f} s ({', '.join(f'{x:.2f}' for x in t)})")
    for name in medians:
        if name != "no code deps":
            print(f"ratio ({name} / no code deps): {medians[name] / medians['no code deps']:.3f}")


if __name__ == "__main__":
    main()
