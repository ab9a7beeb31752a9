"""Orientation of a frame: ``orientation(frame, target)``.

``target`` is a world orientation given as roll-pitch-yaw (3,) rad (about the fixed world x, y,
z axes, URDF convention): R* = Rz(yaw) Ry(pitch) Rx(roll).

    e = log₃(R*ᵀ R)                       (3,) rad, rotation vector of the error, frame axes
    J = Jlog₃(R*ᵀ R) · J_ω^local           (3, nc)

since d/dt (R*ᵀR) = (R*ᵀR)[ω]× with ω the frame's angular velocity in its own axes, and Jlog₃ is
the right Jacobian of log₃ (Pinocchio's convention). Exact everywhere except at a half-turn
error (|e| = π), where log₃ itself is not differentiable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, as_vector, check_frame, register
from runtime.tasks.world import TaskWorld

__all__ = ["Orientation"]


@register
@dataclass(frozen=True)
class Orientation(Task):
    kind = "orientation"
    frame: str
    target: Any = (0.0, 0.0, 0.0)  # rpy, rad, world
    _frame: str = field(init=False, repr=False, compare=False)
    _rotation_target: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        grippers = self.robot.profile.grippers
        frame = grippers[self.frame].frame if self.frame in grippers else self.frame
        check_frame(self.robot, frame)
        rpy = as_vector(f"orientation({self.frame}) target rpy", self.target, 3)
        R = pin.rpy.rpyToMatrix(*rpy)
        R.setflags(write=False)
        object.__setattr__(self, "_frame", frame)
        object.__setattr__(self, "_rotation_target", R)

    @property
    def dim(self) -> int:
        return 3

    def _rotation_error(self, state: KinematicState) -> np.ndarray:
        return self._rotation_target.T @ state.placement(self._frame).rotation

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return np.asarray(pin.log3(self._rotation_error(state)))

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self.evaluate(state, world)[1]

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        Re = self._rotation_error(state)
        e = np.asarray(pin.log3(Re))
        return e, pin.Jlog3(Re) @ state.jacobian(self._frame, "local")[3:]
