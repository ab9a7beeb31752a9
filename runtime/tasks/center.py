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

Exact for an object at rest in the world. Needs Z > 0 (the object in front of the camera).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, TaskError, check_name, register
from runtime.tasks.position import object_in_frame
from runtime.tasks.world import TaskWorld

__all__ = ["MIN_DEPTH", "Center", "point_interaction_matrix"]

MIN_DEPTH = 1e-3  # m; closer than this the projection is meaningless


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

    def _point(self, state: KinematicState, world: TaskWorld) -> tuple[float, float, float]:
        X, Y, Z = object_in_frame(state, self.camera, world.object_position(self.object))
        if Z < MIN_DEPTH:
            raise TaskError(
                f"center({self.object}, camera: {self.camera}): the object is {Z:.3f} m along the "
                f"optical axis; it must be in front of the camera (Z ≥ {MIN_DEPTH} m)"
            )
        return X / Z, Y / Z, Z

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        x, y, _ = self._point(state, world)
        return np.array([x, y])

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self.evaluate(state, world)[1]

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        x, y, Z = self._point(state, world)
        L = point_interaction_matrix(x, y, Z)  # (2, 6)
        return np.array([x, y]), L @ state.jacobian(self.camera, "local")
