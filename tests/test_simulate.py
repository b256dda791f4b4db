"""The simulate stage: trials table, metrics, determinism across workers, the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from meansend.artifacts import read_table, write_table
from meansend.config.action import ACTION_SCHEMAS
from meansend.config.simulate import SimulateConfig
from meansend.recording.world import robot_visuals
from meansend.relations import RELATIONS
from meansend.simulate import (
    TRIALS_SCHEMA,
    SimulateJob,
    report,
    run_trial,
    simulate_chunk,
    simulate_trials,
    trials_table,
)
from meansend.world.simulator import Simulator, shared_simulator

ROOT = Path(__file__).resolve().parents[1]


def job(action: str, **kw) -> SimulateJob:
    program = ACTION_SCHEMAS[action]()
    return SimulateJob(0, action, program, SimulateConfig(), **kw)


def test_trials_table_has_the_schema_and_plausible_rows() -> None:
    table = trials_table(simulate_trials(job("push"), 3, workers=1))
    assert table.schema.equals(TRIALS_SCHEMA)
    assert table.column("scene_id").to_pylist() == [0, 1, 2]
    for row in table.to_pylist():
        assert row["relation"] in RELATIONS
        assert row["other_category"] == "base" and row["toy_category"] == "toy"
        assert len(row["robot_joints"]) == 8
        assert (row["failure"] == "none") == row["success"]
        assert abs(sum(q * q for q in row["toy_orientation"]) - 1) < 1e-6


def test_parquet_is_byte_identical_for_one_and_two_workers(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr("meansend.simulate.TRIALS_PER_WORKER", 1)  # so that 2 workers share 4 trials
    paths = []
    for workers in (1, 2):
        results = simulate_trials(job("rake-push"), 4, workers=workers, chunk_size=2)
        path = tmp_path / f"trials-{workers}.parquet"
        write_table(path, trials_table(results), params={"seed": 0})
        paths.append(path)
    assert paths[0].read_bytes() == paths[1].read_bytes()


@pytest.mark.parametrize("action", ["lift", "rake-pull"])
def test_a_trial_is_the_same_after_other_trials_as_alone(action) -> None:
    """What a Simulator keeps between scenes and chunks (the home joints, the URDF files,
    the step count) changes no trial: rows from chunks in this process's shared Simulator,
    after another action's, equal rows each run in a fresh Simulator, in any order."""
    simulate_chunk(job("pull"), [3])
    ids = [2, 0, 1]
    chunks = [r.row for r in simulate_chunk(job(action), ids[:2])] + \
        [r.row for r in simulate_chunk(job(action), ids[2:])]
    alone = []
    for i in ids:
        with Simulator(SimulateConfig()) as sim:
            alone.append(run_trial(sim, job(action), i).row)
    assert chunks == alone


def test_the_shared_simulator_is_kept_between_uses_and_closed_by_a_failure() -> None:
    cfg = SimulateConfig()
    with shared_simulator(cfg) as first:
        pass
    with shared_simulator(cfg) as again:
        assert again is first and again.client is not None
    with shared_simulator(cfg, visual=True) as visual:
        assert visual is not first and visual.visual
    with pytest.raises(RuntimeError), shared_simulator(cfg) as failing:
        raise RuntimeError("a scene failed")
    assert failing is first and failing.client is None  # closed, not kept
    with shared_simulator(cfg) as fresh:
        assert fresh is not first and fresh.client is not None


def test_report_counts_trials_and_successes_by_relation() -> None:
    table = trials_table(simulate_trials(job("rake-pull"), 3, workers=1))
    metrics = report(table)
    assert set(metrics) == {"trials", "success_rate", "by_relation"}
    assert metrics["trials"] == 3
    assert set(metrics["by_relation"]) == set(RELATIONS)
    assert sum(v["trials"] for v in metrics["by_relation"].values()) == 3
    successes = sum(v["success"] for v in metrics["by_relation"].values())
    assert metrics["success_rate"] == pytest.approx(successes / 3)


def test_sample_scenes_return_a_trace_of_the_action() -> None:
    results = simulate_trials(job("push", trace_scenes=1), 2, workers=1)
    trace = results[0].trace
    assert results[1].trace is None
    assert trace is not None and len(trace.times) > 10
    assert trace.times == sorted(trace.times)
    assert trace.link_poses[0].shape == (len(trace.links), 7)
    assert trace.toy_poses[0].shape == (7,)


def test_robot_visuals_are_the_urdf_meshes_scaled_and_the_gripper_boxes() -> None:
    visuals = robot_visuals(1.7, True)
    for link in ("link_base", "link1", "link2", "link3", "link4", "link5", "link6"):
        (mesh,) = visuals[link]
        assert mesh.kind == "mesh" and mesh.mesh.endswith(".stl") and Path(mesh.mesh).is_file()
        assert mesh.size == (1.7, 1.7, 1.7)
    assert {v.kind for v in visuals["left_finger"] + visuals["gripper_base"]} == {"box"}
    assert "left_finger" not in robot_visuals(1.7, False)


def test_trace_link_poses_are_the_link_frames_the_meshes_hang_from() -> None:
    trace = simulate_trials(job("lift", trace_scenes=1), 1, workers=1)[0].trace
    poses = trace.link_poses[0]
    base = poses[trace.links.index("link_base")]
    np.testing.assert_allclose(base, [0, 0, 0, 0, 0, 0, 1], atol=1e-9)  # fixed at the origin
    np.testing.assert_allclose(np.linalg.norm(poses[:, 3:], axis=1), 1.0, atol=1e-9)
    tcp_height = [p[trace.links.index("gripper_base"), 2] for p in trace.link_poses]
    assert max(tcp_height) - min(tcp_height) > 0.05  # the gripper moved during the action


BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def params(tmp_path_factory) -> Path:
    """The tiny profile with two trials per action, composed from conf/."""
    out = tmp_path_factory.mktemp("params") / "params.yaml"
    subprocess.run([str(BIN / "meansend"), "params", "profile=tiny", "simulate.trials=2",
                    "rerun.samples=1", "--out", str(out)], cwd=ROOT, check=True,
                   capture_output=True)
    return out


def test_stage_writes_trials_metrics_and_a_verified_recording(tmp_path, params) -> None:
    out, rep, rerun = tmp_path / "t.parquet", tmp_path / "r.json", tmp_path / "rerun"
    subprocess.run([sys.executable, "stages/simulate.py", "--params", str(params), "--action",
                    "lift", "--out", str(out), "--report", str(rep), "--rerun", str(rerun),
                    "--workers", "1"], cwd=ROOT, check=True, capture_output=True)
    table = read_table(out, TRIALS_SCHEMA)
    assert table.num_rows == 2
    assert json.loads(rep.read_text())["trials"] == 2
    assert pq.read_schema(out).metadata[b"meansend.action"] == b"lift"
    recording = rerun / "scene-0.rrd"
    verify = subprocess.run([str(BIN / "rerun"), "rrd", "verify",
                             str(recording)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    printed = subprocess.run([str(BIN / "rerun"), "rrd", "print", str(recording)],
                             capture_output=True, text=True, check=True).stdout
    chunks = [line.split(" - ")[1:] for line in printed.splitlines() if line.startswith("Chunk(")]
    logged = {(path, columns) for path, columns in chunks}
    for link in ("link_base", "link1", "link2", "link3", "link4", "link5", "link6"):
        # the link's STL mesh under its pose, not a box of its bounds
        assert any(p == f"/world/robot/{link}/visual-0" and "Asset3D:blob" in c for p, c in logged)
        assert any(p == f"/world/robot/{link}" and "Transform3D:quaternion" in c for p, c in logged)
    assert not any(p.startswith("/world/robot/") and "Boxes3D" in c and "finger" not in p
                   and "gripper" not in p for p, c in logged)


def test_a_stage_with_workers_leaves_no_temporary_folder(tmp_path, tiny_params) -> None:
    # each worker's shared Simulator writes its URDFs to a folder of its own, removed when the
    # worker ends (a pool's workers run no atexit hooks)
    temp = tmp_path / "temp"
    temp.mkdir()
    done = subprocess.run([sys.executable, "stages/simulate.py", "--params", str(tiny_params),
                           "--action", "push", "--out", str(tmp_path / "t.parquet"),
                           "--report", str(tmp_path / "r.json"), "--rerun", str(tmp_path / "rerun"),
                           "--workers", "2"],
                          cwd=ROOT, capture_output=True, text=True, env={**os.environ, "TMPDIR": str(temp)})
    assert done.returncode == 0, done.stderr
    assert list(temp.iterdir()) == []


def test_stage_reports_an_unknown_action_in_one_line(tmp_path, params) -> None:
    done = subprocess.run([sys.executable, "stages/simulate.py", "--params", str(params),
                           "--action", "juggle", "--out", str(tmp_path / "t.parquet"),
                           "--report", str(tmp_path / "r.json"), "--rerun",
                           str(tmp_path / "rerun"), "--workers", "1"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: actions.juggle"), done.stderr


@pytest.mark.parametrize(("section", "data", "key"), [
    ("simulate", {"beside_max_radius": 2.5}, "simulate.beside_max_radius"),
    ("simulate", {"min_radius": 1.3}, "simulate.min_radius"),
    ("simulate", {"workspace_radius": 2.5, "beside_max_radius": 2.4}, "simulate.workspace_radius"),
    ("pull", {"program": "pull", "drag_distance": -0.1}, "actions.pull.drag_distance"),
    ("rake-pull", {"program": "rake-pull", "head_side": "left"}, "actions.rake-pull.head_side"),
])
def test_bad_simulate_params_name_their_key(section, data, key) -> None:
    from meansend.config import to_dataclass
    from meansend.errors import ConfigError

    schema = SimulateConfig if section == "simulate" else ACTION_SCHEMAS[section]
    where = "simulate" if section == "simulate" else f"actions.{section}"
    with pytest.raises(ConfigError, match=f"^{key}: "):
        to_dataclass(schema, data, where)


def test_the_table_covers_the_largest_workspace() -> None:
    from meansend.config.simulate import TABLE_RADIUS
    from meansend.world.simulator import TABLE_CENTRE, TABLE_HALF

    assert TABLE_CENTRE[0] - TABLE_HALF[0] <= 0.0
    assert TABLE_CENTRE[0] + TABLE_HALF[0] >= TABLE_RADIUS
    assert TABLE_HALF[1] - abs(TABLE_CENTRE[1]) >= TABLE_RADIUS
    assert TABLE_CENTRE[2] + TABLE_HALF[2] == 0.0


def test_rates_benchmark_pairs_scenes_and_counts_the_flips() -> None:
    """benchmarks/simulate_rates.py --baseline: scene by scene, lost and gained outcomes,
    scenes that settled in another relation left out of the cell's rates, McNemar's p."""
    import importlib.util

    import pyarrow as pa

    spec = importlib.util.spec_from_file_location(
        "simulate_rates", ROOT / "benchmarks" / "simulate_rates.py")
    rates = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rates)

    def table(rows):
        names = ("scene_id", "relation", "success")
        return pa.table(dict(zip(names, zip(*rows, strict=True), strict=True)))

    old = table([(0, "ontop", True), (1, "ontop", True), (2, "ontop", False),
                 (3, "beside", False), (4, "ontop", True), (9, "ontop", True)])
    new = table([(0, "ontop", False), (1, "ontop", True), (2, "ontop", True),
                 (3, "beside", False), (4, "inside", False), (5, "ontop", True)])
    cells = rates.paired(old, new)
    assert cells["ontop"] == {"trials": 4, "both": 3, "old": 2, "new": 2, "lost": 1, "gained": 1}
    assert cells["beside"] == {"trials": 1, "both": 1, "old": 0, "new": 0, "lost": 0,
                               "gained": 0}
    assert rates.mcnemar_p(0, 0) == 1.0
    assert rates.mcnemar_p(3, 3) == pytest.approx(1.0)
    # 10 lost, 0 gained: 2 * 0.5 ** 10
    assert rates.mcnemar_p(10, 0) == pytest.approx(2 * 0.5 ** 10)
    # the action pooled: every scene in both runs, scene 4 too (it settled in another relation)
    assert rates.pooled(old, new) == {"both": 5, "old": 3, "new": 2, "lost": 2, "gained": 1}
    lines = rates.verdicts([("lift", 343, -0.020, 1e-4, 8, 0),
                            ("pour inside", 336, 0.074, 0.005, 25, 50),
                            ("put ontop", 74, -0.01, 0.5, 2, 1)], alpha=0.001)
    assert lines == ["!! lift: -0.020 of 343 scenes, -8 +0, p 0.0001: systematic, within 0.05",
                     "!! pour inside: +0.074 of 336 scenes, -25 +50, p 0.005: chance"]
