"""Walking as a task: ``walk(plan)``, paper eq. (5)-(6).

    e   = q_leg − q_leg*(t)                (12,) rad, legs group order (left 6, right 6)
    J   = [I₁₂ 0]                          (12, nc), eq. (6)
    ė*  = q̇_leg*(t) − λ e                  feed-forward of the pattern, plus feedback

The reference ``LegReference`` (q_leg*, q̇_leg*) is read from the world each tick
(``world.leg_reference(plan)``); the feed-forward is what makes the legs track the pattern
exactly (with λ alone the legs would lag it by q̇*/λ). It takes all 12 leg DoF, so every other
task is solved with the upper body while compensating the legs' motion (eq. (7)-(12)).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from runtime.robots.state import KinematicState, group_columns, group_q_selector
from runtime.tasks.base import Task, TaskError, negated_gain, register
from runtime.tasks.world import TaskWorld

__all__ = ["LEGS_GROUP", "Walk"]

LEGS_GROUP = "legs"


@register
@dataclass(frozen=True)
class Walk(Task):
    kind = "walk"
    plan: str
    _J: np.ndarray = field(init=False, repr=False, compare=False)
    _q: slice | np.ndarray = field(init=False, repr=False, compare=False)  # q_leg's place in q
    # the last leg reference checked and its arrays: error and reference read the same one
    _checked: list[object] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        cols = group_columns(self.robot, LEGS_GROUP)
        J = np.zeros((cols.size, self.robot.group_v("controlled").size))  # (12, nc)
        J[np.arange(cols.size), cols] = 1.0
        J.setflags(write=False)
        object.__setattr__(self, "_J", J)
        object.__setattr__(self, "_q", group_q_selector(self.robot, LEGS_GROUP))
        object.__setattr__(self, "_checked", [None, None, None])

    @property
    def dim(self) -> int:
        return int(self._J.shape[0])

    def _leg_reference(self, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        ref = world.leg_reference(self.plan)
        checked = self._checked
        if checked[0] is ref:  # the same object (kept alive here): its arrays, checked
            return checked[1], checked[2]  # type: ignore[return-value]
        q, qd = np.asarray(ref.q, dtype=float), np.asarray(ref.qdot, dtype=float)
        shape = self._J.shape[:1]  # (dim,), without the property twice per call
        if q.shape != shape or qd.shape != shape:
            raise TaskError(
                f"walk({self.plan}): leg reference has shapes q {q.shape}, qdot {qd.shape}; "
                f"expected ({self.dim},) each, in the {LEGS_GROUP!r} group order"
            )
        checked[:] = (ref, q, qd)
        return q, qd

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return state.q[self._q] - self._leg_reference(world)[0]  # q_leg: group_positions(legs)

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self._J

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        return self.error(state, world), self._J

    def jacobian_at(self, state: KinematicState, world: TaskWorld, error: np.ndarray) -> np.ndarray:
        return self._J

    def reference(
        self, state: KinematicState, world: TaskWorld, gain: float, error: np.ndarray
    ) -> np.ndarray:
        _, qdot_ref = self._leg_reference(world)
        return qdot_ref + error * negated_gain(gain)  # q̇* − λe: x + (−y) is x − y in IEEE
