"""Errors of the walking pattern generator, all under :class:`runtime.errors.RuntimeFault`."""

from __future__ import annotations

from runtime.errors import RuntimeFault

__all__ = ["IKError", "PlanError", "WalkingError"]


class WalkingError(RuntimeFault):
    """Root of the walking errors."""


class PlanError(WalkingError):
    """A walking plan or gait parameter is out of range (the message names it and the range)."""


class IKError(WalkingError):
    """The leg inverse kinematics found no solution, or one outside the joint limits."""
