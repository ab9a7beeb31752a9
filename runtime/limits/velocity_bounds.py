"""Joint velocity bounds for one control step: velocity limits and position limits together.

Moving at q̇ for one control period dt must keep q inside its limits (shrunk by ``margin``):

    lower = max(−q̇ᵐᵃˣ, (qᵐⁱⁿ + margin − q)/dt),   upper = min(q̇ᵐᵃˣ, (qᵐᵃˣ − margin − q)/dt)

A joint already beyond a limit by more than q̇ᵐᵃˣ·dt gets lower = upper = the maximal speed back
(the bounds are never empty). Units: rad, rad/s, s.
"""

from __future__ import annotations

import numpy as np

from runtime.limits import bounds_kernel
from runtime.limits.joint_limits import JointLimitError, JointLimits

__all__ = ["velocity_bounds"]


def velocity_bounds(
    q: np.ndarray, limits: JointLimits, dt: float, margin: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) (nc,) rad/s for controlled-joint positions q (nc,) and control period dt."""
    if dt <= 0:
        raise JointLimitError(f"control period dt must be > 0 s, got {dt}")
    q = np.asarray(q, dtype=float)
    if q.shape != limits.lower.shape:
        raise JointLimitError(f"q has shape {q.shape}, expected {limits.lower.shape}")
    # lower = max(−q̇ᵐᵃˣ, (qᵐⁱⁿ + margin − q)/dt), then min(lower, q̇ᵐᵃˣ): beyond a limit by more
    # than q̇ᵐᵃˣ·dt, both bounds at the maximal speed back inside (upper likewise); compiled, as
    # it runs every tick (the same floats as those numpy expressions: bounds_kernel's docstring)
    return bounds_kernel.step_bounds(
        q, limits.lower, limits.upper, limits.velocity, float(margin), float(dt)
    )
