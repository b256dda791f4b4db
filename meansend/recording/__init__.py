"""Rerun recordings: one per (action, sample scene), one file per stage, merged in the viewer.

Every stage that logs a layer of a sample scene opens the same recording id, so the viewer
merges the files that different stages wrote into one scene: the world over the action's
time, the camera images, the point clouds, the PCA boxes, the relation, outcome and
predicted probabilities. Layer-specific `log_*` functions live in this package's modules.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path

import rerun as rr

from meansend.artifacts import atomic_dir, atomic_path

APPLICATION_ID = "meansend"
# The role colours (RGB) of the point clouds, PCA boxes and segmentation labels, so they match.
ROLE_COLOURS: dict[str, tuple[int, int, int]] = {"other": (60, 120, 255), "toy": (255, 90, 40)}


def recording_id(action: str, scene_id: int) -> str:
    """The fixed recording id of one sample scene of one action."""
    return f"meansend/{action}/scene-{int(scene_id)}"


def recording_path(directory: str | Path, scene_id: int) -> Path:
    """Where a stage writes its layer of a sample scene: `<directory>/scene-<id>.rrd`."""
    return Path(directory) / f"scene-{int(scene_id)}.rrd"


def rerun_layer(directory: str | Path) -> AbstractContextManager[Path]:
    """A stage's Rerun folder, written whole: the block writes the scene files into a
    temporary folder beside it, which replaces the folder when the block ends, so that it holds
    exactly this run's samples. On an error or an interrupt the earlier run's layer is kept
    (the folders are no DVC outputs: DVC would not bring a lost one back)."""
    return atomic_dir(directory)


@contextmanager
def open_recording(action: str, scene_id: int, path: str | Path) -> Iterator[rr.RecordingStream]:
    """A recording stream for one scene's layer, saved to `path` (atomically) when the block ends."""
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(action, scene_id),
                             send_properties=False)
    with atomic_path(path) as tmp:
        rec.save(tmp)
        try:
            yield rec
        finally:
            rec.flush()
            rec.disconnect()
