"""Centring an object in a camera image: ``center(object, camera)``, paper eq. (14)-(17).

The object's estimated centre, expressed in the camera's optical frame (Z forward, X right,
Y down), is ``ᶜp_o = (X, Y, Z) = R_cᵀ(p_o − p_c)``; its normalised image coordinates are
``x = X/Z``, ``y = Y/Z`` (pixels: u = u₀ + f·x, v = v₀ + f·y). The task keeps it at the centre:

    e_G = (x, y)                          (2,) dimensionless, eq. (16), s* = 0
    J   = L · J_cam^local                 (2, nc), eq. (15) with M = I, eq. (17)-(18)

with the interaction matrix of an image point (Espiau et al. 1992; DESIGN §6), camera twist
(v, ω) in the camera frame:

    Lx = [−1/Z, 0, x/Z, x·y, −(1+x²), y]
    Ly = [0, −1/Z, y/Z, 1+y², −x·y, −x]

Exact for an object at rest in the world.

**Out of view.** x = X/Z is meaningless for an object beside or behind the camera (Z ≤ 0, as
when the robot has walked past it). The depth is clamped, Z_c = max(Z, ζ‖ᶜp_o‖) with ζ = 0.1
(the object more than 84° off the optical axis): the error then points towards the object and
saturates in size instead of flipping sign, so the head turns back to it; J is the exact
derivative of the clamped error, through the point's velocity in the camera frame
ṗ = −v + [p]×ω (it equals L·J_cam when the clamp is off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, check_name, register
from runtime.tasks.position import object_in_frame
from runtime.tasks.world import TaskWorld

__all__ = ["MIN_DEPTH", "OFF_AXIS_DEPTH", "Center", "point_interaction_matrix"]

MIN_DEPTH = 1e-3  # m; the depth is never clamped below this
OFF_AXIS_DEPTH = 0.1  # ζ: the depth is clamped to at least ζ‖p‖ (84° off the optical axis)


def point_interaction_matrix(x: float, y: float, Z: float) -> np.ndarray:
    """L (2, 6) of a normalised image point (x, y) at depth Z (m), twist (v, ω) in camera axes."""
    return np.array(
        [
            [-1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y],
            [0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x],
        ]
    )


@register
@dataclass(frozen=True)
class Center(Task):
    kind = "center"
    object: str
    camera: str

    def __post_init__(self) -> None:
        check_name("camera", self.camera, self.robot.profile.cameras)

    @property
    def dim(self) -> int:
        return 2

    def _point(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return object_in_frame(state, self.camera, world.object_position(self.object))  # (3,)

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        X, Y, Z = self._point(state, world).tolist()  # floats: numpy's arithmetic, less cost
        Zc = _clamped_depth(X, Y, Z)
        return np.array([X / Zc, Y / Zc])

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self.evaluate(state, world)[1]

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        p = self._point(state, world)
        X, Y, Z = p.tolist()  # Python floats: the same IEEE operations as on numpy's scalars
        Zc = _clamped_depth(X, Y, Z)
        x, y = X / Zc, Y / Zc
        J_cam = state.jacobian(self.camera, "local")  # (6, nc)
        if Zc == Z:  # in view: the point interaction matrix of eq. (14)-(17)
            return np.array([x, y]), point_interaction_matrix(x, y, Z).dot(J_cam)
        # clamped: s = (X, Y)/Zc(p), Zc = ζ‖p‖ (or the floor), ṗ = −v + [p]× ω
        dZ = OFF_AXIS_DEPTH * p / np.linalg.norm(p) if Zc > MIN_DEPTH else np.zeros(3)
        ds_dp = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]) / Zc - np.outer([x, y], dZ) / Zc
        point_velocity = np.hstack([-np.eye(3), _skew(p)])  # (3, 6)
        return np.array([x, y]), ds_dp.dot(point_velocity).dot(J_cam)


def _clamped_depth(X: float, Y: float, Z: float) -> float:
    """Z_c = max(Z, ζ‖p‖, MIN_DEPTH) (m)."""
    return max(Z, OFF_AXIS_DEPTH * math.sqrt(X * X + Y * Y + Z * Z), MIN_DEPTH)  # √ rounds once


def _skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
