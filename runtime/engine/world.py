"""The world as tasks and rules see it during one tick (:class:`TaskWorld` and :class:`RuleState`).

The engine refreshes one :class:`EngineWorld` at the start of every tick with that tick's
kinematic state and perception estimates; tasks and rule conditions read from it, the walk
tasks' leg references and ``finished`` from the run's gait (:class:`runtime.engine.gait.Gait`).
Task errors that rules ask for (``norm(task)``) are computed on demand and cached for the tick,
so a task outside the stack costs nothing unless a rule reads it; so are distances.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol

import numpy as np

from runtime.engine.timers import Timers
from runtime.engine.why import explain
from runtime.limits.joint_limits import (
    JointLimits,
    LimitPrediction,
    LimitWatch,
    approaching_limit,
)
from runtime.perception.estimate import ObjectEstimate
from runtime.robots.model import RobotModel
from runtime.robots.state import KinematicState, group_columns
from runtime.tasks.base import Task
from runtime.tasks.world import UnknownWorldName
from runtime.walking.reference import LegReference

if TYPE_CHECKING:
    from runtime.engine.gait import Gait

__all__ = ["EngineWorld", "Grasps"]


class Grasps(Protocol):
    """Who answers ``holding`` for a pair the tick's grasps lack: it raises, naming the valid
    grippers and objects (the grasp detector, :class:`runtime.estimation.GraspDetector`)."""

    def holding(self, gripper: str, obj: str) -> bool: ...


class EngineWorld:
    """Read-only view of the running mission for one tick; :meth:`refresh` moves it on."""

    def __init__(
        self,
        robot: RobotModel,
        grasps: Grasps | None,
        tasks: Mapping[str, Task],
        gait: Gait | None,
        limits: JointLimits,
        held: Mapping[tuple[str, str], bool] | None = None,
        timers: Timers | None = None,
    ) -> None:
        self.robot = robot
        self.grasps = grasps
        self.tasks = tasks
        self.gait = gait
        self.limits = limits
        # (gripper, object) -> holding now, kept current by the engine before the rules read it
        # (it reads every pair of its grippers and objects each tick: the rules need not again)
        self.held: Mapping[tuple[str, str], bool] = {} if held is None else held
        self.timers = Timers() if timers is None else timers  # the phase clock, action times
        self.time = 0.0
        self.state: KinematicState | None = None
        self.estimates: dict[str, ObjectEstimate] = {}
        self.stack: tuple[str, ...] = ()
        self.q_controlled = np.zeros(0)  # (nc,) rad, the joint configuration the stack sees
        self.qdot = np.zeros(0)  # (nc,) rad/s, the last joint velocity sent
        self._errors: dict[str, np.ndarray] = {}
        self._distances: dict[tuple[str, str], float] = {}
        self._columns: dict[str, np.ndarray] = {}  # group -> its columns (k,), for the limits
        # group (or (group, margin)) -> its q, q̇ of this tick
        self._watches: dict[str | tuple[str, float], LimitWatch] = {}
        self._margins: dict[float, JointLimits] = {}  # margin -> the limits at that margin

    def refresh(
        self,
        t: float,
        state: KinematicState,
        estimates: dict[str, ObjectEstimate],
        stack: tuple[str, ...],
        q_controlled: np.ndarray,
        qdot: np.ndarray,
    ) -> None:
        self.time = t
        self.state = state
        self.estimates = estimates
        self.stack = stack
        self.q_controlled = q_controlled
        self.qdot = qdot
        self._errors = {}
        self._distances = {}
        self._watches = {}

    @property
    def known_errors(self) -> Mapping[str, np.ndarray]:
        """Task errors already computed this tick (by rules): the controller reuses them."""
        return self._errors

    def remember_errors(self, errors: Mapping[str, np.ndarray]) -> None:
        """Errors the controller computed this tick (so rules need not recompute them)."""
        self._errors.update(errors)

    # -- TaskWorld -------------------------------------------------------------------------------
    def object_position(self, name: str) -> np.ndarray:
        try:
            return self.estimates[name].position
        except KeyError:
            known = ", ".join(self.estimates) or "none"
            raise UnknownWorldName(f"no estimate of object {name!r}; objects: {known}") from None

    def leg_reference(self, plan: str) -> LegReference:
        if self.gait is None:
            raise UnknownWorldName(f"no leg reference for plan {plan!r}: no gait in this world")
        return self.gait.leg_reference(plan, self.time)

    # -- RuleState -------------------------------------------------------------------------------
    def _point(self, name: str) -> np.ndarray:
        """An object's estimated position, or a frame's origin (3,), m: only read, not kept."""
        est = self.estimates.get(name)
        if est is not None:
            return est.position
        assert self.state is not None
        return self.state.placement(name).translation  # a view of the pose: read at once

    def distance(self, a: str, b: str) -> float:
        """‖a − b‖ (m), kept for the tick (two rules often watch the same pair)."""
        d = self._distances.get((a, b))
        if d is None:
            d = self._distances[a, b] = _distance(self._point(a), self._point(b))
        return d

    def error(self, task: str) -> np.ndarray:
        """The current error of a declared task, whether or not it is in the stack."""
        e = self._errors.get(task)
        if e is None:
            assert self.state is not None
            e = self.tasks[task].error(self.state, self)
            self._errors[task] = e
        return e

    def error_norm(self, task: str) -> float:
        """‖e‖ of :meth:`error`: √(e·e), what ``np.linalg.norm`` computes for a vector (the
        same bits), without its argument checks (a few µs per call)."""
        e = self._errors.get(task)
        if e is None:
            e = self.error(task)
        return math.sqrt(e.dot(e))

    def approaching_limit(self, group: str, within: float, margin: float | None = None) -> bool:
        """Whether q + q̇·T of a joint of ``group`` passes its threshold (the limits'
        ``approaching`` on the group's columns, looked up once per group); the group's q and
        q̇ are gathered once per tick (rules watch the same group at several horizons T).
        ``margin`` puts the thresholds at that fraction of each joint's range from its limits
        instead of the controller's ρ (a push-back that waits until the joint has room)."""
        key = group if margin is None else (group, margin)
        watch = self._watches.get(key)
        if watch is None:
            columns = self.group_columns(group)
            limits = self.limits if margin is None else self._margin_limits(margin)
            watch = self._watches[key] = limits.watch(self.q_controlled, self.qdot, columns)
        return watch.approaching(within)

    def group_columns(self, group: str) -> np.ndarray:
        """The controlled columns (k,) of a joint group, looked up once per group."""
        columns = self._columns.get(group)
        if columns is None:
            columns = self._columns[group] = group_columns(self.robot, group)
        return columns

    def explain(self, name: str, args: tuple[str | float, ...], value: object) -> str | None:
        """What made signal ``name(*args)`` take ``value`` this tick, in words (for the *why*
        of a rule that fires: :mod:`runtime.engine.why`)."""
        return explain(self, name, args, value)

    def _margin_limits(self, margin: float) -> JointLimits:
        """The joint limits with thresholds at ``margin`` (made once per margin)."""
        limits = self._margins.get(margin)
        if limits is None:
            limits = self._margins[margin] = self.limits.with_margin(margin)
        return limits

    def limit_prediction(self, group: str, within: float) -> LimitPrediction:
        return approaching_limit(
            self.robot, self.limits, self.q_controlled, self.qdot, group, within
        )

    def holding(self, gripper: str, obj: str) -> bool:
        """This tick's grasp from :attr:`held` (the robot's own grasp detection); a pair it
        lacks is asked of :attr:`grasps` (which names the valid grippers and objects)."""
        now = self.held.get((gripper, obj))
        if now is None:
            if self.grasps is None:
                raise UnknownWorldName(f"no grasp of {gripper!r} on {obj!r} in this world")
            return self.grasps.holding(gripper, obj)
        return now

    def visible(self, obj: str, camera: str) -> bool:
        return self.estimates[obj].detected(camera)

    def finished(self, plan: str) -> bool:
        if self.gait is None:
            raise UnknownWorldName(f"no plan {plan!r}: no gait in this world")
        return self.gait.finished(plan, self.time)

    def active(self, task: str) -> bool:
        return task in self.stack

    def time_in(self, phase: str) -> float:
        return self.timers.time_in(phase, self.time)

    def since(self, verb: str, name: str) -> float:
        return self.timers.since(verb, name, self.time)


def _distance(p: np.ndarray, q: np.ndarray) -> float:
    """‖p − q‖ (m) of two points (3,): √(dx² + dy² + dz²) in Python floats, summed left to
    right, without two array ops. It agrees with numpy's norm to a bit or two (numpy's dot may
    fuse multiply-adds where the CPU has them; tests compare the two)."""
    px, py, pz = p.tolist()
    qx, qy, qz = q.tolist()
    dx, dy, dz = px - qx, py - qy, pz - qz
    return math.sqrt(dx * dx + dy * dy + dz * dz)
