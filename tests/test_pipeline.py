"""End to end: the real `dvc` CLI runs the whole pipeline on the tiny profile in a copy of the repo.

One module-scoped run (`dvc exp run -S profile=tiny`, as a user would), then checks of what
it made, that a second `dvc repro` does nothing, and that changing one lift param makes only
lift's chain and the cross-action stages run again. Last, runs that fail (a range error given
to `dvc exp run -S`, a bad value in params.yaml, a corrupt input) must each say why in one
line, exit non-zero and leave every output and params.yaml byte for byte as they were.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
ACTIONS = ["pull", "push", "lift", "pour", "take", "put", "unobstruct", "rake-pull", "rake-push"]
PER_ACTION = ["simulate", "render", "segment", "featurize", "balance", "train"]
CROSS_ACTION = ["evaluate", "correlate"]
SPACES = ["pca", "1d", "2d", "3d", "hist1d", "hist2d", "hist3d", "distance", "relation"]

pytestmark = pytest.mark.slow


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    for role in ("AUTHOR", "COMMITTER"):
        env.setdefault(f"GIT_{role}_NAME", "meansend test")
        env.setdefault(f"GIT_{role}_EMAIL", "test@meansend.invalid")
    env["MEANSEND_WORKERS"] = "2"
    return env


def _run(args: list[str], cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    result = subprocess.run(args, cwd=cwd, env=_env(), capture_output=True, text=True,
                            timeout=timeout, check=False)
    assert result.returncode == 0, \
        f"{' '.join(args)} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


def _copy_worktree(dest: Path) -> None:
    """The working tree as git sees it (tracked and untracked, not ignored), as a fresh repo."""
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                            cwd=ROOT, capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)
    for args in (["git", "init", "-q", "-b", "main"], ["git", "add", "-A"],
                 ["git", "commit", "-q", "-m", "copy of the working tree"]):
        _run(args, dest)


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> dict:
    path = tmp_path_factory.mktemp("e2e") / "meansend"
    path.mkdir()
    _copy_worktree(path)
    start = time.perf_counter()
    result = _run(["dvc", "exp", "run", "-S", "profile=tiny"], path, timeout=900)
    return {"path": path, "seconds": time.perf_counter() - start, "log": result.stdout + result.stderr}


def _name(address: str) -> str:
    """A stage's name from DVC's address of it (`pipeline/render/dvc.yaml:render@lift`)."""
    return address.rsplit(":", 1)[-1]


def _stages(log: str) -> list[str]:
    return [_name(line.split("'")[1]) for line in log.splitlines()
            if line.startswith("Running stage '")]


def test_every_stage_ran(repo):
    ran = set(_stages(repo["log"]))
    expected = {f"{s}@{a}" for s in PER_ACTION for a in ACTIONS} | set(CROSS_ACTION)
    assert expected <= ran, f"did not run: {sorted(expected - ran)}"
    locks = [repo["path"] / "dvc.lock", *sorted(repo["path"].glob("pipeline/*/dvc.lock"))]
    locked = {name for lock in locks for name in yaml.safe_load(lock.read_text())["stages"]}
    assert expected <= locked
    # Rerun recordings differ byte for byte between runs: no lock records them
    params = yaml.safe_load((repo["path"] / "params.yaml").read_text())
    outs = [out["path"] for lock in locks for stage in yaml.safe_load(lock.read_text())["stages"].values()
            for out in stage.get("outs", [])]
    assert outs and not [o for o in outs if o.startswith(params["paths"]["rerun"])]
    print(f"tiny profile: {repo['seconds']:.0f} s for {len(ran)} stages")


def test_params_yaml_is_the_tiny_profile(repo):
    params = yaml.safe_load((repo["path"] / "params.yaml").read_text())
    assert params["profile"] == "tiny"


def test_metrics_for_nine_actions_and_every_space(repo):
    params = yaml.safe_load((repo["path"] / "params.yaml").read_text())
    reports = repo["path"] / params["paths"]["reports"]
    metrics = json.loads((reports / "evaluate" / "metrics.json").read_text())
    assert sorted(metrics) == sorted(ACTIONS)
    keys = {"n_test", "n_train", "accuracy", "accuracy_ci95", "roc_auc", "brier", "brier_ci95",
            "ece", "learning_auc", "learning_auc_ci95", "n_to_90"}
    for action in ACTIONS:
        assert sorted(metrics[action]) == sorted(SPACES)
        for space in SPACES:
            assert set(metrics[action][space]) == keys
    claims = json.loads((reports / "evaluate" / "claims.json").read_text())
    assert {c["verdict"] for c in claims["claims"]} <= {"holds", "does not hold", "inconclusive",
                                                        "not evaluated"}
    unseen = json.loads((reports / "evaluate" / "unseen.json").read_text())
    assert set(unseen) <= set(ACTIONS)
    phi = json.loads((reports / "correlate" / "phi.json").read_text())
    assert sorted(phi) == sorted(ACTIONS)
    for action in ACTIONS:
        assert set(phi[action]) == {"inside", "ontop", "behind", "beside"}
    for action in ACTIONS:
        simulate = json.loads((reports / "simulate" / f"{action}.json").read_text())
        assert set(simulate) == {"trials", "success_rate", "by_relation"}
        assert simulate["trials"] == params["simulate"]["trials"]


def test_figures_exist(repo):
    params = yaml.safe_load((repo["path"] / "params.yaml").read_text())
    figures = repo["path"] / params["paths"]["figures"]
    for name in ("learning_curves.png", "relations.png", "reliability.png", "unseen.png"):
        data = (figures / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_distance_threshold_benchmark_refits_the_runs_distance_curve(repo):
    # exit 0 means that the run's estimator, refitted on the run's subsets, gave the run's
    # distance predictions: the stump's curve is paired with the others scene by scene
    result = _run([sys.executable, "benchmarks/distance_threshold.py", "--actions", "lift,pull"],
                  repo["path"])
    lines = [line for line in result.stdout.splitlines() if line.startswith(("lift", "pull"))]
    assert len(lines) == 2
    for line in lines:
        assert "threshold" in line and "1-nn" in line or "no learning curve" in line


def test_every_recording_verifies_and_merges(repo):
    params = yaml.safe_load((repo["path"] / "params.yaml").read_text())
    rerun_dir = repo["path"] / params["paths"]["rerun"]
    files = sorted(rerun_dir.rglob("*.rrd"))
    stages = {f.relative_to(rerun_dir).parts[0] for f in files}
    assert {"simulate", "render", "segment", "featurize", "train"} <= stages
    rerun = str(Path(sys.executable).parent / "rerun")
    _run([rerun, "rrd", "verify", *map(str, files)], repo["path"])
    merged = repo["path"] / "lift-merged.rrd"
    meansend = str(Path(sys.executable).parent / "meansend")
    _run([meansend, "view", "lift", "--scene", "0", "--save", str(merged)], repo["path"])
    printed = _run([rerun, "rrd", "print", str(merged)], repo["path"]).stdout
    for entity in ("world/objects/toy", "world/camera/depth", "world/points/toy", "world/pca/toy",
                   "scene/relation", "scene/outcome", "scene/prediction"):
        assert entity in printed, f"{entity} missing from the merged lift recording"


def test_second_repro_is_a_no_op(repo):
    start = time.perf_counter()
    result = _run(["dvc", "repro"], repo["path"])
    assert _stages(result.stdout) == []
    print(f"no-op dvc repro: {time.perf_counter() - start:.1f} s")


def test_conf_edited_and_composed_again_reruns_the_check_and_what_changed(repo):
    # before any test edits params.yaml by hand: composing again gives the run's values
    path = repo["path"]
    evaluate = path / "conf" / "evaluate" / "default.yaml"
    original = evaluate.read_text()
    evaluate.write_text(original.replace("margin: 0.02", "margin: 0.03"))
    try:
        _run(["meansend", "params", "profile=tiny"], path)
        ran = _stages(_run(["dvc", "repro"], path).stdout)
        assert sorted(ran) == ["conf", "evaluate"], ran  # correlate reads no evaluate.margin
    finally:
        evaluate.write_text(original)
        _run(["meansend", "params", "profile=tiny"], path)
    assert sorted(_stages(_run(["dvc", "repro"], path).stdout)) == ["conf", "evaluate"]


def test_changing_a_lift_param_reruns_only_lift_and_cross_action_stages(repo):
    path = repo["path"]
    params = yaml.safe_load((path / "params.yaml").read_text())
    params["actions"]["lift"]["lift_height"] = params["actions"]["lift"]["lift_height"] + 0.05
    (path / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    status = json.loads(_run(["dvc", "status", "--json"], path).stdout)
    assert {_name(address) for address in status} == {"simulate@lift"}
    ran = set(_stages(_run(["dvc", "repro"], path).stdout))
    assert "simulate@lift" in ran
    assert ran <= {f"{s}@lift" for s in PER_ACTION} | set(CROSS_ACTION), sorted(ran)


def _outputs(path: Path) -> dict[str, str]:
    """The digest of every pipeline output (data, models, reports but the recordings) and of
    params.yaml and the locks, by path."""
    params = yaml.safe_load((path / "params.yaml").read_text())
    roots = [path / "data", path / params["paths"]["models"], path / params["paths"]["reports"]]
    rerun = path / params["paths"]["rerun"]
    files = [f for root in roots for f in root.rglob("*") if f.is_file() and rerun not in f.parents]
    files += [path / "params.yaml", path / "dvc.lock", *path.glob("pipeline/*/dvc.lock")]
    assert len(files) > 100
    return {str(f.relative_to(path)): hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def _fails(args: list[str], cwd: Path) -> list[str]:
    """Run a command that must fail; the lines it printed, DVC's support footer left out."""
    result = subprocess.run(args, cwd=cwd, env=_env(), capture_output=True, text=True,
                            timeout=300, check=False)
    assert result.returncode != 0, f"{' '.join(args)} succeeded:\n{result.stdout}{result.stderr}"
    return [line for line in (result.stdout + result.stderr).splitlines()
            if line.strip() and not line.startswith("Having any troubles?")]


def test_a_range_error_in_exp_run_keeps_params_and_outputs(repo):
    path = repo["path"]
    before = _outputs(path)
    lines = _fails(["dvc", "exp", "run", "-S", "actions.lift.lift_height=-1"], path)
    # composition fails (the Hydra schema's check) before DVC writes params.yaml or runs a stage
    assert len(lines) == 1, lines
    assert "actions.lift.lift_height: must be > 0, got -1.0" in lines[0]
    assert _outputs(path) == before


def test_a_bad_value_in_params_yaml_keeps_the_outputs(repo):
    path = repo["path"]
    original = (path / "params.yaml").read_text()
    params = yaml.safe_load(original)
    params["actions"]["lift"]["lift_height"] = -1.0
    (path / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    before = _outputs(path)
    try:
        lines = _fails(["dvc", "repro"], path)
        errors = [line for line in lines if line.startswith("error: ")]
        assert errors == ["error: actions.lift.lift_height: must be > 0, got -1.0"], lines
        assert _outputs(path) == before  # simulate@lift's outputs are persistent: still there
    finally:
        (path / "params.yaml").write_text(original)


def test_conf_edited_without_composing_again_fails_dvc_repro(repo):
    path = repo["path"]
    train = path / "conf" / "train" / "default.yaml"
    original = train.read_text()
    train.write_text(original.replace("n_estimators: 50", "n_estimators: 60"))
    before = _outputs(path)
    expected = ["error: params.yaml: not composed from conf/ as it is now (edited since?): run "
                "`meansend params profile=tiny` (and an experiment's other -S overrides) to "
                "compose it again"]
    try:
        # params.yaml is as it was: only the stage `conf`, whose dep is conf/, is stale
        status = json.loads(_run(["dvc", "status", "--json"], path).stdout)
        assert {_name(address) for address in status} == {"conf"}, status
        lines = _fails(["dvc", "repro"], path)
        assert [line for line in lines if line.startswith("error: ")] == expected, lines
        assert _stages("\n".join(lines)) == ["conf"]
        assert _outputs(path) == before
        # a targeted repro runs the check first too (every chain starts below it); it had
        # called train@lift up to date, its params.yaml values being the same
        lines = _fails(["dvc", "repro", "pipeline/train/dvc.yaml:train@lift"], path)
        assert [line for line in lines if line.startswith("error: ")] == expected, lines
        assert _stages("\n".join(lines)) == ["conf"]
        assert _outputs(path) == before
        # a stage forced to run says the same before it reads anything
        lines = _fails(["dvc", "repro", "--force", "--single-item",
                        "pipeline/balance/dvc.yaml:balance@lift"], path)
        assert [line for line in lines if line.startswith("error: ")] == expected, lines
        assert _outputs(path) == before
    finally:
        train.write_text(original)
    assert json.loads(_run(["dvc", "status", "--json"], path).stdout) == {}


def test_a_corrupt_input_fails_its_stage_and_keeps_every_output(repo):
    path = repo["path"]
    trials = path / "data" / "simulate" / "lift" / "trials.parquet"
    good = trials.read_bytes()
    trials.write_bytes(good[: len(good) // 2])
    before = _outputs(path)
    try:
        lines = _fails(["dvc", "repro", "--single-item", "pipeline/render/dvc.yaml:render@lift"],
                       path)
        errors = [line for line in lines if line.startswith("error: ")]
        assert len(errors) == 1 and "data/simulate/lift/trials.parquet" in errors[0], lines
        assert _outputs(path) == before  # frames.parquet too, byte for byte
    finally:
        trials.write_bytes(good)
    # the failed run recorded nothing: with the input restored, nothing is stale
    assert json.loads(_run(["dvc", "status", "--json"], path).stdout) == {}
