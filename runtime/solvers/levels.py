"""Priority levels: the input of every stack-of-tasks solver, checked once.

A level is a pair ``(J_i, v_i)``: the Jacobian (m_i, n) of a task (or of several tasks at the same
priority, stacked) and the reference velocity v_i (m_i,) it should produce, ``J_i q̇ = v_i``.
Levels are listed from the highest priority to the lowest.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from runtime.errors import RuntimeFault

__all__ = ["Level", "SolverError", "check_levels"]

Level = tuple[np.ndarray, np.ndarray]


class SolverError(RuntimeFault):
    """Malformed levels or bounds, an unknown QP solver, or a QP that failed."""


def check_levels(
    levels: Sequence[Level], n: int | None = None, finite: bool = True
) -> tuple[list[Level], int]:
    """Validate shapes (and finiteness unless ``finite=False``: the caller checks its result).

    Returns the levels as float arrays and the joint count n.
    """
    out: list[Level] = []
    for i, (J, v) in enumerate(levels):
        J = np.asarray(J, dtype=float)
        v = np.asarray(v, dtype=float)
        if J.ndim != 2 or v.shape != (J.shape[0],):
            raise SolverError(
                f"level {i}: J has shape {J.shape} and v {v.shape}; expected J (m, n), v (m,)"
            )
        if n is None:
            n = J.shape[1]
        if J.shape[1] != n:
            raise SolverError(f"level {i}: J has {J.shape[1]} columns, expected n = {n}")
        if finite and not (np.isfinite(J).all() and np.isfinite(v).all()):
            raise SolverError(f"level {i}: J or v has a NaN or an infinity")
        out.append((J, v))
    if n is None:
        raise SolverError("no levels and no joint count: cannot tell the size of q̇")
    return out, n
