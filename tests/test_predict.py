"""`meansend predict` and `meansend export`: a small real pipeline (render, segment, featurize,
balance, train on hand-made trials and a small camera), its scenes exported as files and
predicted again, and every bad input refused with one line and exit status 2."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import yaml
from stage_scripts import load_stage, stamp

from meansend.artifacts import ACTION_KEY, read_json, read_table, write_json, write_table
from meansend.capture import capture_clouds, read_camera, read_colour, read_colours, read_depth
from meansend.cli import main
from meansend.clouds import CloudError, check_cloud, read_cloud, write_cloud
from meansend.config import load_params
from meansend.config.compose import compose_params
from meansend.errors import ArtifactError
from meansend.export import scene_points
from meansend.learning.models import PREDICTIONS_SCHEMA
from meansend.learning.spaces import ORACLE
from meansend.simulate import TRIALS_SCHEMA
from meansend.stage import run_stage
from meansend.world import palette

ROOT = Path(__file__).resolve().parents[1]
ACTION = "pull"
SMALL = ["render.camera.width=160", "render.camera.height=120", "render.camera.focal_px=145.0",
         "segment.min_points=8", "rerun.samples=0"]
BASES = ("board", "plate", "crate", "tray")


def trial(scene_id: int, rng: np.random.Generator) -> dict:
    other = (float(rng.uniform(0.5, 0.9)), float(rng.uniform(-0.3, 0.3)), 0.0)
    toy = (other[0] + float(rng.uniform(-0.25, 0.25)), other[1] + float(rng.uniform(-0.3, 0.3)), 0.0)
    return {"scene_id": scene_id, "seed": 0, "action": ACTION, "placement": "beside",
            "other_name": BASES[scene_id % len(BASES)], "other_category": "base",
            "toy_name": "small cube", "toy_category": "toy",
            "other_color": list(palette.OTHER["yellow"]), "toy_color": list(palette.TOY["magenta"]),
            "other_position": list(other), "other_orientation": [0.0, 0.0, 0.0, 1.0],
            "toy_position": list(toy), "toy_orientation": [0.0, 0.0, 0.0, 1.0],
            "robot_joints": [0.0] * 8, "tool_position": [0.0, 0.0, 0.0],
            "tool_orientation": [0.0, 0.0, 0.0, 1.0], "relation": "beside",
            "success": bool(toy[1] > other[1]),  # a rule the histograms can learn
            "toy_displacement": [0.0, 0.0, 0.0], "toy_rise": 0.0,
            "other_displacement": [0.0, 0.0, 0.0], "failure": "none", "settle_attempts": 1}


def stage(name: str, tmp: Path, *args: str) -> None:
    module = load_stage(name)
    run_stage(module.main, module.parser(), ["--params", str(tmp / "params.yaml"), "--action",
                                             ACTION, "--workers", "1", *args])


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory) -> Path:
    """A repository-like folder (params.yaml, data/, models/) after train, on 32 scenes."""
    tmp = tmp_path_factory.mktemp("pipeline")
    (tmp / "params.yaml").write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL],
                                                    plugins_path=ROOT))
    rng = np.random.default_rng(7)
    d = {s: tmp / "data" / s / ACTION for s in ("simulate", "render", "segment", "featurize",
                                                 "balance", "train")}
    for folder in d.values():
        folder.mkdir(parents=True)
    write_table(d["simulate"] / "trials.parquet",
                pa.Table.from_pylist([trial(i, rng) for i in range(32)], schema=TRIALS_SCHEMA),
                params=stamp(tmp / "params.yaml", "simulate", ACTION), metadata={ACTION_KEY: ACTION})
    trials = ["--trials", str(d["simulate"] / "trials.parquet")]
    stage("render", tmp, *trials, "--out", str(d["render"] / "frames.parquet"),
          "--rerun", str(tmp / "rerun/render"))
    stage("segment", tmp, *trials, "--frames", str(d["render"] / "frames.parquet"),
          "--out", str(d["segment"] / "points.parquet"),
          "--dropped", str(d["segment"] / "dropped.parquet"),
          "--report", str(tmp / "segment.json"), "--rerun", str(tmp / "rerun/segment"))
    stage("featurize", tmp, *trials, "--points", str(d["segment"] / "points.parquet"),
          "--out", str(d["featurize"] / "features.parquet"), "--rerun", str(tmp / "rerun/featurize"))
    stage("balance", tmp, "--features", str(d["featurize"] / "features.parquet"), *trials,
          "--out", str(d["balance"] / "split.parquet"), "--report", str(tmp / "balance.json"))
    stage("train", tmp, "--features", str(d["featurize"] / "features.parquet"),
          "--split", str(d["balance"] / "split.parquet"), "--curve", str(tmp / "curve.csv"),
          "--curve-predictions", str(d["train"] / "curve_predictions.parquet"),
          "--models", str(tmp / "models" / ACTION), "--calibration", str(tmp / "calibration.json"),
          "--predictions", str(d["train"] / "predictions.parquet"), "--rerun", str(tmp / "rerun/train"))
    return tmp


def run_cli(tmp: Path, *args: str, capsys) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of `meansend <args>` run in `tmp`."""
    import os

    here = os.getcwd()
    os.chdir(tmp)
    try:
        main(list(args))
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    finally:
        os.chdir(here)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_predict_reproduces_the_pipeline_probabilities_from_exported_clouds(pipeline, capsys):
    table = read_table(pipeline / "data/train" / ACTION / "predictions.parquet", PREDICTIONS_SCHEMA)
    rows = table.to_pylist()
    assert rows, "the test split has scenes"
    card = read_json(pipeline / "models" / ACTION / "card.json")
    spaces = [s for s, e in card["spaces"].items() if e["fitted"] and s not in ORACLE]
    scenes = sorted({r["scene_id"] for r in rows})[:2]
    worst = 0.0
    for scene in scenes:
        out = pipeline / f"export-{scene}"
        code, printed, err = run_cli(pipeline, "export", ACTION, "--scene", str(scene),
                                     "--out", str(out), capsys=capsys)
        assert code == 0, err
        assert "wrote 10 files" in printed
        for suffix in ("ply", "pcd", "npy"):
            for space in spaces:
                code, printed, err = run_cli(
                    pipeline, "predict", "--toy", str(out / f"toy.{suffix}"),
                    "--other", str(out / f"other.{suffix}"), "--action", ACTION,
                    "--space", space, "--json", capsys=capsys)
                assert code == 0, err
                result = json.loads(printed)[ACTION]
                expected = next(r["probability"] for r in rows
                                if r["scene_id"] == scene and r["space"] == space)
                assert result["space"] == space
                worst = max(worst, abs(result["probability"] - expected))
    assert worst <= 1e-9


@pytest.mark.parametrize("foreign", ["trials", "frames", "points"])
def test_export_refuses_another_actions_file(pipeline, tmp_path, foreign):
    import pyarrow.parquet as pq

    from meansend.export import export_scene

    files = {"trials": pipeline / "data/simulate" / ACTION / "trials.parquet",
             "frames": pipeline / "data/render" / ACTION / "frames.parquet",
             "points": pipeline / "data/segment" / ACTION / "points.parquet"}
    table = pq.read_table(files[foreign])
    files[foreign] = tmp_path / f"{foreign}.parquet"  # the same rows, stamped for lift
    pq.write_table(table.replace_schema_metadata(
        {**table.schema.metadata, ACTION_KEY.encode(): b"lift"}), files[foreign])
    scene = int(table.column("scene_id")[0].as_py())
    with pytest.raises(ArtifactError, match=f"made for action 'lift', not '{ACTION}'"):
        export_scene(scene, tmp_path / "out", action=ACTION, **files)


@pytest.mark.parametrize(("stale", "stage"), [("trials", "simulate"), ("frames", "render"),
                                            ("points", "segment")])
def test_export_refuses_a_file_made_under_other_params(pipeline, tmp_path, stale, stage):
    import pyarrow.parquet as pq

    from meansend.artifacts import PARAMS_KEY, params_hash
    from meansend.export import export_scene

    other = tmp_path / "params.yaml"  # another seed: every file's stamp differs
    other.write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL, "seed=99"],
                                    plugins_path=ROOT))
    files = {"trials": pipeline / "data/simulate" / ACTION / "trials.parquet",
             "frames": pipeline / "data/render" / ACTION / "frames.parquet",
             "points": pipeline / "data/segment" / ACTION / "points.parquet"}
    table = pq.read_table(files[stale])
    files[stale] = tmp_path / f"{stale}.parquet"  # the same rows, stamped as another seed's
    pq.write_table(table.replace_schema_metadata(
        {**table.schema.metadata,
         PARAMS_KEY.encode(): params_hash(stamp(other, stage, ACTION)).encode()}), files[stale])
    scene = int(table.column("scene_id")[0].as_py())
    cfg = load_params(pipeline / "params.yaml")
    with pytest.raises(ArtifactError, match=f"{files[stale]}: made with other params"):
        export_scene(scene, tmp_path / "out", action=ACTION, cfg=cfg, **files)
    assert not (tmp_path / "out").exists()
    export_scene(scene, tmp_path / "out", action=ACTION, **files)  # with no params to check


def test_a_failed_export_leaves_the_folder_as_it_was(pipeline, tmp_path):
    from meansend.export import export_scene

    files = {"trials": pipeline / "data/simulate" / ACTION / "trials.parquet",
             "frames": pipeline / "data/render" / ACTION / "frames.parquet",
             "points": pipeline / "data/segment" / ACTION / "points.parquet"}
    scenes = sorted(set(read_table(files["points"], pa.schema([pa.field(
        "scene_id", pa.int64(), nullable=False)])).column("scene_id").to_pylist()))
    out = tmp_path / "out"
    export_scene(scenes[0], out, action=ACTION, **files)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert len(before) == 10
    for broken in ({"frames": tmp_path / "missing.parquet"}, {"trials": tmp_path / "missing.parquet"}):
        with pytest.raises(ArtifactError, match="missing.parquet: no such file"):
            export_scene(scenes[1], out, action=ACTION, **{**files, **broken})
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_bad_export_and_view_flags_are_one_line_errors(pipeline, capsys):
    for args, message in (
            (["export", ACTION, "--scene", str(2**63), "--out", "x"], "expected a scene id from 0"),
            (["export", ACTION, "--scene", "-1", "--out", "x"], "expected a scene id from 0"),
            (["view", ACTION, "--scene", "one"], "expected a scene id (an integer), got 'one'")):
        code, _, err = run_cli(pipeline, *args, capsys=capsys)
        assert code == 2 and message in err.strip().splitlines()[-1], err
    code, _, err = run_cli(pipeline, "export", ACTION, "--scene", "0", "--out", "", capsys=capsys)
    assert (code, err.strip()) == (2, "error: --out: give the folder to write (an empty path)")


def test_the_default_space_is_the_cards_best_by_learning_auc(pipeline, capsys):
    card = read_json(pipeline / "models" / ACTION / "card.json")
    out = pipeline / "export-default"
    scene = int(read_table(pipeline / "data/train" / ACTION / "predictions.parquet",
                           PREDICTIONS_SCHEMA).column("scene_id")[0].as_py())
    assert run_cli(pipeline, "export", ACTION, "--scene", str(scene), "--out", str(out),
                   capsys=capsys)[0] == 0
    code, printed, _ = run_cli(pipeline, "predict", "--toy", str(out / "toy.ply"), "--other",
                               str(out / "other.ply"), "--action", ACTION, "--json", capsys=capsys)
    assert code == 0
    assert json.loads(printed)[ACTION]["space"] == card["default_space"]
    assert card["features"]["featurize"]["bins_1d"] == 50
    assert card["spaces"][card["default_space"]]["order"][0] == "pca[0:18]"
    assert {"brier_before", "brier_after", "ece_before", "ece_after", "accuracy"} <= set(
        card["spaces"][card["default_space"]]["test"])


def test_the_rgbd_capture_gives_the_pipelines_point_clouds(pipeline):
    cfg = load_params(pipeline / "params.yaml")
    points = pipeline / "data/segment" / ACTION / "points.parquet"
    scene = int(read_table(points, pa.schema([pa.field("scene_id", pa.int64(), nullable=False)]))
                .column("scene_id")[0].as_py())
    out = pipeline / "capture"
    assert main_ok(pipeline, "export", ACTION, "--scene", str(scene), "--out", str(out))
    camera = read_camera(out / "camera.yaml")
    colour = read_colour(out / "colour.png", camera.intrinsics)
    expected = scene_points(points, scene)
    exact = capture_clouds(read_depth(out / "depth.npy", camera.intrinsics), colour, camera,
                           read_colours(out / "camera.yaml"), cfg.segment)
    for role, cloud in expected.items():
        np.testing.assert_array_equal(exact.clouds[role], cloud)
    # millimetre PNG depth: the same pixels, each point within the half-millimetre rounding
    # of its depth, which moves it along its ray by at most 1.21 times that at the image's
    # corners (the rim filter's 2 cm tolerance is far above it)
    rounded = capture_clouds(read_depth(out / "depth.png", camera.intrinsics), colour, camera,
                             read_colours(out / "camera.yaml"), cfg.segment)
    for role, cloud in expected.items():
        assert rounded.clouds[role].shape == cloud.shape
        assert np.abs(rounded.clouds[role] - cloud).max() <= 1.21 * 0.5e-3 + 1e-6


def main_ok(cwd: Path, *args: str) -> bool:
    import os

    here = os.getcwd()
    os.chdir(cwd)
    try:
        main(list(args))
        return True
    except SystemExit:
        return False
    finally:
        os.chdir(here)


def test_predict_from_a_capture_with_json_and_a_rerun_recording(pipeline, capsys):
    out = pipeline / "capture"
    if not (out / "camera.yaml").is_file():
        scene = int(read_table(pipeline / "data/train" / ACTION / "predictions.parquet",
                               PREDICTIONS_SCHEMA).column("scene_id")[0].as_py())
        assert main_ok(pipeline, "export", ACTION, "--scene", str(scene), "--out", str(out))
    rrd = pipeline / "novel.rrd"
    code, printed, err = run_cli(pipeline, "predict", "--depth", str(out / "depth.npy"),
                                 "--colour", str(out / "colour.png"), "--camera",
                                 str(out / "camera.yaml"), "--action", ACTION, "--json",
                                 "--rerun", str(rrd), capsys=capsys)
    assert code == 0, err
    result = json.loads(printed)
    assert set(result) == {ACTION}
    # the capture's depth.npy gives the pipeline's clouds bit for bit (the test above), so
    # the same prediction as from the scene's exported clouds
    code, printed, err = run_cli(pipeline, "predict", "--toy", str(out / "toy.npy"), "--other",
                                 str(out / "other.npy"), "--action", ACTION, "--json",
                                 capsys=capsys)
    assert code == 0, err
    from_clouds = json.loads(printed)[ACTION]
    assert result[ACTION]["space"] == from_clouds["space"]
    assert abs(result[ACTION]["probability"] - from_clouds["probability"]) <= 1e-9
    rerun = shutil.which("rerun", path=str(ROOT / ".venv" / "bin")) or shutil.which("rerun")
    if rerun:
        subprocess.run([rerun, "rrd", "verify", str(rrd)], check=True, capture_output=True)
        printed = subprocess.run([rerun, "rrd", "print", str(rrd)], check=True,
                                 capture_output=True, text=True).stdout
        for entity in ("/world/points/toy", "/world/points/other", "/world/camera/colour",
                       f"/scene/prediction/{ACTION}"):
            assert entity in printed
    code, printed, _ = run_cli(pipeline, "predict", "--depth", str(out / "depth.npy"),
                               "--colour", str(out / "colour.png"), "--camera",
                               str(out / "camera.yaml"), "--action", ACTION, capsys=capsys)
    assert code == 0 and printed.splitlines()[1].startswith(ACTION)


def one_line_error(pipeline: Path, capsys, *args: str) -> str:
    code, _, err = run_cli(pipeline, "predict", *args, capsys=capsys)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


def cloud_pair(pipeline: Path) -> Path:
    out = pipeline / "pair"
    if not (out / "toy.npy").is_file():
        points = pipeline / "data/segment" / ACTION / "points.parquet"
        scene = int(read_table(points, pa.schema([pa.field("scene_id", pa.int64(),
                                                           nullable=False)]))
                    .column("scene_id")[0].as_py())
        for role, cloud in scene_points(points, scene).items():
            write_cloud(out / f"{role}.npy", cloud)
    return out


def test_bad_clouds_are_one_line_errors_naming_the_file(pipeline, capsys, tmp_path):
    pair = cloud_pair(pipeline)
    other = str(pair / "other.npy")
    (tmp_path / "empty.ply").write_bytes(b"")
    (tmp_path / "garbage.pcd").write_bytes(b"\x00\x01 not a point cloud \xff")
    (tmp_path / "garbage.ply").write_text("ply\nformat nonsense\n")
    np.save(tmp_path / "flat.npy", np.zeros((5, 2)))
    np.save(tmp_path / "none.npy", np.zeros((0, 3)))
    toy = np.load(pair / "toy.npy").astype(np.float64)
    np.save(tmp_path / "nan.npy", np.vstack([toy, [[np.nan, 0.0, 0.0]]]))
    np.save(tmp_path / "inf.npy", np.vstack([toy, [[0.0, np.inf, 0.0]]]))
    np.save(tmp_path / "mm.npy", toy * 1000.0)
    np.save(tmp_path / "far.npy", toy + [5.0, 0.0, 0.0])
    np.save(tmp_path / "behind.npy", toy - [2.0, 0.0, 0.0])
    cases = {"missing.ply": "no such file", "empty.ply": "not a readable PLY",
             "garbage.pcd": "not a readable PCD", "garbage.ply": "not a readable PLY",
             "flat.npy": "expected (N, 3)", "none.npy": "no points", "nan.npy": "NaN or infinite",
             "inf.npy": "NaN or infinite", "mm.npy": "millimetres", "far.npy": "workspace",
             "behind.npy": "workspace"}
    (tmp_path / "cloud.txt").write_text("1 2 3\n")
    cases["cloud.txt"] = "unknown point-cloud format"
    # ASCII files cut short or padded: their readers take the rows that are there
    rows = "".join(f"{x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in toy)
    ply = ("ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n")
    (tmp_path / "cut.ply").write_text(ply.format(n=len(toy) + 5) + rows)
    (tmp_path / "padded.ply").write_text(ply.format(n=len(toy) - 5) + rows)
    pcd = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\n"
           "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n")
    (tmp_path / "cut.pcd").write_text(pcd.format(n=len(toy) + 5) + rows)
    (tmp_path / "padded.pcd").write_text(pcd.format(n=len(toy) - 5) + rows)
    np.save(tmp_path / "few.npy", toy[:7])
    (tmp_path / "folder.ply").mkdir()
    cases.update({"cut.ply": f"declares {len(toy) + 5} vertices, the file holds {len(toy)}",
                  "padded.ply": f"declares {len(toy) - 5} rows of data, the file holds {len(toy)}",
                  "cut.pcd": f"declares POINTS {len(toy) + 5}, the file holds {len(toy)}",
                  "padded.pcd": f"declares POINTS {len(toy) - 5}, the file holds {len(toy)}",
                  "few.npy": "7 points, fewer than segment.min_points = 8",
                  "folder.ply": "a folder, not a file"})
    (tmp_path / "whole.ply").write_text(ply.format(n=len(toy)) + rows)  # the same rows, whole
    code, _, err = run_cli(pipeline, "predict", "--toy", str(tmp_path / "whole.ply"), "--other",
                           other, "--action", ACTION, capsys=capsys)
    assert code == 0, err
    for name, message in cases.items():
        line = one_line_error(pipeline, capsys, "--toy", str(tmp_path / name), "--other", other,
                              "--action", ACTION)
        assert str(tmp_path / name) in line and message in line, line
    # one cloud given for both objects (another format of the same points too)
    np.save(tmp_path / "other-again.npy", np.load(other)[::-1])  # in another order too
    for toy_file in (other, str(tmp_path / "other-again.npy")):
        line = one_line_error(pipeline, capsys, "--toy", toy_file, "--other", other,
                              "--action", ACTION)
        assert line.startswith(f"error: {toy_file}: the toy's cloud holds the same points as "
                               f"{other}"), line


def test_bad_models_actions_and_spaces_are_one_line_errors(pipeline, capsys, tmp_path):
    pair = cloud_pair(pipeline)
    clouds = ["--toy", str(pair / "toy.npy"), "--other", str(pair / "other.npy")]
    line = one_line_error(pipeline, capsys, *clouds, "--action", "juggle")
    assert "--action juggle: unknown action" in line
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--space", "4d")
    assert "--space 4d: unknown space" in line
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--space", "relation")
    assert "ground-truth relation" in line
    line = one_line_error(pipeline, capsys, *clouds, "--action", "lift")  # never trained
    assert str(Path("models/lift/card.json")) in line
    for flag, value in (("--camera", "camera.yaml"), ("--toy-colour", "1,2,3"),
                        ("--other-colour", "999,0,0")):
        line = one_line_error(pipeline, capsys, *clouds, flag, value, "--action", ACTION)
        assert line.startswith(f"error: {flag}: only with an RGB-D capture"), line
    models = tmp_path / "models"
    shutil.copytree(pipeline / "models" / ACTION, models / "lift")  # pull's models as lift's
    line = one_line_error(pipeline, capsys, *clouds, "--action", "lift", "--models", str(models))
    assert line == f"error: {models / 'lift' / 'card.json'}: made for action {ACTION!r}, not 'lift'"
    shutil.copytree(pipeline / "models" / ACTION, models / ACTION)
    card = read_json(models / ACTION / "card.json")
    default = card["default_space"]
    (models / ACTION / f"{default}.skops").unlink()
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--models", str(models))
    assert f"{default}.skops: no such model file" in line
    (models / ACTION / f"{default}.skops").write_bytes(b"PK\x03\x04 not really a zip")
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--models", str(models))
    assert f"{default}.skops: not the model file its card" in line  # its sha256 differs
    record_sha256(models / ACTION, default)
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--models", str(models))
    assert f"{default}.skops: not a skops model file" in line
    card = read_json(models / ACTION / "card.json")
    wrong = json.loads(json.dumps(card))
    wrong["spaces"][default]["order"] = list(reversed(wrong["spaces"][default]["order"]))
    write_json(models / ACTION / "card.json", wrong)
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--models", str(models))
    assert str(models / ACTION / "card.json") in line and "reads features" in line
    wrong = json.loads(json.dumps(card))
    wrong["features"]["schema"] = "0-old"
    write_json(models / ACTION / "card.json", wrong)
    line = one_line_error(pipeline, capsys, *clouds, "--action", ACTION, "--models", str(models))
    assert str(models / ACTION / "card.json") in line and "features schema" in line


def test_bad_captures_are_one_line_errors(pipeline, capsys, tmp_path):
    out = pipeline / "capture"
    if not (out / "camera.yaml").is_file():
        scene = int(read_table(pipeline / "data/train" / ACTION / "predictions.parquet",
                               PREDICTIONS_SCHEMA).column("scene_id")[0].as_py())
        assert main_ok(pipeline, "export", ACTION, "--scene", str(scene), "--out", str(out))
    camera = yaml.safe_load((out / "camera.yaml").read_text())
    broken = dict(camera, pose={"position": [0, 0, 1], "rotation": [[1, 0, 0], [0, 2, 0],
                                                                    [0, 0, 1]]})
    (tmp_path / "rotation.yaml").write_text(yaml.safe_dump(broken))
    (tmp_path / "nofx.yaml").write_text(yaml.safe_dump(
        dict(camera, intrinsics={k: v for k, v in camera["intrinsics"].items() if k != "fx"})))
    (tmp_path / "bad.yaml").write_text("intrinsics: [unclosed\n")
    (tmp_path / "garbage.png").write_bytes(b"\x89PNG nonsense")
    capture = {"--depth": str(out / "depth.npy"), "--colour": str(out / "colour.png"),
               "--camera": str(out / "camera.yaml")}

    def fails(message: str, **changed: str) -> None:
        args = [a for k, v in {**capture, **changed}.items() for a in (k, v)]
        line = one_line_error(pipeline, capsys, *args, "--action", ACTION)
        assert message in line, line

    fails("pose.rotation: not a rotation matrix", **{"--camera": str(tmp_path / "rotation.yaml")})
    fails("intrinsics.fx", **{"--camera": str(tmp_path / "nofx.yaml")})
    fails("not valid YAML", **{"--camera": str(tmp_path / "bad.yaml")})
    fails(f"{tmp_path / 'garbage.png'}: not a readable PNG",
          **{"--colour": str(tmp_path / "garbage.png")})
    fails("fewer than segment.min_points", **{"--toy-colour": "1,2,250"})
    fails("--pose: only for two clouds", **{"--pose": str(out / "camera.yaml")})
    np.save(tmp_path / "mm.npy", np.load(out / "depth.npy") * 1000.0)
    fails(f"{tmp_path / 'mm.npy'}: no depth reading within the camera's near..far (0.8..4 m) "
          "(millimetres? a .npy depth is in metres)", **{"--depth": str(tmp_path / "mm.npy")})
    fails("--toy-colour: expected an RGB colour", **{"--toy-colour": "red"})
    fails(f"{out / 'colour.png'}: ", **{"--depth": str(out / "colour.png")})


def test_check_cloud_accepts_the_workspace_and_refuses_its_outside():
    cloud = np.array([[0.6, 0.1, 0.0], [0.65, 0.12, 0.05]])
    assert check_cloud(cloud, "c", 1.8) is cloud
    with pytest.raises(CloudError, match="c: 2 of 2 points lie outside"):
        check_cloud(cloud + [0.0, 0.0, 3.0], "c", 1.8)


def test_clouds_round_trip_through_every_format_bit_for_bit(tmp_path):
    points = np.random.default_rng(0).random((50, 3)).astype(np.float32)
    for suffix in ("ply", "pcd", "npy"):
        write_cloud(tmp_path / f"c.{suffix}", points)
        np.testing.assert_array_equal(read_cloud(tmp_path / f"c.{suffix}"), points)


def test_camera_frame_clouds_with_a_pose_give_the_robot_frame_prediction(pipeline, capsys):
    pair = cloud_pair(pipeline)
    out = pipeline / "capture"
    if not (out / "camera.yaml").is_file():
        scene = int(read_table(pipeline / "data/train" / ACTION / "predictions.parquet",
                               PREDICTIONS_SCHEMA).column("scene_id")[0].as_py())
        assert main_ok(pipeline, "export", ACTION, "--scene", str(scene), "--out", str(out))
    pose = read_camera(out / "camera.yaml").pose
    for role in ("other", "toy"):
        robot = np.load(pair / f"{role}.npy").astype(np.float64)
        np.save(pair / f"{role}-camera.npy", (robot - pose.position) @ pose.rotation)
    results = []
    for suffix, extra in (("", []), ("-camera", ["--pose", str(out / "camera.yaml")])):
        code, printed, err = run_cli(pipeline, "predict", "--toy", str(pair / f"toy{suffix}.npy"),
                                     "--other", str(pair / f"other{suffix}.npy"), "--action",
                                     ACTION, "--json", *extra, capsys=capsys)
        assert code == 0, err
        results.append(json.loads(printed)[ACTION])
    # the two frames differ by float64 rounding only, far below the float32 the points are kept in
    assert results[0]["space"] == results[1]["space"]
    assert abs(results[0]["probability"] - results[1]["probability"]) < 1e-6
    line = one_line_error(pipeline, capsys, "--toy", str(pair / "toy-camera.npy"), "--other",
                          str(pair / "other-camera.npy"), "--action", ACTION)
    assert "workspace" in line and "--pose" in line  # without the pose: off the table


# Fast checks of predict's inputs: a hand-made models folder and synthetic clouds, no pipeline.


@pytest.fixture
def small_models(tmp_path, tiny_params) -> list[str]:
    """The predict flags of two synthetic clouds and a models folder of one action, `pull`,
    whose card serves a `pca` forest fitted on random values (what a model is, not what
    success is): the card, the model file or a cloud is then spoilt by each test."""
    from fixtures.synthetic_scenes import synthetic_scene
    from sklearn.ensemble import RandomForestClassifier

    from meansend.learning.models import CARD_VERSION, features_schema_id, skops_bytes

    rng = np.random.default_rng(3)
    other, toy = synthetic_scene(rng, "beside", 200, 120)
    np.save(tmp_path / "other.npy", other)
    np.save(tmp_path / "toy.npy", toy)
    featurize = yaml.safe_load(tiny_params.read_text())["featurize"]
    folder = tmp_path / "models" / ACTION
    folder.mkdir(parents=True)
    write_json(folder / "card.json", {
        "card_version": CARD_VERSION, "action": ACTION, "default_space": "pca",
        "features": {"schema": features_schema_id(featurize), "featurize": featurize},
        "spaces": {"pca": {"fitted": True, "order": ["pca[0:18]"], "file": "pca.skops"},
                   "relation": {"fitted": True, "order": ["relation[0:4]"],
                                "file": "relation.skops"}}})
    x = rng.normal(size=(30, 18))
    model = RandomForestClassifier(n_estimators=3, random_state=0).fit(x, x[:, 0] > 0)
    (folder / "pca.skops").write_bytes(skops_bytes(model))
    record_sha256(folder, "pca")
    return ["--params", str(tiny_params), "--models", str(tmp_path / "models"),
            "--other", str(tmp_path / "other.npy"), "--toy", str(tmp_path / "toy.npy"),
            "--action", ACTION]


def test_the_small_models_folder_predicts(small_models, tmp_path, capsys):
    code, printed, err = run_cli(tmp_path, "predict", *small_models, "--json", capsys=capsys)
    assert code == 0, err
    assert json.loads(printed)[ACTION]["space"] == "pca"


def test_by_default_an_action_with_no_fitted_model_is_left_out_with_its_reason(
        small_models, tmp_path, capsys, tiny_params):
    models = tmp_path / "models"
    actions = list(yaml.safe_load(tiny_params.read_text())["actions"])
    for action in actions:  # pull's models serve every action here; lift has none
        if action != ACTION:
            shutil.copytree(models / ACTION, models / action)
            card = read_json(models / action / "card.json")
            write_json(models / action / "card.json", dict(card, action=action))
    card = read_json(models / "lift" / "card.json")
    write_json(models / "lift" / "card.json", dict(card, default_space=None, spaces={
        "pca": {"fitted": False, "reason": "too few balanced scenes of both outcomes to fit a "
                                           "model"}}))
    flags = [f for f in small_models if f != ACTION and f != "--action"]
    code, printed, err = run_cli(tmp_path, "predict", *flags, "--json", capsys=capsys)
    assert code == 0, err
    assert list(json.loads(printed)) == [a for a in actions if a != "lift"]
    notes = err.strip().splitlines()
    assert notes[0] == ("note: lift: no model to predict with (too few balanced scenes of both "
                        "outcomes to fit a model), left out")
    # pull's hand-made models, copied: their cards record no params hash, so each is noted
    assert [n.split(":")[1].strip() for n in notes[1:]] == [a for a in actions if a != "lift"]
    assert all(n.endswith("; predicted with it as trained") for n in notes[1:]), notes
    code, printed, err = run_cli(tmp_path, "predict", *flags, "--space", "pca", "--json",
                                 capsys=capsys)  # a forced space: in no space has lift a model
    assert code == 0 and "lift" not in json.loads(printed) and "note: lift" in err, err
    code, _, err = run_cli(tmp_path, "predict", *flags, "--action", "lift", capsys=capsys)
    assert code == 2 and "lift has no fitted model" in err, err  # named, it is an error


def test_a_card_that_is_not_utf8_is_a_one_line_error(small_models, tmp_path, capsys):
    card = tmp_path / "models" / ACTION / "card.json"
    card.write_bytes(b'{"card_version": 1, "default_space": "\xff\xfe"}')
    line = one_line_error(tmp_path, capsys, *small_models)
    assert str(card) in line and "UTF-8" in line, line


@pytest.mark.parametrize(("default", "message"), [
    ("nosuch", "default_space 'nosuch': unknown space for pull"),
    ("relation", "default_space 'relation': the 'relation' space reads the ground-truth relation"),
    (3, "default_space: expected a space name"),
    (["pca"], "default_space: expected a space name"),
])
def test_a_cards_default_space_must_be_a_fitted_non_oracle_space(small_models, tmp_path, capsys,
                                                                default, message):
    card = tmp_path / "models" / ACTION / "card.json"
    write_json(card, dict(read_json(card), default_space=default))
    line = one_line_error(tmp_path, capsys, *small_models)
    assert f"{card}: {message}" in line, line


def record_sha256(folder, space: str) -> None:
    """Write the sha256 of `folder`'s `<space>.skops` into its card, as train does."""
    import hashlib

    card = read_json(folder / "card.json")
    card["spaces"][space]["sha256"] = hashlib.sha256((folder / f"{space}.skops").read_bytes()).hexdigest()
    write_json(folder / "card.json", card)


@pytest.mark.parametrize("kind", ["another file", "a path outside", "no sha256"])
def test_a_model_file_its_card_does_not_name_is_refused(small_models, tmp_path, capsys, kind):
    # a skops file copied in from another action or run loaded as this one's, exit 0
    from sklearn.ensemble import RandomForestClassifier

    from meansend.learning.models import skops_bytes

    folder = tmp_path / "models" / ACTION
    card = read_json(folder / "card.json")
    if kind == "another file":
        x = np.random.default_rng(1).normal(size=(30, 18))
        other = RandomForestClassifier(n_estimators=3, random_state=1).fit(x, x[:, 1] > 0)
        (folder / "pca.skops").write_bytes(skops_bytes(other))
        expected = f"{folder / 'pca.skops'}: not the model file its card {folder / 'card.json'} names"
    elif kind == "a path outside":
        card["spaces"]["pca"]["file"] = "../pour/pca.skops"
        expected = f"{folder / 'card.json'}: spaces.pca.file: '../pour/pca.skops', expected 'pca.skops'"
    else:
        del card["spaces"]["pca"]["sha256"]
        expected = f"{folder / 'card.json'}: spaces.pca.sha256: missing"
    write_json(folder / "card.json", card)
    line = one_line_error(tmp_path, capsys, *small_models)
    assert line.startswith(f"error: {expected}"), line


@pytest.mark.parametrize("kind", ["array", "regressor", "unfitted", "three classes", "no file"])
def test_a_model_file_that_is_no_fitted_classifier_is_a_one_line_error(small_models, tmp_path,
                                                                      capsys, kind):
    import skops.io
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.linear_model import LinearRegression

    folder = tmp_path / "models" / ACTION
    path = folder / "pca.skops"
    x = np.random.default_rng(0).normal(size=(30, 18))
    if kind == "no file":
        card = read_json(folder / "card.json")
        del card["spaces"]["pca"]["file"]
        write_json(folder / "card.json", card)
        line = one_line_error(tmp_path, capsys, *small_models)
        assert f"{folder / 'card.json'}: spaces.pca.file: missing" in line, line
        return
    model = {"array": np.zeros(3), "regressor": LinearRegression().fit(x, x[:, 0]),
             "unfitted": RandomForestClassifier(n_estimators=3),
             "three classes": RandomForestClassifier(n_estimators=3, random_state=0).fit(
                 x, np.digitize(x[:, 0], [-0.5, 0.5]))}[kind]
    skops.io.dump(model, path)
    record_sha256(folder, "pca")  # so that load_model's checks are reached
    line = one_line_error(tmp_path, capsys, *small_models)
    expected = "expected the two outcomes" if kind == "three classes" else "not a fitted classifier"
    assert f"{path}: " in line and expected in line, line


@pytest.mark.parametrize("dtype", [np.complex128, np.bool_, "U4", "m8[s]", object])
def test_a_cloud_of_non_real_numbers_is_a_one_line_error(small_models, tmp_path, capsys, dtype):
    import warnings

    toy = np.load(tmp_path / "toy.npy")
    bad = tmp_path / "bad.npy"
    np.save(bad, toy.astype(dtype) if dtype is not object else toy.astype(object))
    args = [a if a != str(tmp_path / "toy.npy") else str(bad) for a in small_models]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # complex once passed with its imaginary part dropped
        line = one_line_error(tmp_path, capsys, *args)
    assert f"{bad}: " in line, line
    if dtype is not object:  # object arrays need pickle, which the reader refuses
        assert "expected (N, 3) real numbers" in line, line


@pytest.mark.parametrize(("key", "value", "message"), [
    ("fx", 0, "expected a positive focal length"),
    ("fy", 0.0, "expected a positive focal length"),
    ("fx", -145.0, "expected a positive focal length"),
    ("fx", 1e-300, "1e-300 gives a field of view of 180.0 degrees across the 4 pixels of the width"),
    ("fy", 0.1, "0.1 gives a field of view of 172.4 degrees across the 3 pixels of the height"),
    ("fy", float("nan"), "expected a finite number"),
    ("cx", float("inf"), "expected a finite number"),
    ("cy", "middle", "expected a finite number"),
    ("width", 0, "expected a positive whole number"),
    ("height", 2.5, "expected a positive whole number"),
    ("near", -0.1, "expected a distance >= 0"),
    ("far", 0.2, "expected more than near"),
])
def test_bad_camera_intrinsics_are_one_line_errors_naming_the_key(small_models, tmp_path, capsys,
                                                                 key, value, message):
    from PIL import Image

    intrinsics = {"width": 4, "height": 3, "fx": 145.0, "fy": 145.0, "cx": 2.0, "cy": 1.5,
                  "near": 0.4, "far": 4.0, key: value}
    camera = tmp_path / "camera.yaml"
    camera.write_text(yaml.safe_dump({
        "intrinsics": intrinsics,
        "pose": {"position": [0.0, 0.0, 1.0], "rotation": [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]},
        "colours": {"other": list(palette.OTHER["yellow"]), "toy": list(palette.TOY["magenta"])}}))
    np.save(tmp_path / "depth.npy", np.ones((3, 4), np.float32))
    Image.fromarray(np.zeros((3, 4, 3), np.uint8)).save(tmp_path / "colour.png")
    capture = ["--depth", str(tmp_path / "depth.npy"), "--colour", str(tmp_path / "colour.png"),
               "--camera", str(camera)]
    line = one_line_error(tmp_path, capsys, *small_models[:4], *capture, "--action", ACTION)
    assert f"{camera}: intrinsics.{key}: {message}" in line, line


def test_models_trained_with_other_params_are_named_on_stderr(pipeline, capsys, tmp_path):
    pair = cloud_pair(pipeline)
    clouds = ["--toy", str(pair / "toy.npy"), "--other", str(pair / "other.npy"),
              "--action", ACTION]
    code, out, err = run_cli(pipeline, "predict", *clouds, capsys=capsys)
    assert code == 0 and err == "", err  # this params.yaml's models: nothing to say
    other = tmp_path / "params.yaml"  # another seed: the models are not what it makes
    other.write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL, "seed=99"],
                                    plugins_path=ROOT))
    code, out_other, err = run_cli(pipeline, "predict", *clouds, "--params", str(other),
                                   "--models", str(pipeline / "models"), capsys=capsys)
    assert code == 0 and out_other == out, err  # predicted with the models as trained
    assert err.strip() == (f"note: {ACTION}: {pipeline / 'models' / ACTION}: trained with other "
                           f"params than {other}'s (stale, or made elsewhere); predicted with it "
                           "as trained")
    # this repository's models folder and params file, the params edited since train: the hint
    params = pipeline / "params.yaml"
    original = params.read_text()
    try:
        params.write_text(compose_params(ROOT / "conf", ["profile=tiny", *SMALL, "seed=99"],
                                         plugins_path=ROOT))
        code, _, err = run_cli(pipeline, "predict", *clouds, capsys=capsys)
    finally:
        params.write_text(original)
    assert code == 0 and err.strip() == (
        f"note: {ACTION}: models/{ACTION}: trained with other params than params.yaml's (stale, "
        "or made elsewhere; `dvc repro` makes this one's); predicted with it as trained"), err
    # a card that records no hash: nothing is known of its params
    models = tmp_path / "models"
    shutil.copytree(pipeline / "models" / ACTION, models / ACTION)
    card = read_json(models / ACTION / "card.json")
    del card["params_hash"]
    write_json(models / ACTION / "card.json", card)
    code, _, err = run_cli(pipeline, "predict", *clouds, "--models", str(models), capsys=capsys)
    assert code == 0 and err.strip() == (
        f"note: {ACTION}: {models / ACTION}: its card records no params hash (which params "
        "trained it is unknown); predicted with it as trained"), err
