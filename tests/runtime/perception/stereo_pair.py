"""A static stereo pair without rendering (the profile's cameras on a head), for fast tests."""

import numpy as np
from scipy.spatial.transform import Rotation

from runtime.perception.pinhole import CameraView
from runtime.robots.profile import load_profile

SPECS = load_profile("talos").cameras
R_HEAD_OPTICAL = Rotation.from_euler("xyz", SPECS["left"].rpy).as_matrix()


def stereo_pair(head_rotation=None, head_position=(0.0, 0.0, 1.35)) -> dict[str, CameraView]:
    R = np.eye(3) if head_rotation is None else head_rotation
    return {
        name: CameraView(
            name, SPECS[name], R @ R_HEAD_OPTICAL, np.asarray(head_position) + R @ SPECS[name].xyz
        )
        for name in ("left", "right")
    }
