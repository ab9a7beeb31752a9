"""The joint bounds' per-tick arithmetic compiled (numba): the step's velocity bounds and the
test whether a q̇ is inside them.

:func:`runtime.limits.velocity_bounds.velocity_bounds` and the clamping loop's usual tick
(:func:`runtime.limits.clamping.clamp_to_bounds`, where q̇ stays inside) are a handful of numpy
calls on 30-vectors each, every control tick; at that size each call costs more than its
arithmetic. These are the same formulas, element by element, in the order numpy evaluates them
(``np.maximum``'s and ``np.minimum``'s rule included: a NaN operand gives NaN, ties give the
first), so the results are the same floats: tests/runtime/limits/test_bounds_kernel.py checks
them against the numpy expressions. Written as plain loops, they also run as Python
(``.py_func``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["inside", "step_bounds"]


@njit(cache=True, inline="always")
def _maximum(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.maximum(a, b)`` of two floats: a NaN operand gives NaN, a tie gives ``a``."""
    return a if a >= b or a != a else b


@njit(cache=True, inline="always")
def _minimum(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.minimum(a, b)`` of two floats: a NaN operand gives NaN, a tie gives ``a``."""
    return a if a <= b or a != a else b


@njit(cache=True, nogil=True)
def step_bounds(  # pragma: no cover - compiled
    q: np.ndarray,  # (n,) rad
    lower: np.ndarray,  # (n,) qᵐⁱⁿ rad
    upper: np.ndarray,  # (n,) qᵐᵃˣ rad
    vmax: np.ndarray,  # (n,) q̇ᵐᵃˣ rad/s
    margin: float,  # rad
    dt: float,  # s
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (n,) rad/s of :func:`~runtime.limits.velocity_bounds.velocity_bounds`:
    lo = min(max(−q̇ᵐᵃˣ, (qᵐⁱⁿ + margin − q)/dt), q̇ᵐᵃˣ), hi = max(min(q̇ᵐᵃˣ, (qᵐᵃˣ − margin −
    q)/dt), −q̇ᵐᵃˣ)."""
    n = q.size
    lo = np.empty(n)
    hi = np.empty(n)
    for j in range(n):
        v = vmax[j]
        lo[j] = _minimum(_maximum(-v, (lower[j] + margin - q[j]) / dt), v)
        hi[j] = _maximum(_minimum(v, (upper[j] - margin - q[j]) / dt), -v)
    return lo, hi


@njit(cache=True, nogil=True)
def inside(  # pragma: no cover - compiled
    x: np.ndarray, lo: np.ndarray, hi: np.ndarray, tolerance: float
) -> bool:
    """Whether lo − tolerance ≤ x ≤ hi + tolerance for every element (a NaN is not inside)."""
    for j in range(x.size):  # noqa: SIM110 - a loop numba compiles (all() of a generator: no)
        if not (x[j] >= lo[j] - tolerance and x[j] <= hi[j] + tolerance):
            return False
    return True
