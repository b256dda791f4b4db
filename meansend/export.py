"""A pipeline scene written as a novel one would arrive: its two segmented clouds as PLY, PCD
and .npy files, and its Kinect frame as an RGB-D capture (`meansend.capture`'s files).

`meansend predict` on these files reproduces the pipeline's probabilities for the scene.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.compute as pc

from meansend.artifacts import read_table, written_together
from meansend.capture import write_capture
from meansend.clouds import write_cloud
from meansend.config import Config, stamp_params
from meansend.errors import ArtifactError
from meansend.segmentation import POINTS_SCHEMA, trial_inputs
from meansend.sensor.frames import (
    ROLES,
    camera_from_metadata,
    codec_from_metadata,
    iter_frames,
    read_frames_metadata,
)

CLOUD_FORMATS = ("ply", "pcd", "npy")


def scene_points(path: str | Path, scene_id: int, *, action: str | None = None,
                 params: Mapping[str, Any] | None = None) -> dict[str, np.ndarray]:
    """role -> (N, 3) float32 points of one scene of points.parquet (made for `action` with
    `params`, segment's stamp, where given)."""
    table = read_table(path, POINTS_SCHEMA, action=action, params=params)
    table = table.filter(pc.equal(table.column("scene_id"), scene_id))
    roles = np.asarray(table.column("role").to_pylist(), dtype=object)
    xyz = np.stack([table.column(c).to_numpy() for c in "xyz"], axis=1).astype(np.float32)
    clouds = {role: xyz[roles == role] for role in ROLES}
    if not all(len(c) for c in clouds.values()):
        raise ArtifactError(f"{path}: scene {scene_id} has no points (not simulated, or "
                            "dropped by segment: see dropped.parquet)")
    return clouds


def export_scene(scene_id: int, out: str | Path, *, trials: str | Path, frames: str | Path,
                 points: str | Path, action: str | None = None,
                 cfg: Config | None = None) -> list[Path]:
    """Write scene `scene_id`'s clouds (`<role>.<format>`) and RGB-D capture under `out`; with
    `action`, every file read must have been made for it, and with `cfg` too, with its params
    (each file's stamp, `meansend.config.stamp_params`)."""
    from meansend.simulate import TRIALS_SCHEMA

    def stamp(stage: str) -> dict[str, Any] | None:
        if cfg is None:
            return None
        if action is None:
            raise ValueError("export_scene: checking the params needs the action")
        cfg.action(action)  # an action params.yaml does not have: one line naming it
        return stamp_params(cfg, stage, action)

    out = Path(out)
    # every input read and checked before the first write: a failure leaves `out` as it was
    clouds = scene_points(points, scene_id, action=action, params=stamp("segment"))
    trial = trial_inputs(read_table(trials, TRIALS_SCHEMA, action=action, params=stamp("simulate")),
                         str(trials)).get(scene_id)
    if trial is None:
        raise ArtifactError(f"{trials}: no scene {scene_id}")
    metadata = read_frames_metadata(str(frames), action=action, params=stamp("render"))
    camera = camera_from_metadata(metadata, str(frames))
    codec = codec_from_metadata(metadata, str(frames))
    image = next((frame.whole(camera.intrinsics)  # the whole image: black outside the windows
                  for frame in iter_frames(str(frames), camera.intrinsics, codec)
                  if frame.scene_id == scene_id), None)
    if image is None:
        raise ArtifactError(f"{frames}: no frame of scene {scene_id}")
    written = []
    # the ten files replace an earlier export's all at once, or none (at the end of the
    # caller's `written_together` block if in one)
    with written_together():
        for role, cloud in clouds.items():
            for suffix in CLOUD_FORMATS:
                write_cloud(out / f"{role}.{suffix}", cloud)
                written.append(out / f"{role}.{suffix}")
        colours = {role: trial[f"{role}_color"] for role in ROLES}
        written.extend(write_capture(out, image.depth, image.colour, camera, colours).values())
    return written
