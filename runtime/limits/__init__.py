"""Joint limits: the avoidance cost of eq. (26), crossing prediction, velocity bounds."""

from runtime.limits.joint_limits import (
    JointLimitError,
    JointLimits,
    LimitPrediction,
    approaching_limit,
    controlled_limits,
)
from runtime.limits.saturation import saturate_below_top
from runtime.limits.velocity_bounds import velocity_bounds

__all__ = [
    "JointLimitError",
    "JointLimits",
    "LimitPrediction",
    "approaching_limit",
    "controlled_limits",
    "saturate_below_top",
    "velocity_bounds",
]
