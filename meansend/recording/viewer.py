"""Open an action's recordings, every stage's layer together, in the Rerun viewer.

The stages write `reports/rerun/<stage>/<action>/scene-<id>.rrd`; all files of one scene
share a recording id, so the viewer shows them as one recording. A blueprint lays out the
3D world beside the camera images and the scene's relation, outcome and predictions.
"""

from __future__ import annotations

import logging
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from meansend.artifacts import atomic_path
from meansend.errors import MeansendError
from meansend.recording import APPLICATION_ID, recording_id

log = logging.getLogger(__name__)

LAYOUT_FILE = "layout.rbl"  # the viewer layout, written beside the stages' folders
# The stream header every .rrd that rerun-sdk 0.41 writes starts with. `rerun rrd merge` and
# `rrd verify` pass over a file without it (garbage, an empty file) as holding nothing.
RRD_MAGIC = b"RRF2"
# Where the first message, the store's header naming its recording id, lies (56 bytes in).
HEADER_BYTES = 512


def recording_files(rerun_dir: str | Path, action: str, scene: int | None = None) -> list[Path]:
    """Every stage's recording files of `action` (of one scene if given), sorted by stage order."""
    pattern = f"scene-{scene}.rrd" if scene is not None else "scene-*.rrd"
    files = sorted(Path(rerun_dir).glob(f"*/{action}/{pattern}"))
    if not files:
        which = f"scene {scene} of {action}" if scene is not None else action
        raise MeansendError(f"{rerun_dir}: no recordings of {which} (run `dvc repro` first; "
                            f"sample scenes are 0 .. rerun.samples-1)")
    return files


def check_recordings(files: list[Path], rerun: str) -> None:
    """A MeansendError naming the first of `files` that is no whole Rerun recording: not one
    at all (checked here), or cut short (`rerun rrd verify`), which the viewer and `rrd merge`
    would skip with no more than a line in their log; or one of another scene or action than
    its name says (which they would show, or merge, as a second recording)."""
    heads = []
    for path in files:
        try:
            with open(path, "rb") as f:
                heads.append(f.read(HEADER_BYTES))
        except OSError as exc:
            raise MeansendError(f"{path}: cannot read ({exc.strerror or exc})") from None
        if heads[-1][:len(RRD_MAGIC)] != RRD_MAGIC:
            raise MeansendError(f"{path}: not a Rerun recording (run the stage that wrote it again)")
    result = _verify(rerun, files)
    verified = re.search(r"(\d+) files? verified", result.stdout + result.stderr)
    if result.returncode == 0 and verified and int(verified[1]) == len(files):
        for path, head in zip(files, heads, strict=True):
            check_recording_id(path, head)
        return
    for line in (result.stdout + result.stderr).splitlines():
        named = re.match(r'^"(.+?)": (.+)$', line.strip())
        if named:
            raise MeansendError(f"{named[1]}: not a whole Rerun recording ({named[2]}; run the "
                                "stage that wrote it again)")
    # verify passes over a file cut inside its header as holding nothing: find it alone
    for path in files:
        alone = _verify(rerun, [path])
        if alone.returncode != 0 or "1 file verified" not in alone.stdout + alone.stderr:
            raise MeansendError(f"{path}: not a whole Rerun recording (cut short; run the stage "
                                "that wrote it again)")
    last = (result.stdout + result.stderr).strip().splitlines()[-1:]
    raise MeansendError(f"rerun rrd verify: {' '.join(last) or 'failed'} ({len(files)} recordings)")


def check_recording_id(path: Path, head: bytes) -> None:
    """The recording id in the store header at the start of `path` (`head`, its first bytes)
    must be the one its place names: `<stage>/<action>/scene-<id>.rrd` holds
    `recording_id(action, id)`; else a MeansendError naming the file and what it holds."""
    name = re.fullmatch(r"scene-(\d+)\.rrd", path.name)
    if name is None:
        return
    expected = recording_id(path.parent.name, int(name[1]))
    # a protobuf string: its length in the byte before it (one byte, under 128)
    start = head.find(f"{APPLICATION_ID}/".encode())
    found = head[start:start + head[start - 1]].decode(errors="replace") if start > 0 else None
    if found != expected:
        holds = f"recording {found!r}" if found else "no meansend recording id"
        raise MeansendError(f"{path}: holds {holds}, not {expected!r} (copied from another "
                            "action's or scene's layer? run the stage that writes it again)")


def _verify(rerun: str, files: list[Path]) -> subprocess.CompletedProcess:
    return subprocess.run([rerun, "rrd", "verify", *map(str, files)], check=False,
                          capture_output=True, text=True)


def save_blueprint(path: str | Path) -> Path:
    """Write the viewer layout: the 3D world beside colour, segmentation and depth, then text."""
    import rerun.blueprint as rrb

    blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name="World (robot frame)", origin="world",
                              contents=["+ world/**", "- world/camera/colour",
                                        "- world/camera/colour_segmentation",
                                        "- world/camera/depth", "- world/camera/segmentation"]),
            rrb.Vertical(
                rrb.Spatial2DView(name="Kinect colour + segmentation", origin="world/camera",
                                  contents=["+ world/camera/colour",
                                            "+ world/camera/segmentation",
                                            "+ world/camera/colour_segmentation"]),
                rrb.Spatial2DView(name="Kinect depth", origin="world/camera",
                                  contents=["+ world/camera/depth"]),
                rrb.Horizontal(
                    rrb.TextDocumentView(name="Relation", origin="scene/relation"),
                    rrb.TextDocumentView(name="Outcome", origin="scene/outcome"),
                    rrb.DataframeView(name="Predicted success", origin="scene/prediction"),
                ),
                row_shares=[2, 2, 1],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        blueprint.save(APPLICATION_ID, str(path))
    except OSError as exc:
        raise MeansendError(f"{path}: cannot write the viewer layout ({exc.strerror or exc})") from None
    return path


def rerun_executable() -> str:
    """The `rerun` CLI of this environment's rerun-sdk (beside the interpreter), else on PATH."""
    beside = Path(sys.executable).parent / "rerun"
    exe = str(beside) if beside.is_file() else shutil.which("rerun")
    if exe is None:
        raise MeansendError("rerun: the viewer is not on PATH (it comes with rerun-sdk; "
                            "activate the project's virtual environment)")
    return exe


def open_viewer(action: str, *, scene: int | None = None, rerun_dir: str | None = None,
                params: str = "params.yaml", dry_run: bool = False, save: str | None = None) -> None:
    """Open (or, with `save`, merge into one .rrd) every layer of `action`'s sample scenes."""
    if save is not None and not save.strip():
        raise MeansendError("--save: give the .rrd file to write (an empty path)")
    if save is not None and Path(save).is_dir():
        raise MeansendError(f"{save}: a folder, not a file (--save names the .rrd to write)")
    if rerun_dir is None:
        from meansend.config import load_params

        cfg = load_params(params)
        cfg.action(action)
        rerun_dir = cfg.paths.rerun
    files = recording_files(rerun_dir, action, scene)
    rerun = rerun_executable()
    if not dry_run:
        check_recordings(files, rerun)
    # Beside the recordings, not in a temporary folder: the printed command must still run.
    blueprint = save_blueprint(Path(rerun_dir) / LAYOUT_FILE)
    if save is not None:
        command = [rerun, "rrd", "merge", *map(str, files), str(blueprint), "-o", save]
    else:
        command = [rerun, *map(str, files), str(blueprint)]
    if dry_run:
        print(shlex.join(command))
        return
    log.info("%s %d recording files of %s", "merging" if save else "opening", len(files), action)
    if save is None:
        _run(command, capture=False)
        return
    with atomic_path(save) as tmp:  # a merge that fails leaves an earlier file at `save` as it was
        _run([*command[:-1], str(tmp)], capture=True)


def _run(command: list[str], *, capture: bool) -> None:
    result = subprocess.run(command, check=False, capture_output=capture, text=True)
    if result.returncode != 0:
        detail = (result.stderr or "").strip().splitlines()[-1:] if capture else []
        raise MeansendError(f"rerun exited with status {result.returncode} {' '.join(detail)}".strip())
