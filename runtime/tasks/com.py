"""Centre of mass: ``com(target)``.

    e = c − c*                            (2,) horizontal (x, y) or (3,), m, world
    J = J_com (rows x, y[, z])            (2 or 3, nc), support foot fixed

``target`` (m, world) is a horizontal point (2,) or a point (3,). Without a target the reference
is the middle of the two soles' origins (x, y), re-evaluated every tick from the current
configuration and held fixed in J (a configuration-dependent s*, see :meth:`Task.frozen`).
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
    _target: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = None
        if self.target is not None:
            t = np.array(self.target, dtype=float).reshape(-1)
            if t.shape not in ((2,), (3,)) or not np.all(np.isfinite(t)):
                raise TaskError(
                    f"com target: expected 2 or 3 finite numbers (m), got {self.target!r}"
                )
            t.setflags(write=False)
        object.__setattr__(self, "_target", t)

    @property
    def dim(self) -> int:
        return 2 if self._target is None else int(self._target.size)

    def _reference(self, state: KinematicState) -> np.ndarray:
        if self._target is not None:
            return self._target
        soles = [state.position(f.frame)[:2] for f in self.robot.profile.feet.values()]
        return np.mean(soles, axis=0)

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.com[: self.dim] - self._reference(state)

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.com_jacobian[: self.dim]

    def frozen(self, state: KinematicState, world: TaskWorld) -> Task:
        if self._target is not None:
            return self
        return Com(self.robot, tuple(self._reference(state)))
