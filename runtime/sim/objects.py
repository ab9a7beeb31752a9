"""What a mission puts in the world: objects and how the person holding them moves them.

Plain frozen values, independent of the language: the compiler turns ``sphere(radius, color, at)``
into an :class:`ObjectSpec` (colour from :data:`runtime.colors.NAMED_COLORS`) and
``drift(speed, within)`` into a :class:`DriftSpec`. An object without a motion is held still
(:class:`StillSpec`) by the hand until the robot holds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from runtime.colors import named_color
from runtime.sim.errors import SimulationError

__all__ = ["DriftSpec", "Motion", "ObjectSpec", "StillSpec", "sphere"]


@dataclass(frozen=True)
class ObjectSpec:
    """A rigid sphere: ``radius`` (m), colour ``rgb`` in [0, 1], start ``position`` (m, world).

    ``mass`` (kg) and ``friction`` (Coulomb coefficient) default to a light rubber ball.
    """

    name: str
    radius: float
    rgb: tuple[float, float, float]
    position: tuple[float, float, float]
    mass: float = 0.1
    friction: float = 1.0

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise SimulationError(f"object name {self.name!r} is not an identifier")
        for label, value in (("radius", self.radius), ("mass", self.mass)):
            if not (math.isfinite(value) and value > 0.0):
                raise SimulationError(f"object {self.name!r}: {label} must be > 0, got {value!r}")
        if len(self.position) != 3 or not all(math.isfinite(x) for x in self.position):
            raise SimulationError(
                f"object {self.name!r}: position must be 3 finite numbers, got {self.position!r}"
            )
        if len(self.rgb) != 3 or not all(0.0 <= c <= 1.0 for c in self.rgb):
            raise SimulationError(f"object {self.name!r}: rgb must be 3 numbers in [0, 1]")


def sphere(
    name: str, radius: float, color: str, at: tuple[float, float, float], **extra: float
) -> ObjectSpec:
    """An :class:`ObjectSpec` with the colour given by name (``red``, ``green``, ...)."""
    try:
        rgb = named_color(color).rgb
    except KeyError as exc:
        raise SimulationError(str(exc.args[0])) from None
    return ObjectSpec(name, float(radius), rgb, tuple(float(x) for x in at), **extra)  # type: ignore[arg-type]


@dataclass(frozen=True)
class StillSpec:
    """The hand holds the object where it started."""


@dataclass(frozen=True)
class DriftSpec:
    """The hand moves the object smoothly at about ``speed`` (m/s, RMS) within ``within`` (m)."""

    speed: float
    within: float

    def __post_init__(self) -> None:
        for label, value in (("speed", self.speed), ("within", self.within)):
            if not (math.isfinite(value) and value >= 0.0):
                raise SimulationError(f"drift {label} must be >= 0, got {value!r}")


Motion = StillSpec | DriftSpec
