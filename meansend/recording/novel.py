"""The recording of `meansend predict`: a novel scene's clouds and every action's P(success).

Entity paths follow the pipeline's: `world/points/{other,toy}` (robot frame, metres), the
capture's `world/camera` images when there was one, and `scene/prediction/<action>` (a
static Scalars and a TextDocument naming the state space).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import rerun as rr

from meansend.artifacts import atomic_path
from meansend.capture import CaptureClouds
from meansend.recording import APPLICATION_ID
from meansend.recording.camera import log_camera, log_colour_segmentation, log_points


def log_novel_scene(path: str | Path, clouds: Mapping[str, np.ndarray],
                    predictions: Mapping[str, object], capture: CaptureClouds | None = None) -> None:
    """Save a recording of the clouds (role -> (N, 3) metres) and the predictions (action ->
    `meansend.predict.Prediction`) to `path`, atomically."""
    path = Path(path)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"meansend/predict/{path.stem}",
                             send_properties=False)
    with atomic_path(path) as tmp:
        rec.save(tmp)
        try:
            rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            if capture is not None:
                log_camera(rec, capture.camera)
                # no ground-truth mask for a capture: just the images, as log_images has them
                rec.log("world/camera/colour", rr.Image(capture.colour, color_model="RGB"),
                        static=True)
                rec.log("world/camera/depth", rr.DepthImage(np.nan_to_num(capture.depth, nan=0.0),
                                                            meter=1.0), static=True)
                log_colour_segmentation(rec, capture.labels)
            for role, points in clouds.items():
                log_points(rec, role, np.asarray(points, dtype=np.float32))
            for action, p in predictions.items():
                entity = f"scene/prediction/{action}"
                rec.log(entity, rr.Scalars([p.probability]), static=True)
                rec.log(entity, rr.TextDocument(
                    f"**P(success) = {p.probability:.3f}** ({action}, {p.space} state space"
                    f"{', the default' if p.default else ''})", media_type="text/markdown"),
                    static=True)
        finally:
            rec.flush()
            rec.disconnect()
