"""The render and segment stage scripts end to end, on hand-made trials and a small camera."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, read_table, write_table
from meansend.config.compose import compose_params
from meansend.segmentation import DROPPED_SCHEMA, OUT_OF_VIEW, POINTS_SCHEMA, TOO_FEW_POINTS
from meansend.sensor.frames import FRAMES_SCHEMA
from meansend.simulate import TRIALS_SCHEMA
from meansend.stage import run_stage
from meansend.world import palette

ROOT = Path(__file__).resolve().parents[1]
# A small camera, so fewer points per object: toys keep about 15 at 160 x 120.
SMALL = ["render.camera.width=160", "render.camera.height=120", "render.camera.focal_px=145.0",
         "segment.min_points=8"]


def trial(scene_id: int, other: str, other_xyz, toy: str, toy_xyz) -> dict:
    return {"scene_id": scene_id, "seed": 0, "action": "pull", "placement": "beside",
            "other_name": other, "other_category": "base", "toy_name": toy, "toy_category": "toy",
            "other_color": list(palette.OTHER["yellow"]), "toy_color": list(palette.TOY["magenta"]),
            "other_position": list(other_xyz), "other_orientation": [0.0, 0.0, 0.0, 1.0],
            "toy_position": list(toy_xyz), "toy_orientation": [0.0, 0.0, 0.0, 1.0],
            "robot_joints": [0.0] * 8, "tool_position": [0.0, 0.0, 0.0],
            "tool_orientation": [0.0, 0.0, 0.0, 1.0], "relation": "beside", "success": False,
            "toy_displacement": [0.0, 0.0, 0.0], "toy_rise": 0.0,
            "other_displacement": [0.0, 0.0, 0.0], "failure": "none", "settle_attempts": 1}


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("stages")
    (tmp / "params.yaml").write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL],
                                                    plugins_path=ROOT))
    rows = [trial(0, "board", (0.7, 0.0, 0.0), "small cube", (0.7, 0.0, 0.02)),
            trial(1, "plate", (0.6, -0.3, 0.0), "ball", (0.8, 0.3, 0.0)),
            trial(2, "crate", (0.9, 0.2, 0.0), "die", (0.3, 1.8, 0.0)),  # the die out of view
            trial(3, "bin", (0.8, 0.0, 0.0), "die", (0.8, 0.0, 0.011))]  # the die inside the bin
    write_table(tmp / "trials.parquet", pa.Table.from_pylist(rows, schema=TRIALS_SCHEMA),
                params=stamp(tmp / "params.yaml", "simulate", "pull"), metadata={ACTION_KEY: "pull"})
    return tmp


def run(name: str, tmp: Path, workers: int, suffix: str = "") -> None:
    module = load_stage(name)
    common = ["--params", str(tmp / "params.yaml"), "--action", "pull", "--workers", str(workers),
              "--trials", str(tmp / "trials.parquet")]
    if name == "render":
        extra = ["--out", str(tmp / f"frames{suffix}.parquet"),
                 "--rerun", str(tmp / f"rerun-render{suffix}")]
    else:
        extra = ["--frames", str(tmp / "frames.parquet"),
                 "--out", str(tmp / f"points{suffix}.parquet"),
                 "--dropped", str(tmp / f"dropped{suffix}.parquet"),
                 "--report", str(tmp / f"segment{suffix}.json"),
                 "--rerun", str(tmp / f"rerun-segment{suffix}")]
    run_stage(module.main, module.parser(), common + extra)


def test_render_then_segment(workspace, monkeypatch) -> None:
    tmp = workspace
    run("render", tmp, workers=1)
    frames = read_table(tmp / "frames.parquet", FRAMES_SCHEMA)
    assert list(dict.fromkeys(frames.column("scene_id").to_pylist())) == [0, 1, 2, 3]
    assert sorted(p.name for p in (tmp / "rerun-render").iterdir()) == ["scene-0.rrd"]  # tiny: 1

    run("segment", tmp, workers=1)
    points = read_table(tmp / "points.parquet", POINTS_SCHEMA)
    dropped = read_table(tmp / "dropped.parquet", DROPPED_SCHEMA).to_pylist()
    assert sorted(set(points.column("scene_id").to_pylist())) == [0, 1]
    assert [(d["scene_id"], d["role"], d["reason"]) for d in dropped] == [
        (2, "toy", OUT_OF_VIEW), (3, "toy", TOO_FEW_POINTS)]
    report = json.loads((tmp / "segment.json").read_text())
    assert report["action"] == "pull" and report["scenes"] == 4 and report["kept_scenes"] == 2
    assert report["dropped"] == {OUT_OF_VIEW: 1, TOO_FEW_POINTS: 1}
    assert report["iou"]["all"]["median"] > 0.95
    rrd = tmp / "rerun-segment" / "scene-0.rrd"
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify", str(rrd),
                             str(tmp / "rerun-render" / "scene-0.rrd")],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr

    # byte-identical with two workers (one scene per task, so both workers take part)
    monkeypatch.setattr("meansend.render.SCENES_PER_CHUNK", 1)
    monkeypatch.setattr("meansend.segmentation.SCENES_PER_CHUNK", 1)
    monkeypatch.setattr("meansend.render.SCENES_PER_WORKER", 1)
    monkeypatch.setattr("meansend.segmentation.FRAMES_PER_WORKER", 1)
    run("render", tmp, workers=2, suffix="-2")
    run("segment", tmp, workers=2, suffix="-2")
    for name in ("frames", "points", "dropped"):
        assert (tmp / f"{name}.parquet").read_bytes() == (tmp / f"{name}-2.parquet").read_bytes()
    assert (tmp / "segment.json").read_text() == (tmp / "segment-2.json").read_text()


def test_segment_names_a_missing_frames_file(workspace, capsys) -> None:
    module = load_stage("segment")
    argv = ["--params", str(workspace / "params.yaml"), "--action", "pull", "--workers", "1",
            "--trials", str(workspace / "trials.parquet"),
            "--frames", str(workspace / "nope.parquet"),
            "--out", str(workspace / "p.parquet"), "--dropped", str(workspace / "d.parquet"),
            "--report", str(workspace / "r.json"), "--rerun", str(workspace / "rr")]
    with pytest.raises(SystemExit) as exit_info:
        run_stage(module.main, module.parser(), argv)
    assert exit_info.value.code == 2
    assert "nope.parquet" in capsys.readouterr().err


def test_segment_refuses_a_scene_framed_twice(workspace, capsys) -> None:
    # needs test_render_then_segment's frames.parquet
    frames = pq.read_table(workspace / "frames.parquet")
    doubled = workspace / "doubled.parquet"
    pq.write_table(pa.concat_tables([frames, frames.slice(0, 1)]), doubled)
    module = load_stage("segment")
    argv = ["--params", str(workspace / "params.yaml"), "--action", "pull", "--workers", "1",
            "--trials", str(workspace / "trials.parquet"), "--frames", str(doubled),
            "--out", str(workspace / "p2.parquet"), "--dropped", str(workspace / "d2.parquet"),
            "--report", str(workspace / "r2.json"), "--rerun", str(workspace / "rr2")]
    with pytest.raises(SystemExit) as exit_info:
        run_stage(module.main, module.parser(), argv)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {doubled}: duplicate scene id 0 (two frames)"
    assert not (workspace / "p2.parquet").exists()


def test_render_refuses_a_trial_with_a_non_finite_pose(tmp_path, capsys) -> None:
    (tmp_path / "params.yaml").write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL],
                                                         plugins_path=ROOT))
    bad = trial(1, "plate", (0.6, -0.3, 0.0), "ball", (0.8, float("nan"), 0.0))
    rows = [trial(0, "board", (0.7, 0.0, 0.0), "small cube", (0.7, 0.0, 0.02)), bad]
    write_table(tmp_path / "trials.parquet", pa.Table.from_pylist(rows, schema=TRIALS_SCHEMA),
                params=stamp(tmp_path / "params.yaml", "simulate", "pull"),
                metadata={ACTION_KEY: "pull"})
    with pytest.raises(SystemExit) as exit_info:
        run("render", tmp_path, workers=1)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == \
        f"error: {tmp_path / 'trials.parquet'}: scene 1 has a non-finite toy_position value"
    assert not (tmp_path / "frames.parquet").exists()


def test_inputs_made_under_other_upstream_params_are_refused(workspace, capsys) -> None:
    # Frames rendered under another render param, and points segmented from them with the
    # same segment params: each stage's own section alone (the stamp before) let them through.
    other = workspace / "other" / "params.yaml"
    other.parent.mkdir()
    other.write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL,
                                                    "render.noise.colour.std=3.0"], plugins_path=ROOT))
    mine = workspace / "params.yaml"
    assert stamp(other, "segment", "pull")["segment"] == stamp(mine, "segment", "pull")["segment"]
    module = load_stage("segment")
    out = workspace / "other"

    def segment(params: Path, frames: Path, tag: str) -> list[str]:
        return ["--params", str(params), "--action", "pull", "--workers", "1",
                "--trials", str(workspace / "trials.parquet"), "--frames", str(frames),
                "--out", str(out / f"points{tag}.parquet"),
                "--dropped", str(out / f"dropped{tag}.parquet"),
                "--report", str(out / f"segment{tag}.json"), "--rerun", str(out / f"rr{tag}")]

    render = load_stage("render")
    run_stage(render.main, render.parser(), [
        "--params", str(other), "--action", "pull", "--workers", "1",
        "--trials", str(workspace / "trials.parquet"), "--out", str(out / "frames.parquet"),
        "--rerun", str(out / "rerun-render")])  # the trials' stamp is the same under both
    run_stage(module.main, module.parser(), segment(other, out / "frames.parquet", ""))

    with pytest.raises(SystemExit) as exit_info:
        run_stage(module.main, module.parser(), segment(mine, out / "frames.parquet", "-mine"))
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {out / 'frames.parquet'}: made with other params") and \
        "\n" not in err, err
    assert not (out / "points-mine.parquet").exists()

    featurize = load_stage("featurize")
    with pytest.raises(SystemExit) as exit_info:
        run_stage(featurize.main, featurize.parser(), [
            "--params", str(mine), "--action", "pull", "--workers", "1",
            "--trials", str(workspace / "trials.parquet"), "--points", str(out / "points.parquet"),
            "--out", str(out / "features.parquet"), "--rerun", str(out / "rerun-featurize")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {out / 'points.parquet'}: made with other params") and \
        "\n" not in err, err
    assert not (out / "features.parquet").exists()
