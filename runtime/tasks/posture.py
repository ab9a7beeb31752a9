"""Posture of a joint group: ``posture(group, target)``.

    e = q_g − q_g*            (k,) rad, k joints of the group
    J = S_g                   (k, nc), the selection of the group's columns

``target`` is one angle for every joint of the group or one per joint (rad). The paper's
``e_chest`` (§III-E.1) is ``posture(torso, 0)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from runtime.robots.state import KinematicState, group_columns
from runtime.tasks.base import Task, as_vector, check_name, register
from runtime.tasks.world import TaskWorld

__all__ = ["Posture"]


@register
@dataclass(frozen=True)
class Posture(Task):
    kind = "posture"
    group: str
    target: Any = 0.0  # rad, scalar or (k,)
    _cols: np.ndarray = field(init=False, repr=False, compare=False)
    _target: np.ndarray = field(init=False, repr=False, compare=False)
    _J: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_name("joint group", self.group, self.robot.profile.joint_groups)
        cols = group_columns(self.robot, self.group)
        J = np.zeros((cols.size, self.robot.group_v("controlled").size))  # (k, nc)
        J[np.arange(cols.size), cols] = 1.0
        J.setflags(write=False)
        object.__setattr__(self, "_cols", cols)
        object.__setattr__(
            self, "_target", as_vector(f"posture({self.group}) target", self.target, cols.size)
        )
        object.__setattr__(self, "_J", J)

    @property
    def dim(self) -> int:
        return int(self._cols.size)

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.group_positions(self.group) - self._target

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self._J
