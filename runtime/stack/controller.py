"""One control tick of the stack of tasks: tasks → levels → q̇ (paper eq. (1), (3), (4)).

    q̇ = q̇ₙ + e^{−μ(t−τ)} δ − κ Pₙ g(q)                                              (4)

q̇ₙ solves the stack's levels (Jᵢ, ė*ᵢ) with ``nullspace_solve`` (eq. (1), damped) or
``hqp_solve`` (strict levels plus joint velocity and position bounds at the control rate); the
middle term is the continuity term of :mod:`runtime.stack.continuity` (τ the last change of the
stack or of its gains); the last one is the joint-limit gradient of eq. (26) projected into the
null space Pₙ left by every task, with gain κ.

With the QP solver, q̇ₙ is the hierarchy's solution with the joint-limit gradient as a last level
(I, −κg) (the same as −κPₙg when no bound binds) and the velocity bounds; the continuity term is
then added and the sum clipped to the bounds. At τ the sum is q̇(τ⁻), so q̇ stays continuous
unless the bounds themselves moved (a joint reaching its position limit).

The controller is the one stateful piece: it remembers the last q̇ it returned and the last
switch. The engine builds it once, then calls :meth:`StackController.step` every tick with the
current stack (a :class:`~runtime.stack.stack.Stack` value), state and world.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from runtime.limits.joint_limits import JointLimits, controlled_limits
from runtime.limits.saturation import saturate_below_top
from runtime.limits.velocity_bounds import velocity_bounds
from runtime.robots.model import RobotModel
from runtime.robots.state import KinematicState, group_q
from runtime.solvers.hqp import hqp_solve
from runtime.solvers.nullspace import nullspace_decompose
from runtime.stack.continuity import Switch, continuity_term
from runtime.stack.stack import Stack, StackError
from runtime.tasks.base import Task
from runtime.tasks.world import TaskWorld

__all__ = ["ControllerConfig", "StackController", "TickResult"]

SolverName = Literal["nullspace", "hqp"]


@dataclass(frozen=True)
class ControllerConfig:
    """How a stack is solved. Units: μ and κ in 1/s, dt in s, damping like J's singular values."""

    solver: SolverName = "nullspace"
    damping: float = 1e-3  # damped pseudo-inverses of eq. (1)
    smooth_rate: float | None = None  # μ of eq. (2)-(3) (the mission's `smooth`); None: off
    joint_limit_gain: float = 0.0  # κ of eq. (4) (`avoid joint_limits(...) gain`); 0: off
    joint_limit_margin: float = 0.1  # ρ of eq. (26) (`avoid joint_limits(margin: ρ)`)
    dt: float = 0.005  # control period, for the QP's position bounds
    qp_solver: str = "osqp"  # qpsolvers backend for solver="hqp"
    # nullspace: scale what the levels below the top one ask for, so that no joint exceeds its
    # velocity limit (runtime.limits.saturation); off by default, so the controller is eq. (1)-(4)
    # exactly; the engine turns it on (a robot's joints have limits). The QP always has them.
    velocity_limits: bool = False


@dataclass(frozen=True)
class TickResult:
    """The joint velocity of one tick and how it was made (all joint vectors (nc,), rad/s)."""

    qdot: np.ndarray
    stack: tuple[str, ...]
    errors: Mapping[str, np.ndarray]  # e_i of the stack's tasks
    contributions: Mapping[str, np.ndarray]  # Δq̇_i of each task in eq. (1) (for pop best of)
    ranks: Mapping[str, int]  # DoF each task got
    continuity: np.ndarray  # e^{−μ(t−τ)} δ
    joint_limits: np.ndarray  # −κ Pₙ g (the null-space formula; with the QP, before bounds)
    switch: Switch | None = None  # recorded at this tick, if the stack or its gains changed
    velocity_scale: float = 1.0  # α of the saturation below the top level (1: not saturated)


class StackController:
    """Solves a stack of named tasks tick after tick, with the continuity bookkeeping."""

    def __init__(
        self,
        robot: RobotModel,
        tasks: Mapping[str, Task],
        gains: Mapping[str, float],
        config: ControllerConfig | None = None,
        limits: JointLimits | None = None,
    ) -> None:
        self.robot = robot
        self.tasks = dict(tasks)
        self.gains = {name: float(gains[name]) for name in tasks}
        self.config = config or ControllerConfig()
        base = limits or controlled_limits(robot)
        self.limits = base.with_margin(self.config.joint_limit_margin)
        self._q_index = group_q(robot, "controlled")
        self._nc = self._q_index.size
        self.last_qdot = np.zeros(self._nc)  # q̇(τ⁻) of the next switch; the robot starts at rest
        self.last_switch: Switch | None = None
        self._last_key: tuple[tuple[str, ...], tuple[float, ...]] | None = None

    def set_gain(self, task: str, gain: float) -> None:
        """`set gain task = λ` (1/s); the change is smoothed like a change of stack."""
        if task not in self.tasks:
            raise StackError(f"no task {task!r}; tasks: {', '.join(self.tasks)}")
        self.gains[task] = float(gain)

    def step(self, stack: Stack, state: KinematicState, world: TaskWorld) -> TickResult:
        """q̇ (nc,) for this tick (time ``world.time``), and the details of its making."""
        names = tuple(stack)
        missing = [n for n in names if n not in self.tasks]
        if missing:
            raise StackError(
                f"stack names unknown tasks {', '.join(missing)}; tasks: {', '.join(self.tasks)}"
            )
        t = float(world.time)
        errors: dict[str, np.ndarray] = {}
        jacobians: list[np.ndarray] = []
        refs: list[np.ndarray] = []
        for name in names:
            task = self.tasks[name]
            e, J = task.evaluate(state, world)
            errors[name] = e
            jacobians.append(J)
            refs.append(task.reference(state, world, self.gains[name], e))
        levels = list(zip(jacobians, refs, strict=True))
        g = self._gradient(state)
        sol = nullspace_decompose(levels, self.config.damping, n=self._nc)
        limit_term = -sol.project(g) if g is not None else np.zeros(self._nc)
        hqp = self.config.solver == "hqp"

        if hqp:
            lower, upper = velocity_bounds(state.q[self._q_index], self.limits, self.config.dt)
            null_level = [] if g is None else [(np.eye(self._nc), -g)]
            qdot_n = hqp_solve(
                [*levels, *null_level], lower, upper, self.config.qp_solver, n=self._nc
            )
        else:
            qdot_n = sol.qdot + limit_term

        switch = None
        key = (names, tuple(self.gains[n] for n in names))
        if key != self._last_key:
            switch = Switch(
                t,
                self._last_key[0] if self._last_key else (),
                names,
                self.last_qdot - qdot_n,
                errors,
                {n: J @ self.last_qdot for n, J in zip(names, jacobians, strict=True)},
            )
            self.last_switch = switch
            self._last_key = key
        d = continuity_term(self.last_switch, t, self.config.smooth_rate)
        qdot = qdot_n if d is None else qdot_n + d
        alpha = 1.0
        if hqp and d is not None:
            qdot = np.clip(qdot, lower, upper)
        elif not hqp and self.config.velocity_limits:
            top = sol.parts[0] if len(sol.parts) else np.zeros(self._nc)
            qdot, alpha = saturate_below_top(qdot, top, self.limits.velocity)
        self.last_qdot = np.array(qdot)
        return TickResult(
            qdot=self.last_qdot,
            stack=names,
            errors=errors,
            contributions=dict(zip(names, sol.parts, strict=True)),
            ranks=dict(zip(names, sol.ranks, strict=True)),
            continuity=np.zeros(self._nc) if d is None else d,
            joint_limits=limit_term,
            switch=switch,
            velocity_scale=alpha,
        )

    def _gradient(self, state: KinematicState) -> np.ndarray | None:
        """κ g(q) (nc,) of eq. (4), or None when joint-limit avoidance is off."""
        kappa = self.config.joint_limit_gain
        if not kappa:
            return None
        return kappa * self.limits.gradient(state.q[self._q_index])
