"""Rerun layer of `render` and `segment`: the Kinect, its images and the segmented clouds.

Entity paths (CONTRACTS.md): `world/camera` (Transform3D at the Kinect pose in the robot
frame, Pinhole with its intrinsics, optical RDF axes), `world/camera/colour`,
`world/camera/depth`, `world/camera/segmentation` (the renderer's ground truth),
`world/camera/colour_segmentation` (what `segment` found) and `world/points/{other,toy}`.
Everything is static: the Kinect sees each scene's initial state once, before the action.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from meansend.recording import ROLE_COLOURS
from meansend.sensor.camera import Camera
from meansend.sensor.frames import LABELS


def log_camera(rec: rr.RecordingStream, camera: Camera) -> None:
    """The Kinect at `world/camera`: its pose in the robot frame and its pinhole model."""
    k = camera.intrinsics
    rec.log("world/camera", rr.Transform3D(translation=camera.pose.position,
                                           mat3x3=camera.pose.rotation), static=True)
    rec.log("world/camera", rr.Pinhole(image_from_camera=k.matrix, resolution=[k.width, k.height],
                                       camera_xyz=rr.ViewCoordinates.RDF), static=True)
    rec.log("world/camera", rr.AnnotationContext(
        [(label, role, ROLE_COLOURS[role]) for role, label in LABELS.items()]), static=True)


def log_images(rec: rr.RecordingStream, colour: np.ndarray, depth: np.ndarray,
               mask: np.ndarray) -> None:
    """colour (H, W, 3) uint8 RGB, depth (H, W) float32 metres (NaN: none), mask (H, W) uint8
    ground-truth labels, under `world/camera`."""
    rec.log("world/camera/colour", rr.Image(colour, color_model="RGB"), static=True)
    # Rerun's depth images read 0 as "no reading"; NaN would be drawn as a value.
    rec.log("world/camera/depth", rr.DepthImage(np.nan_to_num(depth, nan=0.0), meter=1.0),
            static=True)
    rec.log("world/camera/segmentation", rr.SegmentationImage(mask), static=True)


def log_colour_segmentation(rec: rr.RecordingStream, labels: np.ndarray) -> None:
    """The colour segmentation (H, W) uint8 labels (0 none, 1 other, 2 toy) of `segment`."""
    rec.log("world/camera/colour_segmentation", rr.SegmentationImage(labels), static=True)


def log_points(rec: rr.RecordingStream, role: str, points: np.ndarray) -> None:
    """One object's cloud (N, 3) float32 metres, robot frame, at `world/points/<role>`."""
    rec.log(f"world/points/{role}", rr.Points3D(points, colors=ROLE_COLOURS[role], radii=0.003),
            static=True)
