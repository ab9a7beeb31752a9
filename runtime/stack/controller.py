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
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from runtime.limits.joint_limits import JointLimits, controlled_limits
from runtime.limits.saturation import saturate_below_top
from runtime.limits.velocity_bounds import velocity_bounds
from runtime.robots.model import RobotModel
from runtime.robots.state import KinematicState, group_q
from runtime.solvers.hqp import hqp_solve
from runtime.solvers.levels import Level
from runtime.solvers.nullspace import (
    FactorCache,
    NullspaceSolution,
    nullspace_decompose,
    prepare_kernel,
)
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


class _Decomposition:
    """Eq. (1) of one tick's levels in detail (:class:`NullspaceSolution`) and the joint-limit
    term −κPₙg, computed when first asked for: the QP path needs them only for ``pop best of``
    and the log of the null-space formula, not for its q̇."""

    def __init__(
        self,
        levels: list[Level],
        damping: float,
        n: int,
        g: np.ndarray | None,
        solution: NullspaceSolution | None = None,
    ) -> None:
        self._levels = levels
        self._damping = damping
        self._n = n
        self._g = g
        self._solution = solution
        self._limit_term: np.ndarray | None = None

    @property
    def solution(self) -> NullspaceSolution:
        if self._solution is None:
            self._solution = nullspace_decompose(self._levels, self._damping, n=self._n)
        return self._solution

    @property
    def limit_term(self) -> np.ndarray:
        """−κ Pₙ g (n,), zero when joint-limit avoidance is off."""
        if self._limit_term is None:
            g = self._g
            self._limit_term = -self.solution.project(g) if g is not None else np.zeros(self._n)
        return self._limit_term


@dataclass(frozen=True)
class TickResult:
    """The joint velocity of one tick and how it was made (all joint vectors (nc,), rad/s).

    ``contributions`` (Δq̇ᵢ of each task in eq. (1), for ``pop best of``), ``ranks`` (DoF each
    task got) and ``joint_limits`` (−κPₙg, the null-space formula; with the QP, before bounds)
    come from eq. (1)'s decomposition, which the QP path computes only when they are read.
    """

    qdot: np.ndarray
    stack: tuple[str, ...]
    errors: Mapping[str, np.ndarray]  # e_i of the stack's tasks
    continuity: np.ndarray  # e^{−μ(t−τ)} δ
    decomposition: _Decomposition = field(repr=False, compare=False)
    switch: Switch | None = None  # recorded at this tick, if the stack or its gains changed
    velocity_scale: float = 1.0  # α of the saturation below the top level (1: not saturated)

    @property
    def contributions(self) -> Mapping[str, np.ndarray]:
        """Δq̇ᵢ (nc,) of each task of the stack in eq. (1)."""
        return dict(zip(self.stack, self.decomposition.solution.parts, strict=True))

    @property
    def ranks(self) -> Mapping[str, int]:
        """DoF each task of the stack got in eq. (1)."""
        return dict(zip(self.stack, self.decomposition.solution.ranks, strict=True))

    @property
    def joint_limits(self) -> np.ndarray:
        """−κ Pₙ g (nc,): the joint-limit term of eq. (4) (with the QP, before the bounds)."""
        return self.decomposition.limit_term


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
        self._zeros = np.zeros(self._nc)
        self._zeros.setflags(write=False)
        self._factors = FactorCache()  # SVDs of the unchanged leading levels, checked each tick
        prepare_kernel(self._nc)  # eq. (1)'s compiled code loaded now, not at the first tick
        self.last_qdot = np.zeros(self._nc)  # q̇(τ⁻) of the next switch; the robot starts at rest
        self.last_switch: Switch | None = None
        self._last_key: tuple[tuple[str, ...], tuple[float, ...]] | None = None
        self._known: tuple[str, ...] | None = None  # the last stack whose names were checked
        self._gains_set = False  # a gain was set since the last switch check

    def set_gain(self, task: str, gain: float) -> None:
        """`set gain task = λ` (1/s); the change is smoothed like a change of stack."""
        if task not in self.tasks:
            raise StackError(f"no task {task!r}; tasks: {', '.join(self.tasks)}")
        self.gains[task] = float(gain)
        self._gains_set = True

    def step(self, stack: Stack, state: KinematicState, world: TaskWorld) -> TickResult:
        """q̇ (nc,) for this tick (time ``world.time``), and the details of its making."""
        names = tuple(stack)
        if names != self._known:  # the stack changes seldom: its names are checked once
            if not self.tasks.keys() >= set(names):
                missing = [n for n in names if n not in self.tasks]
                raise StackError(
                    f"stack names unknown tasks {', '.join(missing)}; "
                    f"tasks: {', '.join(self.tasks)}"
                )
            self._known = names
        t = float(world.time)
        config = self.config
        errors, levels = self._levels(names, state, world)
        g = self._gradient(state)
        hqp = config.solver == "hqp"
        if hqp:
            decomposition = _Decomposition(levels, config.damping, self._nc, g)
            lower, upper = velocity_bounds(state.q[self._q_index], self.limits, config.dt)
            null_level = [] if g is None else [(np.eye(self._nc), -g)]
            qdot_n = hqp_solve([*levels, *null_level], lower, upper, config.qp_solver, n=self._nc)
        else:
            # the levels are the tasks' float arrays J (m, nc), ė* (m,): not checked again
            sol = nullspace_decompose(
                levels, config.damping, n=self._nc, cache=self._factors, trusted=True
            )
            decomposition = _Decomposition(levels, config.damping, self._nc, g, sol)
            qdot_n = sol.qdot + decomposition.limit_term

        switch = self._switch(t, names, errors, levels, qdot_n)
        d = continuity_term(self.last_switch, t, config.smooth_rate)
        qdot = qdot_n if d is None else qdot_n + d
        alpha = 1.0
        if hqp and d is not None:
            qdot = np.clip(qdot, lower, upper)
        elif not hqp and config.velocity_limits:
            parts = decomposition.solution.parts
            top = parts[0] if len(parts) else self._zeros
            qdot, alpha = saturate_below_top(qdot, top, self.limits.velocity)
        self.last_qdot = np.array(qdot)
        return TickResult(
            qdot=self.last_qdot,
            stack=names,
            errors=errors,
            continuity=self._zeros if d is None else d,
            decomposition=decomposition,
            switch=switch,
            velocity_scale=alpha,
        )

    def _levels(
        self, names: tuple[str, ...], state: KinematicState, world: TaskWorld
    ) -> tuple[dict[str, np.ndarray], list[Level]]:
        """Each task's error e_i and its level (J_i, ė*_i), in stack order."""
        errors: dict[str, np.ndarray] = {}
        levels: list[Level] = []
        tasks, gains = self.tasks, self.gains
        # errors a rule already read this tick (the engine's world), the same function of the
        # same state: each task's e is computed once per tick
        known = world.known_errors
        for name in names:
            task = tasks[name]
            e_known = known.get(name)
            J_known = None if e_known is None else task.jacobian_at(state, world, e_known)
            if e_known is None or J_known is None:
                e, J = task.evaluate(state, world)
            else:
                e, J = e_known, J_known
            errors[name] = e
            levels.append((J, task.reference(state, world, gains[name], e)))
        return errors, levels

    def _switch(
        self,
        t: float,
        names: tuple[str, ...],
        errors: dict[str, np.ndarray],
        levels: list[Level],
        qdot_n: np.ndarray,
    ) -> Switch | None:
        """Record a switch at τ = t if the stack or its gains changed since the last tick."""
        last = self._last_key
        if last is not None and names == last[0] and not self._gains_set:
            return None  # the usual tick: same stack, no gain set (so the same gains)
        self._gains_set = False
        key = (names, tuple(self.gains[n] for n in names))
        if key == last:
            return None
        switch = Switch(
            t,
            self._last_key[0] if self._last_key else (),
            names,
            self.last_qdot - qdot_n,
            errors,
            {n: J @ self.last_qdot for n, (J, _) in zip(names, levels, strict=True)},
        )
        self.last_switch = switch
        self._last_key = key
        return switch

    def _gradient(self, state: KinematicState) -> np.ndarray | None:
        """κ g(q) (nc,) of eq. (4), or None when joint-limit avoidance is off."""
        kappa = self.config.joint_limit_gain
        if not kappa:
            return None
        return kappa * self.limits.gradient(state.q[self._q_index])
