"""A leg reference that stands still: for missions without a walking plan."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from runtime.walking.reference import LegReference

__all__ = ["Standing"]


@dataclass(frozen=True)
class Standing:
    """Holds the legs at ``q_legs`` (12,) (rad, profile ``legs`` order) in double support;
    implements :class:`runtime.walking.LegReferenceProvider` and is always finished."""

    q_legs: np.ndarray
    support_foot: Literal["left", "right"] = "right"

    def leg_reference(self, t: float) -> LegReference:
        q = np.asarray(self.q_legs, dtype=float).copy()
        return LegReference(q, np.zeros_like(q), "double", self.support_foot)

    def finished(self, t: float) -> bool:
        return True
