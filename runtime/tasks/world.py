"""What tasks read from the world each tick: object estimates, leg references, time.

The engine implements :class:`TaskWorld` from perception and walking. The object positions a task
sees are the *perception estimates* (Kalman filter), never the simulator's truth.
:class:`StaticWorld` is a plain value implementation for tests, lint and scripts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from runtime.errors import RuntimeFault
from runtime.walking.reference import LegReference

__all__ = ["StaticWorld", "TaskWorld", "UnknownWorldName"]


class UnknownWorldName(RuntimeFault):
    """A task asked the world for an object or plan it does not know."""


class TaskWorld(Protocol):
    """The world as the tasks see it during one tick."""

    @property
    def time(self) -> float:
        """Mission time t (s)."""
        ...

    def object_position(self, name: str) -> np.ndarray:
        """Estimated position (3,) of object ``name`` in the world frame, m."""
        ...

    def leg_reference(self, plan: str) -> LegReference:
        """The walking plan's leg references q_leg*, q̇_leg* at the current time."""
        ...

    @property
    def known_errors(self) -> Mapping[str, np.ndarray]:
        """Task errors e (m,) already computed this tick for this state (a rule read them),
        by task name; the controller reuses them instead of computing them again."""
        ...


@dataclass(frozen=True)
class StaticWorld:
    """A world given by value: fixed object positions and leg references (tests, lint)."""

    objects: Mapping[str, np.ndarray] = field(default_factory=dict)  # name -> (3,) m, world
    legs: Mapping[str, LegReference] = field(default_factory=dict)  # plan -> reference
    time: float = 0.0  # s
    known_errors: Mapping[str, np.ndarray] = field(default_factory=dict)  # none, by default

    def object_position(self, name: str) -> np.ndarray:
        try:
            return np.asarray(self.objects[name], dtype=float)
        except KeyError:
            known = ", ".join(self.objects) or "none"
            raise UnknownWorldName(f"no estimate of object {name!r}; objects: {known}") from None

    def leg_reference(self, plan: str) -> LegReference:
        try:
            return self.legs[plan]
        except KeyError:
            known = ", ".join(self.legs) or "none"
            raise UnknownWorldName(f"no leg reference for plan {plan!r}; plans: {known}") from None
