"""Errors of the walking pattern generator, all under :class:`runtime.errors.RuntimeFault`.

Each names what a mission can change: :class:`PlanError` a parameter out of its range,
:class:`PlanTooLong` a plan too long to precompute, :class:`ReachError` a walk that the robot's
legs cannot follow (a turn too sharp for any step, :class:`StepError`; soles that would overlap;
a step for which the leg IK finds no posture, :class:`IKError`).
"""

from __future__ import annotations

from runtime.errors import RuntimeFault

__all__ = [
    "IKError",
    "NothingToWalk",
    "PlanError",
    "PlanTooLong",
    "ReachError",
    "StepError",
    "WalkingError",
]


class WalkingError(RuntimeFault):
    """Root of the walking errors."""


class PlanError(WalkingError):
    """A walking plan or gait parameter is out of range (the message names it and the range)."""


class NothingToWalk(PlanError):
    """A plan given in the world (``to``) whose goal is where it starts: no step to make."""


class PlanTooLong(PlanError):
    """A plan lasts longer than :data:`runtime.walking.plans.MAX_PLAN_DURATION` (the message
    gives its length, steps and duration, and the limit)."""


class ReachError(WalkingError):
    """The robot cannot make a step of the plan: the leg IK finds no posture for it (see
    :class:`IKError`), or the feet would be closer than their soles are wide."""


class StepError(PlanError, ReachError):
    """A plan whose own geometry asks for a step no legs make: turning more than
    :data:`runtime.walking.plans.MAX_TURN_PER_STEP` between footprints, or a turn so tight that
    the inner foot's track would have a negative radius."""


class IKError(ReachError):
    """The leg inverse kinematics found no solution, or one outside the joint limits, at time
    ``t`` (s) of the pattern (None when not known)."""

    def __init__(self, message: str, t: float | None = None) -> None:
        super().__init__(message)
        self.t = t
