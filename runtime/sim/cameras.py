"""Camera frames: the profile's optical frames, MuJoCo's camera frames, and the external view.

The profile gives each camera's *optical* frame (Z forward, X right, Y down: image axes) in its
parent link, as xyz and URDF roll-pitch-yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll). A MuJoCo camera looks
along its −Z with +Y up, so its frame is the optical frame turned by π about X:

    R_mujoco = R_optical · Rx(π),   Rx(π) = diag(1, −1, −1).

Rendered with vertical field of view ``fovy``, a point (X, Y, Z) of the optical frame lands at
pixel (w/2 + f·X/Z, h/2 + f·Y/Z), f = (h/2)/tan(fovy/2), (0, 0) the top-left corner of the image
(the renderer flips OpenGL's bottom-up rows): the pinhole model of :mod:`runtime.perception`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import mujoco
import numpy as np
import pinocchio as pin

from runtime.robots.profile import CameraSpec

__all__ = [
    "OPTICAL_TO_MUJOCO",
    "ExternalView",
    "Side",
    "add_external_camera",
    "add_robot_camera",
    "optical_frame",
    "optical_pose",
]

OPTICAL_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])  # Rx(π): optical axes -> MuJoCo camera axes

Side = Literal["left", "right"]


@dataclass(frozen=True)
class ExternalView:
    """The video camera: it follows the robot's centre of mass at a fixed ``offset`` (m, world).

    It looks from ``offset`` towards the CoM raised by ``look_up`` (m); ``resolution`` is
    (width, height) in pixels, ``fovy_deg`` the vertical field of view. The world's axes are
    the robot's at the start (x forward, y to its left): the default looks at its left side,
    from ahead; :meth:`beside` turns it to either side.
    """

    offset: tuple[float, float, float] = (1.2, 3.4, 0.35)
    look_up: float = 0.0
    resolution: tuple[int, int] = (640, 480)
    fovy_deg: float = 45.0

    @property
    def side(self) -> Side:
        """The side of the robot (at its start) that the camera looks at."""
        return "left" if self.offset[1] >= 0.0 else "right"

    def beside(self, side: Side) -> ExternalView:
        """The same view from the robot's ``side``: the offset mirrored across its sagittal
        plane (y → −y) when it is on the other side."""
        x, y, z = self.offset
        return replace(self, offset=(x, abs(y) if side == "left" else -abs(y), z))


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).reshape(9))
    return q


def add_robot_camera(spec: mujoco.MjSpec, camera: CameraSpec) -> None:
    """A MuJoCo camera named ``camera.name`` on its parent link at the profile's optical pose."""
    R_optical = pin.rpy.rpyToMatrix(*camera.rpy)
    cam = spec.body(camera.parent).add_camera()
    cam.name = camera.name
    cam.pos = list(camera.xyz)
    cam.quat = list(_quat(R_optical @ OPTICAL_TO_MUJOCO))
    cam.fovy = camera.fovy_deg
    cam.resolution = [camera.width, camera.height]


def add_external_camera(
    spec: mujoco.MjSpec, base_body: str, com_in_base: np.ndarray, view: ExternalView
) -> None:
    """Camera ``external`` in ``base_body`` tracking its subtree CoM with a fixed world orientation.

    MuJoCo keeps the world offset between the camera and the CoM that they have at the model's
    reference pose (qpos0, base at the origin and upright), where the CoM is ``com_in_base`` (3,).
    """
    offset = np.asarray(view.offset, dtype=float)
    z = offset - np.array([0.0, 0.0, view.look_up])
    z /= np.linalg.norm(z)  # MuJoCo camera Z points from the target to the camera
    x = np.cross(-z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    cam = spec.body(base_body).add_camera()
    cam.name = "external"
    cam.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    cam.pos = list(np.asarray(com_in_base, dtype=float) + offset)
    cam.quat = list(_quat(np.column_stack([x, y, z])))
    cam.fovy = view.fovy_deg
    cam.resolution = list(view.resolution)


def optical_pose(data: mujoco.MjData, camera_id: int) -> pin.SE3:
    """World pose of a camera's optical frame (Z forward, X right, Y down) from MuJoCo data."""
    R, p = optical_frame(data, camera_id)
    return pin.SE3(R, p)


def optical_frame(data: mujoco.MjData, camera_id: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`optical_pose` as new arrays: rotation (3, 3) (optical axes in the world) and
    position (3,) m. The rotation is column-major, as ``pin.SE3.rotation`` gives it: a product
    with it then rounds the same way as with the pose's."""
    R = data.cam_xmat[camera_id].reshape(3, 3) @ OPTICAL_TO_MUJOCO
    return np.asfortranarray(R), data.cam_xpos[camera_id].copy()
