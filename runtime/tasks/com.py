"""Centre of mass: ``com(target)``.

    e = c − c*                            (2,) horizontal (x, y) or (3,), m, world
    J = J_com (rows x, y[, z])            (2 or 3, nc), support foot fixed

``target`` (m, world) is a horizontal point (2,) or a point (3,). Without a target the reference
is the horizontal CoM (x, y) at the start, i.e. at the robot's reference posture (half-sitting,
where every mission starts), so a standing robot keeps its balance point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, TaskError, register
from runtime.tasks.world import TaskWorld

__all__ = ["Com"]


@register
@dataclass(frozen=True)
class Com(Task):
    kind = "com"
    target: Any = None  # None, (2,) or (3,) m, world
    _target: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.target is None:
            state = KinematicState(self.robot, self.robot.q_reference, "right")
            t = np.array(state.com[:2])
        else:
            t = np.array(self.target, dtype=float).reshape(-1)
            if t.shape not in ((2,), (3,)) or not np.all(np.isfinite(t)):
                raise TaskError(
                    f"com target: expected 2 or 3 finite numbers (m), got {self.target!r}"
                )
        t.setflags(write=False)
        object.__setattr__(self, "_target", t)

    @property
    def dim(self) -> int:
        return int(self._target.size)

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.com[: self.dim] - self._target

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.com_jacobian[: self.dim]
