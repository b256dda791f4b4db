"""Rerun layer of `featurize`: each object's PCA box, `world/pca/{other,toy}` (static).

A box is the oriented bounding box of the object's points in its principal frame
(`meansend.features.PcaState`): centre, half the extents, and the frame's rotation.
"""

from __future__ import annotations

import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from meansend.features import PcaState
from meansend.recording import ROLE_COLOURS


def log_pca_box(rec: rr.RecordingStream, role: str, state: PcaState) -> None:
    """The PCA box of one object (`role` other or toy) at `world/pca/<role>`, robot frame."""
    quaternion = Rotation.from_matrix(state.rotation).as_quat()  # x, y, z, w
    # a flat or single-point cloud has zero extents: keep its box visible (0.1 mm)
    rec.log(f"world/pca/{role}",
            rr.Boxes3D(centers=[state.centre], half_sizes=[np.maximum(state.extents / 2, 1e-4)],
                       quaternions=[quaternion], colors=[ROLE_COLOURS[role]],
                       labels=[f"{role} PCA"], fill_mode="majorwireframe"),
            static=True)
