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
from meansend.sensor.kinect import (
    KinectFrame,
    RawView,
    TrueView,
    capture,
    composite,
    read_out,
    render_view,
    true_view,
)

__all__ = ["Camera", "CameraPose", "Intrinsics", "KinectFrame", "RawView", "TrueView", "backproject",
           "camera_from_config", "capture", "composite", "metric_depth", "project", "read_out",
           "render_view", "true_view"]
