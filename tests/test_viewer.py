"""`meansend view`: finds every stage's layer of an action's scenes and lays them out."""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import rerun as rr

from meansend.errors import MeansendError
from meansend.recording import open_recording, recording_id
from meansend.recording.viewer import open_viewer, recording_files, save_blueprint

RERUN = str(Path(sys.executable).parent / "rerun")


def _layers(root: Path) -> None:
    for stage, entity in (("simulate", "scene/outcome"), ("segment", "world/points/toy")):
        for scene in (0, 1):
            with open_recording("lift", scene, root / stage / "lift" / f"scene-{scene}.rrd") as rec:
                if entity.startswith("world"):
                    rec.log(entity, rr.Points3D([[0.0, 0.0, 0.0]]), static=True)
                else:
                    rec.log(entity, rr.TextDocument("success"), static=True)


def test_files_of_one_scene_or_all(tmp_path):
    _layers(tmp_path)
    assert len(recording_files(tmp_path, "lift")) == 4
    assert [p.parts[-3] for p in recording_files(tmp_path, "lift", 1)] == ["segment", "simulate"]
    with pytest.raises(MeansendError, match="no recordings of pour"):
        recording_files(tmp_path, "pour")


def test_recording_ids_are_fixed_so_layers_merge():
    assert recording_id("rake-pull", 3) == "meansend/rake-pull/scene-3"


def test_blueprint_is_a_valid_rerun_file(tmp_path):
    path = save_blueprint(tmp_path / "layout.rbl")
    assert subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True).returncode == 0


def test_save_merges_every_layer_into_one_recording(tmp_path):
    _layers(tmp_path)
    merged = tmp_path / "lift.rrd"
    open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=str(merged))
    printed = subprocess.run([RERUN, "rrd", "print", str(merged)], capture_output=True,
                             text=True).stdout
    assert "/scene/outcome" in printed and "/world/points/toy" in printed
    # one recording, scene 0's, holding every layer (rrd print lists each store once)
    assert printed.count("Recording,") == 1 and '"meansend/lift/scene-0"' in printed
    assert "meansend/lift/scene-1" not in printed


def test_print_command_lists_the_files_and_the_layout(tmp_path, capsys):
    _layers(tmp_path)
    open_viewer("lift", rerun_dir=str(tmp_path), dry_run=True)
    command = capsys.readouterr().out
    assert command.count(".rrd") == 4 and "layout.rbl" in command
    # the command runs as printed: every file it names is still there
    for word in shlex.split(command)[1:]:
        assert Path(word).is_file(), f"{word} of the printed command is gone"


@pytest.mark.parametrize(("damage", "message"), [
    ("garbage", "not a Rerun recording"),
    ("empty", "not a Rerun recording"),
    ("cut", "not a whole Rerun recording"),
    ("header only", "not a whole Rerun recording"),
    ("folder", "cannot read"),
])
def test_a_damaged_layer_is_named_not_skipped(tmp_path, damage, message):
    # rerun's merge and viewer pass over such a file with a line in their log, at most
    _layers(tmp_path)
    layer = tmp_path / "segment" / "lift" / "scene-0.rrd"
    good = layer.read_bytes()
    if damage == "garbage":
        layer.write_text("garbage\n")
    elif damage == "empty":
        layer.write_bytes(b"")
    elif damage == "cut":
        layer.write_bytes(good[: len(good) // 2])
    elif damage == "header only":  # rrd verify alone says "0 files verified without error"
        layer.write_bytes(good[:40])
    else:
        layer.unlink()
        layer.mkdir()
    merged = tmp_path / "lift.rrd"
    with pytest.raises(MeansendError) as info:
        open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=str(merged))
    assert str(info.value).startswith(f"{layer}: {message}"), info.value
    assert not merged.exists()


@pytest.mark.parametrize("source", [("pour", 0), ("lift", 1)])
def test_a_layer_of_another_action_or_scene_is_named_not_merged(tmp_path, source):
    # the viewer would show it as a second recording, and `rrd merge` merge both into one file
    _layers(tmp_path)
    layer = tmp_path / "segment" / "lift" / "scene-0.rrd"
    with open_recording(*source, layer) as rec:  # copied in from pour's layer, or scene 1's
        rec.log("world/points/toy", rr.Points3D([[0.0, 0.0, 0.0]]), static=True)
    merged = tmp_path / "lift.rrd"
    with pytest.raises(MeansendError) as info:
        open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=str(merged))
    assert str(info.value).startswith(
        f"{layer}: holds recording {recording_id(*source)!r}, not 'meansend/lift/scene-0'"), info.value
    assert not merged.exists()


def test_a_merge_that_fails_leaves_the_earlier_saved_file(tmp_path, monkeypatch):
    from meansend.recording import viewer

    _layers(tmp_path)
    fake = tmp_path / "rerun"  # a merge that writes half its output, then fails
    fake.write_text('#!/bin/sh\nfor a; do last=$a; done\necho half > "$last"\n'
                    'echo "merge failed: no space left" >&2\nexit 1\n')
    fake.chmod(0o755)
    monkeypatch.setattr(viewer, "rerun_executable", lambda: str(fake))
    monkeypatch.setattr(viewer, "check_recordings", lambda files, rerun: None)
    saved = tmp_path / "out" / "lift.rrd"
    saved.parent.mkdir()
    saved.write_text("an earlier merge")
    with pytest.raises(MeansendError, match="rerun exited with status 1 merge failed: no space left"):
        open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=str(saved))
    assert saved.read_text() == "an earlier merge"
    assert [p.name for p in saved.parent.iterdir()] == ["lift.rrd"]  # no temporary file left


def test_save_to_no_path_or_a_folder_is_refused_before_the_merge(tmp_path):
    _layers(tmp_path)
    with pytest.raises(MeansendError, match=r"^--save: give the \.rrd file to write"):
        open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=" ")
    with pytest.raises(MeansendError, match=rf"^{tmp_path / 'segment'}: a folder, not a file"):
        open_viewer("lift", scene=0, rerun_dir=str(tmp_path), save=str(tmp_path / "segment"))
