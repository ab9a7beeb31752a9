"""Position of a frame: ``position(frame, target)``; with a gripper and an object, e_3D (eq. (23)).

``target`` is an object name (its *estimated* position, ``world.object_position``) or a fixed
world point (3,) m.

*World form* (any frame; or a point target):

    e = p_f − p*                         (3,) m, world axes
    J = J_v^world                         (3, nc), linear rows of the world-aligned Jacobian

*Gripper form* (the frame is a profile gripper and the target an object), paper eq. (23): the
error is expressed in the gripper frame, ``e_3D = ʳʰp_rh − ʳʰp_o = −ʳʰp_o`` with
``ʳʰp_o = Rᵀ(p_o − p)``. For an object fixed in the world, ``d(ʳʰp_o)/dt = −v − ω × ʳʰp_o``
with (v, ω) the gripper twist in its own frame (eq. (21)), hence

    J = [I₃  [e]×] · J^local               (3, nc)

The paper's interaction matrix L_3D = [I₃ 0₃] is this matrix at the goal e = 0 (the rotation
term vanishes there); we keep the exact one so that J is the true derivative of e everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, TaskError, as_vector, check_frame, register
from runtime.tasks.world import TaskWorld

__all__ = ["Position", "object_in_frame"]


def object_in_frame(state: KinematicState, frame: str, p_world: np.ndarray) -> np.ndarray:
    """ᶠp_o (3,): a world point expressed in a frame, ``Rᵀ(p_o − p_f)``, m (written
    (p_o − p_f)ᵀR: one product on the arrays as they are; ``p_world`` may be any sequence)."""
    R, p = state.pose(frame)
    return (p_world - p).dot(R)


@register
@dataclass(frozen=True)
class Position(Task):
    kind = "position"
    frame: str
    target: Any  # object name (str) or world point (3,) m
    _frame: str = field(init=False, repr=False, compare=False)
    _point: np.ndarray | None = field(init=False, repr=False, compare=False)
    _in_gripper: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        grippers = self.robot.profile.grippers
        frame = grippers[self.frame].frame if self.frame in grippers else self.frame
        check_frame(self.robot, frame)
        point = None
        if not isinstance(self.target, str):
            point = as_vector(f"position({self.frame}) target point", self.target, 3)
        object.__setattr__(self, "_frame", frame)
        object.__setattr__(self, "_point", point)
        object.__setattr__(self, "_in_gripper", point is None and self.frame in grippers)

    @property
    def dim(self) -> int:
        return 3

    @property
    def in_gripper_frame(self) -> bool:
        """True for the paper's e_3D: a gripper reaching an object, error in the gripper frame."""
        return self._in_gripper

    def _target(self, world: TaskWorld) -> np.ndarray:
        if self._point is not None:
            return self._point
        p = world.object_position(self.target)
        if type(p) is not np.ndarray or p.dtype != np.float64 or p.shape != (3,):
            p = np.asarray(p, dtype=float)  # checked: not the estimate's float (3,) as it comes
            if p.shape != (3,):
                raise TaskError(
                    f"position({self.frame}, {self.target}): estimate has shape {p.shape}"
                )
        return p

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        p_o = self._target(world)
        if self._in_gripper:  # −ʳʰp_o = (p − p_o)ᵀR: object_in_frame negated, exactly
            R, p = state.pose(self._frame)
            return (p - p_o).dot(R)
        return state.pose(self._frame)[1] - p_o

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self.evaluate(state, world)[1]

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        e = self.error(state, world)
        return e, self.jacobian_at(state, world, e)

    def jacobian_at(self, state: KinematicState, world: TaskWorld, error: np.ndarray) -> np.ndarray:
        """J (3, nc) from e: in the gripper frame J = J_v + [e]ₓ J_ω (local), else J_v (world)."""
        if self._in_gripper:
            J6 = state.jacobian(self._frame, "local")  # (6, nc)
            return J6[:3] + pin.skew(error).dot(J6[3:])
        return state.jacobian(self._frame, "world")[:3]
