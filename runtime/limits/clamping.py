"""Joint bounds for the null-space solver: clamp the joints a level drives out of them.

The recursive solution of eq. (1) knows no joint bound. Clipping its q̇ (or the integrated
position) afterwards changes the motion of every task that uses the clipped joint, the top one
included: a lower task that drives the torso into its limit takes it from a higher task that
needed it (the neck then stops too, and the camera loses its target). The clamping loop of
Baerlocher & Boulic (2004, "An inverse kinematics architecture enforcing an arbitrary number of
strict priority levels", The Visual Computer 20(6), §4) instead *fixes* a joint that would leave
its bounds at the bound it crosses, as an equality level, and solves the tasks again on the
remaining DoF, until no new joint leaves:

    Sⱼ q̇ = bⱼ   (a level: Sⱼ the row of the identity that selects joint j, bⱼ its bound)

**Where the level goes.** Baerlocher & Boulic put every clamp above all tasks, so a joint a low
task pushes into its bound is taken from the high tasks as well. Here a clamp goes just above the
task whose part of eq. (1) takes the joint out, and stays there: with xₚ = Σ_{i<p} Δq̇ᵢ the motion
of the levels above task p (x₀ = 0, x_L = q̇ₙ, then q̇ with the joint-limit and continuity terms),
joint j's clamp is placed above the task p, the last with xₚ still inside the bounds [lo, hi].
A clamp level's own motion is the task's below it: xₚ stops before the clamps above task p, so
a joint that those clamps drag out (they move their joints through the null space of the tasks
above) is clamped with them, not one task higher.
The tasks above p are solved as if the bound did not exist (they did not drive j out), and those
from p down get j fixed at bⱼ, in the null space of the tasks above (eq. (1) solves the clamp
level like any other): a lower task never takes a joint from a higher one. If a clamp cannot hold
there (the tasks above already fix j: its level has no rank left), it moves up one task, at
worst to the top, where the identity's rows always hold. The bounds that the higher tasks alone
exceed are then what the top clamps take from them, as with the hierarchy of QPs
(:mod:`runtime.solvers.hqp`, which keeps the bounds at every level).

Each iteration clamps a joint or moves a clamp up, so the loop ends within n·(L + 1) + 1 solves;
when q̇ is inside the bounds the first solve is returned as it is, bit for bit. The bounds
(:func:`~runtime.limits.velocity_bounds.velocity_bounds`) are those of one control period:
velocity limits and the room to the position limits. Units: rad/s.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from runtime.limits import bounds_kernel
from runtime.solvers.levels import Level

__all__ = ["TOLERANCE", "Clamped", "clamp_to_bounds"]

TOLERANCE = 1e-9  # rad/s a joint may be outside a bound and still count as inside it

T = TypeVar("T")
# solve(levels, held) -> (q̇ (n,), parts (len(levels), n) of eq. (1), anything the caller keeps);
# ``held`` (n,) bool marks the clamped joints (the caller keeps its own terms off them)
Solve = Callable[[Sequence[Level], np.ndarray], tuple[np.ndarray, np.ndarray, T]]


@dataclass(frozen=True)
class Clamped(Generic[T]):
    """The last solve of the loop: q̇ (n,) rad/s, the caller's ``extra`` of that solve, the
    clamped joints (indices), each one's bound (rad/s) and the task it was placed above (0 the
    top, L below every task), and ``tasks``: the index of each task's level in the levels that
    were solved (the clamps interleaved)."""

    qdot: np.ndarray
    extra: T
    joints: tuple[int, ...] = ()
    values: tuple[float, ...] = ()
    above: tuple[int, ...] = ()
    tasks: tuple[int, ...] = ()


def clamp_to_bounds(
    levels: Sequence[Level],
    lower: np.ndarray,
    upper: np.ndarray,
    solve: Solve[T],
) -> Clamped[T]:
    """The clamping loop on the tasks' ``levels`` (highest first) with bounds ``lower``,
    ``upper`` (n,) on q̇ (lower ≤ upper); ``solve`` is eq. (1) (or eq. (4)) on a list of levels."""
    n, count = lower.size, len(levels)
    held = np.zeros(n, dtype=bool)
    qdot, parts, extra = solve(levels, held)
    if _inside(qdot, lower, upper):  # the usual tick: no joint leaves its bounds
        return Clamped(qdot, extra, tasks=tuple(range(count)))
    above = np.full(n, -1)  # the task each clamped joint is placed above (-1: not clamped)
    value = np.zeros(n)  # bⱼ rad/s
    tasks = list(range(count))
    starts = list(range(count + 1))
    for _ in range(n * (count + 1) + 1):  # each solve but the last clamps or moves a clamp
        out = (qdot < lower - TOLERANCE) | (qdot > upper + TOLERANCE)
        moved = held & out & (above > 0)  # a clamp that did not hold: one task up
        above[moved] -= 1
        new = ~held & out
        if new.any():
            value[new] = np.clip(qdot[new], lower[new], upper[new])
            above[new] = _last_inside(_prefixes(parts, starts, qdot), lower, upper, new)
        if not (moved.any() or new.any()):
            break
        held = above >= 0
        clamped, tasks, starts = _interleave(levels, above, value)
        qdot, parts, extra = solve(clamped, held)
    joints = np.flatnonzero(held)
    return Clamped(
        qdot,
        extra,
        tuple(joints.tolist()),
        tuple(value[joints].tolist()),
        tuple(above[joints].tolist()),
        tuple(tasks),
    )


def _inside(qdot: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Every joint inside its bounds (a NaN is not: the caller names it); compiled, as it runs
    every tick (:func:`runtime.limits.bounds_kernel.inside`)."""
    return bool(bounds_kernel.inside(qdot, lower, upper, TOLERANCE))


def _prefixes(parts: np.ndarray, starts: Sequence[int], qdot: np.ndarray) -> np.ndarray:
    """x (L + 2, n): xₚ the sum of the parts of the levels before ``starts[p]`` (task p's
    level, or the clamp level above it), x_L those of the tasks (not the clamps below the last),
    x_{L+1} the solve's q̇ (its other terms added)."""
    n = qdot.size
    partial = np.vstack([np.zeros(n), np.cumsum(parts, axis=0)]) if len(parts) else np.zeros((1, n))
    return np.vstack([*(partial[i] for i in starts), qdot])


def _last_inside(
    x: np.ndarray, lower: np.ndarray, upper: np.ndarray, joints: np.ndarray
) -> np.ndarray:
    """For each of ``joints`` (n,) bool, the last p ≤ L with xₚ inside the bounds (0 if none)."""
    x = x[:-1, joints]  # (L + 1, c): x₀ … x_L of those joints
    inside = (x >= lower[joints] - TOLERANCE) & (x <= upper[joints] + TOLERANCE)
    last = inside.shape[0] - 1 - np.argmax(inside[::-1], axis=0)  # the last True of each column
    return np.where(inside.any(axis=0), last, 0)


def _interleave(
    levels: Sequence[Level], above: np.ndarray, value: np.ndarray
) -> tuple[list[Level], list[int], list[int]]:
    """The tasks' levels with one clamp level (Sⱼ rows, bⱼ) above each task that has clamps
    (and one below the last task); the index of each task's level among them; and where each
    task's group (its clamps, then it) starts, with that of the clamps below the last task."""
    n = above.size
    held = np.flatnonzero(above >= 0)
    clamps: dict[int, list[int]] = {}
    for j in held.tolist():
        clamps.setdefault(int(above[j]), []).append(j)
    out: list[Level] = []
    tasks: list[int] = []
    starts: list[int] = []
    for p in range(len(levels) + 1):
        starts.append(len(out))
        joints = clamps.get(p)
        if joints:
            S = np.zeros((len(joints), n))  # (c, n) rows of the identity
            S[np.arange(len(joints)), joints] = 1.0
            out.append((S, value[joints]))
        if p < len(levels):
            tasks.append(len(out))
            out.append(levels[p])
    return out, tasks, starts
