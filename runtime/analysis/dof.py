"""Degrees of freedom of a stack at one configuration: who gets what, and who takes it.

For an ordered list of tasks (highest priority first) with Jacobians J_i (m_i, n), eq. (1) gives
task i the directions of J_i that the null space of the tasks above leaves free:

    rank_i       = rank(J_i)                       what the task could control alone
    available_i  = n − rank(J_1; …; J_{i−1})       DoF left by the tasks above it
    dof_left_i   = rank(J_i P_{i−1})               DoF the task actually gets

A task with ``dof_left < rank`` is (partly) absorbed. The tasks that absorb it are those above
it whose removal would give it DoF back: rank(J_{above∖j}; J_i) − rank(J_{above∖j}) > dof_left.
When no single removal does (several tasks above cover the same directions), every task above
whose row space meets J_i's is named.

Ranks use singular values above ``rcond``·max(1, σ₁), like the solvers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from runtime.solvers.nullspace import RCOND

__all__ = ["DofEntry", "dof_report"]


@dataclass(frozen=True)
class DofEntry:
    """DoF facts of one task of a stack (see the module docstring)."""

    task: str
    rows: int  # m_i, the dimension of the task's error
    rank: int  # rank(J_i)
    available: int  # DoF left by the tasks above
    dof_left: int  # rank(J_i P_{i−1}), the DoF the task gets
    absorbed_by: tuple[str, ...] = ()  # tasks above that take what it lacks

    @property
    def deficit(self) -> int:
        """Directions the task could control alone but does not get."""
        return self.rank - self.dof_left


def _rank(M: np.ndarray, rcond: float) -> int:
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.count_nonzero(s > rcond * max(1.0, float(s[0]))))


def dof_report(
    tasks: Sequence[tuple[str, np.ndarray]], rcond: float = RCOND
) -> tuple[DofEntry, ...]:
    """DoF facts of each ``(name, J (m, n))``, highest priority first. Pure function."""
    if not tasks:
        return ()
    n = int(np.shape(tasks[0][1])[1])
    Js = [np.asarray(J, dtype=float).reshape(-1, n) for _, J in tasks]
    out: list[DofEntry] = []
    above_rank = 0
    for i, ((name, _), J) in enumerate(zip(tasks, Js, strict=True)):
        rank = _rank(J, rcond)
        stacked = np.vstack(Js[: i + 1])
        rank_with = _rank(stacked, rcond)
        got = rank_with - above_rank
        absorbed: tuple[str, ...] = ()
        if got < rank:
            absorbed = _absorbers([t for t, _ in tasks[:i]], Js[:i], J, got, rcond)
        out.append(DofEntry(name, J.shape[0], rank, n - above_rank, got, absorbed))
        above_rank = rank_with
    return tuple(out)


def _absorbers(
    names: list[str], above: list[np.ndarray], J: np.ndarray, got: int, rcond: float
) -> tuple[str, ...]:
    n = J.shape[1]
    single = []
    for j in range(len(above)):
        rest = [A for k, A in enumerate(above) if k != j]
        R = np.vstack(rest) if rest else np.zeros((0, n))
        if _rank(np.vstack([R, J]), rcond) - _rank(R, rcond) > got:
            single.append(names[j])
    if single:
        return tuple(single)
    rank_J = _rank(J, rcond)
    return tuple(
        name
        for name, A in zip(names, above, strict=True)
        if _rank(A, rcond) + rank_J > _rank(np.vstack([A, J]), rcond)
    )
