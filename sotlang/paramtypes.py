"""Parameter types of the language's signatures, and value ranges.

* :class:`Ref` — a name of one of several namespaces: the robot's ``group``, ``frame``,
  ``gripper``, ``camera``; the mission's ``object``, ``plan``, ``task``; a ``color``.
  The first namespace that has the name wins (``right_gripper`` is a frame and a gripper).
* :class:`Quantity` — a constant of one dimension: a scalar (``size`` None), a tuple of
  ``size`` components (``length3``), or a tuple of any size (``angle[]``, ``size`` -1).
* :class:`OneOf` — the first option that fits (``angle or angle[]``; ``object or length3``).
* :class:`Text` — a string.
* Relative targets (:mod:`sotlang.targets`), options of a :class:`OneOf`: :class:`Offset` (an
  object plus or minus a world offset, ``ball + (0, 0, 10) cm``), :class:`InFrame` (a point of a
  robot frame, ``point((0.3, -0.2, 0) m, in: waist)``) and :class:`Word` (a word of the place,
  ``initial``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sotlang.units import Dimension

__all__ = [
    "ANY_SIZE",
    "REF_KINDS",
    "InFrame",
    "Offset",
    "OneOf",
    "ParamType",
    "Quantity",
    "Range",
    "Ref",
    "Text",
    "Word",
]

#: Namespaces a reference can name, in the order messages list them.
REF_KINDS = ("task", "object", "plan", "group", "frame", "gripper", "camera", "color")

ANY_SIZE = -1


@dataclass(frozen=True)
class Ref:
    kinds: tuple[str, ...]

    @property
    def name(self) -> str:
        return " or ".join(self.kinds)


@dataclass(frozen=True)
class Quantity:
    dim: Dimension
    size: int | None = None  # None: a scalar; n: a tuple of n; ANY_SIZE: a tuple of any size

    @property
    def name(self) -> str:
        base = self.dim.name
        if self.size is None:
            return base
        return f"{base}[]" if self.size == ANY_SIZE else f"{base}{self.size}"

    def fits(self, dim: Dimension, size: int | None) -> bool:
        if dim != self.dim:
            return False
        if self.size is None:
            return size is None
        return size is not None and (self.size == ANY_SIZE or size == self.size)


@dataclass(frozen=True)
class Text:
    @property
    def name(self) -> str:
        return "string"


@dataclass(frozen=True)
class Offset:
    """An object's estimated position plus or minus a constant world offset (a length3)."""

    @property
    def name(self) -> str:
        return "object ± length3"


@dataclass(frozen=True)
class InFrame:
    """A point fixed in a frame of the robot, moving with it: ``point(length3, in: frame)``."""

    @property
    def name(self) -> str:
        return "point(length3, in: frame)"


@dataclass(frozen=True)
class Word:
    """One of a few words that mean a value in this place (``initial``, ``entry``)."""

    words: tuple[str, ...]

    @property
    def name(self) -> str:
        return " or ".join(self.words)


Option = Ref | Quantity | Text | Offset | InFrame | Word


@dataclass(frozen=True)
class OneOf:
    options: tuple[Option, ...]

    @property
    def name(self) -> str:
        return " or ".join(o.name for o in self.options)


ParamType = Ref | Quantity | Text | OneOf


@dataclass(frozen=True)
class Range:
    """Valid values of a scalar parameter (SI): ``low < v`` or ``low <= v``, same for ``high``;
    ``nonzero`` excludes 0 (an angle to turn by)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    nonzero: bool = False

    def contains(self, v: float) -> bool:
        if not math.isfinite(v) or (self.integer and v != int(v)) or (self.nonzero and v == 0):
            return False
        if self.low is not None and (v <= self.low if self.low_open else v < self.low):
            return False
        return not (self.high is not None and (v >= self.high if self.high_open else v > self.high))

    def describe(self, unit: str = "") -> str:
        if self.nonzero:
            bare = Range(self.low, self.high, self.low_open, self.high_open, self.integer)
            text = bare.describe(unit)
            return "nonzero" if text == "any value" else f"{text}, nonzero"
        u = f" {unit}" if unit else ""
        whole = "a whole number " if self.integer else ""
        lo, hi = self.low, self.high
        if lo is not None and hi is not None:
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            return f"{whole}in {left}{lo:g}, {hi:g}{right}{u}".strip()
        if lo is not None:
            return f"{whole}{'greater than' if self.low_open else 'at least'} {lo:g}{u}"
        if hi is not None:
            return f"{whole}{'less than' if self.high_open else 'at most'} {hi:g}{u}"
        return whole.strip() or "any value"
