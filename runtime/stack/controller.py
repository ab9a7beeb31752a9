"""One control tick of the stack of tasks: tasks → levels → q̇ (paper eq. (1), (3), (4)).

    q̇ = q̇ₙ + e^{−μ(t−τ)} δ − κ Pₙ g(q)                                              (4)

q̇ₙ solves the stack's levels (Jᵢ, ė*ᵢ) with ``nullspace_solve`` (eq. (1), damped) or
``hqp_solve`` (strict levels plus joint velocity and position bounds at the control rate); the
middle term is the continuity term of :mod:`runtime.stack.continuity` (τ the last change of the
stack or of its gains); the last one is the joint-limit gradient of eq. (26) projected into the
null space Pₙ left by every task, with gain κ. With the null-space solver the whole of eq. (4)
is one compiled call, :func:`~runtime.stack.eq4_kernel.eq4`, the same formulas as the numpy
functions named here; with ``joint_bounds`` (the engine's setting) it is the solve of the
clamping loop (:mod:`runtime.limits.clamping`): a joint that q̇ would take out of its velocity
limit, or out of its position range within the control period, is held at the bound for the
task that takes it out and every task below, and eq. (4) solved again on the other joints, so
that no task loses a joint to a lower one. When no joint leaves its bounds (most ticks), q̇ is
eq. (4)'s, bit for bit.

With the QP solver, q̇ₙ is the hierarchy's solution with the joint-limit gradient as a last level
(I, −κg) (the same as −κPₙg when no bound binds) and the velocity bounds; the continuity term is
then added and the sum clipped to the bounds. At τ the sum is q̇(τ⁻), so q̇ stays continuous
unless the bounds themselves moved (a joint reaching its position limit).

The controller is the one stateful piece: it remembers the last q̇ it returned and the last
switch, and tells each task that enters the stack so (:meth:`~runtime.tasks.base.Task.entered`:
``posture(group, entry)`` takes the group's posture then); :attr:`StackController.tasks` holds
the tasks as they entered, which whoever reads their errors between ticks must read too.
The engine builds it once, then calls :meth:`StackController.step` every tick with the current
stack (a :class:`~runtime.stack.stack.Stack` value), state and world.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from runtime.limits.clamping import clamp_to_bounds
from runtime.limits.joint_limits import JointLimits, controlled_limits
from runtime.limits.velocity_bounds import velocity_bounds
from runtime.robots.model import RobotModel
from runtime.robots.state import KinematicState, group_q
from runtime.solvers.hqp import DEFAULT_QP_SOLVER, hqp_solve
from runtime.solvers.levels import Level
from runtime.solvers.nullspace import (
    RCOND,
    FactorCache,
    NullspaceSolution,
    eq1_arguments,
    explain_failure,
    nullspace_decompose,
    prepare_kernel,
)
from runtime.stack.continuity import Switch, continuity_factor, continuity_term
from runtime.stack.eq4_kernel import eq4
from runtime.stack.stack import Stack, StackError
from runtime.tasks.base import Task
from runtime.tasks.world import TaskWorld

__all__ = ["ControllerConfig", "StackController", "TickResult"]

SolverName = Literal["nullspace", "hqp"]
_Key = tuple[tuple[str, ...], tuple[float, ...]]  # a stack and its tasks' gains


@dataclass(frozen=True)
class ControllerConfig:
    """How a stack is solved. Units: μ and κ in 1/s, dt in s, damping like J's singular values."""

    solver: SolverName = "nullspace"
    damping: float = 1e-3  # damped pseudo-inverses of eq. (1)
    smooth_rate: float | None = None  # μ of eq. (2)-(3) (the mission's `smooth`); None: off
    joint_limit_gain: float = 0.0  # κ of eq. (4) (`avoid joint_limits(...) gain`); 0: off
    joint_limit_margin: float = 0.1  # ρ of eq. (26) (`avoid joint_limits(margin: ρ)`)
    dt: float = 0.005  # control period, for the QP's position bounds
    qp_solver: str = DEFAULT_QP_SOLVER  # QP backend for solver="hqp" (daqp, osqp, ...)
    # nullspace: keep q̇ within the joints' velocity limits and the room to their position
    # limits in one period dt, by the clamping loop (runtime.limits.clamping); off by default,
    # so the controller is eq. (1)-(4) exactly; the engine turns it on (a robot's joints have
    # limits). The QP always has them.
    joint_bounds: bool = False


class _Decomposition:
    """Eq. (1) of one tick's levels in detail (:class:`NullspaceSolution`) and the joint-limit
    term −κPₙg, built when first asked for: the null-space path hands the kernel's arrays (the
    solution object is made only for ``pop best of`` and the tests), the QP path computes them
    only for ``pop best of`` and the log of the null-space formula, not for its q̇."""

    def __init__(
        self,
        levels: list[Level],
        damping: float,
        n: int,
        g: np.ndarray | None,
        raw: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
        limit_term: np.ndarray | None = None,
    ) -> None:
        self._levels = levels
        self._damping = damping
        self._n = n
        self._g = g
        self._raw = raw  # eq. (1)'s (q̇ₙ, parts, ranks, Zₙ) from the kernel
        self._solution: NullspaceSolution | None = None
        self._limit_term = limit_term

    @property
    def solution(self) -> NullspaceSolution:
        if self._solution is None:
            if self._raw is not None:
                qdot, parts, ranks, Z = self._raw
                self._solution = NullspaceSolution(qdot, parts, tuple(ranks.tolist()), Z)
            else:
                self._solution = nullspace_decompose(self._levels, self._damping, n=self._n)
        return self._solution

    @property
    def parts(self) -> np.ndarray:
        """Δq̇ᵢ (L, n) of each level (without building the solution when the kernel gave it)."""
        return self._raw[1] if self._raw is not None else self.solution.parts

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
    clamped: tuple[str, ...] = ()  # joints the clamping loop held at a bound (null-space path)

    @property
    def contributions(self) -> Mapping[str, np.ndarray]:
        """Δq̇ᵢ (nc,) of each task of the stack in eq. (1)."""
        return dict(zip(self.stack, self.decomposition.parts, strict=True))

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
        # eq. (4)'s kernel reads these (writable, contiguous: one compiled specialisation):
        # eq. (26)'s indices, thresholds, spans and gain
        low, high = self.limits.thresholds
        self._eq4_constants = (
            np.array(self._q_index, dtype=np.int64),
            np.array(low, dtype=float),
            np.array(high, dtype=float),
            np.array(self.limits.span, dtype=float),
            float(self.config.joint_limit_gain),
        )
        self._free = np.zeros(self._nc, dtype=bool)  # no joint held at a bound
        self._no_jump = np.zeros(self._nc)  # δ before the first switch (never read)
        self.last_qdot = np.zeros(self._nc)  # q̇(τ⁻) of the next switch; the robot starts at rest
        self.last_switch: Switch | None = None
        self._last_key: _Key | None = None
        self._known: tuple[str, ...] | None = None  # the last stack whose names were checked
        self._gains_set = False  # a gain was set since the last switch check
        if self.config.solver == "nullspace":
            self._prepare()
        else:  # eq. (1)'s kernel, for the decomposition that `pop best of` may read
            prepare_kernel(self._nc)

    def _prepare(self) -> None:
        """Load (or compile, the first time on a machine) eq. (4)'s kernel now, not at the first
        tick: one tick of a one-level stack on a read-only q (as KinematicState's), state
        left as it was."""
        q = np.zeros(int(self._q_index.max()) + 1 if self._nc else 0)
        q.setflags(write=False)
        level = (np.ones((1, self._nc)), np.ones(1))
        self._kernel([level], self._free, q, None, False, FactorCache(), self._no_jump)

    def set_gain(self, task: str, gain: float) -> None:
        """`set gain task = λ` (1/s); the change is smoothed like a change of stack."""
        if task not in self.tasks:
            raise StackError(f"no task {task!r}; tasks: {', '.join(self.tasks)}")
        self.gains[task] = float(gain)
        self._gains_set = True

    def contributions(
        self, stack: Stack, state: KinematicState, world: TaskWorld
    ) -> dict[str, np.ndarray]:
        """Δq̇ᵢ (nc,) of each task of ``stack`` in eq. (1) at ``state`` — the split
        q̇ₙ = Σᵢ Δq̇ᵢ of :func:`nullspace_decompose` on this tick's levels — without moving the
        controller on (no switch recorded, q̇ not remembered): what ``pop best of`` compares
        when it fires, before this tick's solve (the last tick's result may be none, at the
        first tick, or of another stack)."""
        names = tuple(stack)
        _, levels = self._levels(names, state, world)
        parts = nullspace_decompose(levels, self.config.damping, n=self._nc).parts
        return dict(zip(names, parts, strict=True))

    def step(self, stack: Stack, state: KinematicState, world: TaskWorld) -> TickResult:
        """q̇ (nc,) for this tick (time ``world.time``), and the details of its making."""
        names = tuple(stack)
        retargeted: set[str] = set()
        if names != self._known:  # the stack changes seldom: its names are checked once
            if not self.tasks.keys() >= set(names):
                missing = [n for n in names if n not in self.tasks]
                raise StackError(
                    f"stack names unknown tasks {', '.join(missing)}; "
                    f"tasks: {', '.join(self.tasks)}"
                )
            before = self._known or ()
            for name in (n for n in names if n not in before):  # entering the stack
                task = self.tasks[name]
                entered = task.entered(state, world)  # a target taken at entry is taken now
                if entered is not task:
                    self.tasks[name] = entered
                    retargeted.add(name)
            self._known = names
        t = float(world.time)
        errors, levels = self._levels(names, state, world, retargeted)
        key = self._changed(names)
        if self.config.solver == "hqp":
            return self._step_hqp(t, names, errors, levels, state, key)
        return self._step_nullspace(t, names, errors, levels, state, key)

    def _step_nullspace(
        self,
        t: float,
        names: tuple[str, ...],
        errors: dict[str, np.ndarray],
        levels: list[Level],
        state: KinematicState,
        key: _Key | None,
    ) -> TickResult:
        """Eq. (4) in one compiled call (:func:`eq4`), in the clamping loop with bounds."""
        switching = key is not None
        last = None if switching else self.last_switch
        factor = continuity_factor(last, t, self.config.smooth_rate)
        if switching and self.config.smooth_rate:
            factor = 1.0  # e^{−μ·0}: at τ = t the continuity term is the whole jump
        jump = np.empty(self._nc) if switching else last.jump if last else self._no_jump
        qdot, raw, limit, continuity, clamped = self._eq4(
            levels, state.q, factor, switching, self._factors, jump
        )
        switch = self._record(t, key, names, errors, levels, jump) if key is not None else None
        self.last_qdot = qdot
        decomposition = _Decomposition(levels, self.config.damping, self._nc, None, raw, limit)
        return TickResult(
            qdot=qdot,
            stack=names,
            errors=errors,
            continuity=self._zeros if factor is None else continuity,
            decomposition=decomposition,
            switch=switch,
            clamped=clamped,
        )

    def _eq4(
        self,
        levels: list[Level],
        q: np.ndarray,
        factor: float | None,
        switching: bool,
        cache: FactorCache,
        jump: np.ndarray,
    ) -> tuple[
        np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray, np.ndarray,
        tuple[str, ...],
    ]:  # fmt: skip
        """(q̇, eq. (1)'s (q̇ₙ, the tasks' parts, their ranks, Zₙ), −κPₙg, e^{−μ(t−τ)}δ, the
        joints held at a bound) of the kernel, in the clamping loop when ``joint_bounds``."""

        def solve(
            levels: Sequence[Level], held: np.ndarray
        ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
            rows, ranks, Z = self._kernel(levels, held, q, factor, switching, cache, jump)
            return rows[0], rows[4:], (rows, ranks, Z)

        if not self.config.joint_bounds:
            qdot, parts, (rows, ranks, Z) = solve(levels, self._free)
            return qdot, (rows[1], parts, ranks, Z), rows[2], rows[3], ()
        lower, upper = velocity_bounds(q[self._q_index], self.limits, self.config.dt)
        out = clamp_to_bounds(levels, lower, upper, solve)
        rows, ranks, Z = out.extra
        names = tuple(self.limits.names[j] for j in out.joints)
        if names:  # the clamp levels' parts and ranks are no task's
            tasks = list(out.tasks)
            rows4, ranks = rows[4:][tasks], ranks[tasks]
        else:
            rows4 = rows[4:]
        return out.qdot, (rows[1], rows4, ranks, Z), rows[2], rows[3], names

    def _kernel(
        self,
        levels: Sequence[Level],
        held: np.ndarray,
        q: np.ndarray,
        factor: float | None,
        switching: bool,
        cache: FactorCache,
        jump: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, ranks, Zₙ) of :func:`eq4` on ``levels``, the continuity term off the ``held``
        joints; a non-finite eq. (1) or a failed SVD raises the SolverError that names the
        cause."""
        # the levels are the tasks' float arrays J (m, nc), ė* (m,): not checked again
        args = eq1_arguments(levels, self.config.damping, RCOND, self._nc, cache)
        smooth = factor is not None
        tick = (q, self.last_qdot, jump, switching, smooth, factor if smooth else 1.0)
        call: tuple[Any, ...] = (*args, *tick, *self._eq4_constants, held)
        failure = None
        try:
            rows, ranks, Z, ok = eq4(*call)
            if ok:
                return rows, ranks, Z
        except np.linalg.LinAlgError as exc:  # a NaN or an infinity, or an SVD that failed
            failure = exc
        raise explain_failure(levels, failure)

    def _step_hqp(
        self,
        t: float,
        names: tuple[str, ...],
        errors: dict[str, np.ndarray],
        levels: list[Level],
        state: KinematicState,
        key: _Key | None,
    ) -> TickResult:
        """The hierarchy of QPs with the joint-limit gradient as a last level, the bounds, then
        the continuity term clipped to the bounds."""
        config = self.config
        g = self._gradient(state)
        decomposition = _Decomposition(levels, config.damping, self._nc, g)
        lower, upper = velocity_bounds(state.q[self._q_index], self.limits, config.dt)
        null_level = [] if g is None else [(np.eye(self._nc), -g)]
        qdot_n = hqp_solve([*levels, *null_level], lower, upper, config.qp_solver, n=self._nc)
        switch = None
        if key is not None:
            switch = self._record(t, key, names, errors, levels, self.last_qdot - qdot_n)
        d = continuity_term(self.last_switch, t, config.smooth_rate)
        qdot = qdot_n if d is None else np.clip(qdot_n + d, lower, upper)
        self.last_qdot = np.array(qdot)
        return TickResult(
            qdot=self.last_qdot,
            stack=names,
            errors=errors,
            continuity=self._zeros if d is None else d,
            decomposition=decomposition,
            switch=switch,
        )

    def _levels(
        self,
        names: tuple[str, ...],
        state: KinematicState,
        world: TaskWorld,
        retargeted: set[str] | frozenset[str] = frozenset(),
    ) -> tuple[dict[str, np.ndarray], list[Level]]:
        """Each task's error e_i and its level (J_i, ė*_i), in stack order (the tasks
        ``retargeted`` as they entered the stack this tick computed anew: a rule read their
        error before)."""
        errors: dict[str, np.ndarray] = {}
        levels: list[Level] = []
        tasks, gains = self.tasks, self.gains
        # errors a rule already read this tick (the engine's world), the same function of the
        # same state: each task's e is computed once per tick
        known = world.known_errors
        for name in names:
            task = tasks[name]
            e_known = None if name in retargeted else known.get(name)
            J_known = None if e_known is None else task.jacobian_at(state, world, e_known)
            if e_known is None or J_known is None:
                e, J = task.evaluate(state, world)
            else:
                e, J = e_known, J_known
            errors[name] = e
            levels.append((J, task.reference(state, world, gains[name], e)))
        return errors, levels

    def _changed(self, names: tuple[str, ...]) -> _Key | None:
        """The new (stack, gains) if the stack or its gains changed since the last tick (the
        switch is recorded by :meth:`_record` once the tick's q̇ is known), else None."""
        last = self._last_key
        if last is not None and names == last[0] and not self._gains_set:
            return None  # the usual tick: same stack, no gain set (so the same gains)
        key = (names, tuple(self.gains[n] for n in names))
        if key == last:
            self._gains_set = False
            return None
        return key

    def _record(
        self,
        t: float,
        key: _Key,
        names: tuple[str, ...],
        errors: dict[str, np.ndarray],
        levels: list[Level],
        jump: np.ndarray,
    ) -> Switch:
        """The switch at τ = t to the stack ``key``, with its jump δ = q̇(τ⁻) − q̇ₙ(τ)."""
        switch = Switch(
            t,
            self._last_key[0] if self._last_key else (),
            names,
            jump,
            errors,
            {n: J @ self.last_qdot for n, (J, _) in zip(names, levels, strict=True)},
        )
        self.last_switch = switch
        self._last_key = key
        self._gains_set = False
        return switch

    def _gradient(self, state: KinematicState) -> np.ndarray | None:
        """κ g(q) (nc,) of eq. (4), or None when joint-limit avoidance is off."""
        kappa = self.config.joint_limit_gain
        if not kappa:
            return None
        return kappa * self.limits.gradient(state.q[self._q_index])
