"""The simulated Kinect v1: geometry (`camera`), noise model (`noise`), rendering (`kinect`)."""

from meansend.sensor.camera import (
    Camera,
    CameraPose,
    Intrinsics,
    backproject,
    camera_from_config,
    metric_depth,
    project,
)
from meansend.sensor.kinect import KinectFrame, TrueView, read_out, render_view

__all__ = ["Camera", "CameraPose", "Intrinsics", "KinectFrame", "TrueView", "backproject",
           "camera_from_config", "metric_depth", "project", "read_out", "render_view"]
