"""What the walking pattern generator hands to the walk task: leg references and the support phase.

The walk task (paper eq. (5)-(6)) tracks ``q_leg*``; every other task's Jacobian is taken with the
support foot fixed to the ground (eq. (17)-(18)), so the engine needs to know which foot supports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

__all__ = ["LegReference", "LegReferenceProvider", "Support"]

Support = Literal["left", "right", "double"]


@dataclass(frozen=True)
class LegReference:
    """Leg joint references at one instant.

    ``q`` and ``qdot`` (12,) follow the profile's ``legs`` group order (left leg then right leg),
    in rad and rad/s. ``support`` is the foot on the ground, or ``"double"``; ``support_foot`` is
    the foot whose sole is held fixed in the Jacobians during double support (the one that stays
    on the ground next).
    """

    q: np.ndarray
    qdot: np.ndarray
    support: Support
    support_foot: Literal["left", "right"]


@runtime_checkable
class LegReferenceProvider(Protocol):
    """Anything that gives leg references over time (a walking pattern, a standing posture)."""

    def leg_reference(self, t: float) -> LegReference:
        """References at time ``t`` (s) from the start of the plan."""
        ...

    def finished(self, t: float) -> bool:
        """Whether the plan is over at time ``t`` (s): last step done, robot at rest."""
        ...
