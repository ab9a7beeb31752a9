"""``--vary NAME=LOW..HIGH``: what a sweep varies, with its units checked against the mission.

``NAME`` is a ``const`` of the mission (a scalar, or a tuple varied componentwise) or
``OBJECT.at``, the start position of a declared object (a length 3-tuple). The range is
written in the language, like ``--set``:

* ``LOW..HIGH``: ``d_max=0.6m..0.7m``, ``ball.at=(1.3,-0.45,0.9)m..(1.5,-0.25,1.1)m``;
* ``±DELTA`` (or ``+-DELTA``): the declared value ± DELTA, DELTA a scalar (every component)
  or a tuple (per component): ``ball.at=±10cm``.

Each bound must have the dimension and tuple size of what it varies (a length for a length),
and LOW ≤ HIGH componentwise. Values are kept in SI. Errors name the mission's constants and
objects, with "did you mean".
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from sotlang import ast
from sotlang.checked import CheckedMission
from sotlang.errors import SotlangError
from sotlang.expressions import Expressions, article
from sotlang.parser import parse
from sotlang.scope import Scope
from sotlang.units import LENGTH, Dimension, UnitError, format_quantity, parse_unit

__all__ = [
    "Number",
    "SweepUsageError",
    "Varied",
    "VaryError",
    "parse_vary",
    "resolve_vary",
    "si_text",
]

Number = float | tuple[float, ...]

_RANGE = re.compile(r"\.\.(?!\.)")  # the last '..' of a run of dots: '1...2' is 1. .. 2
_PLUS_MINUS = ("±", "+-", "+/-")
_ATTRIBUTES = ("at",)  # what an object lets a sweep vary


class SweepUsageError(SotlangError, ValueError):
    """A sweep that cannot start as asked (exit code 2); the message says why."""


class VaryError(SweepUsageError):
    """A ``--vary`` option that cannot be used; the message says why and what would work."""


@dataclass(frozen=True)
class Varied:
    """One varied quantity, resolved: the values are drawn uniformly in [low, high] (SI)."""

    name: str  # as written: "d_max", "ball.at"
    kind: str  # "const" or "object"
    target: str  # the constant's or the object's name
    low: tuple[float, ...]  # one entry per component
    high: tuple[float, ...]
    dimension: Dimension
    scalar: bool  # a scalar constant: runs get a float, not a 1-tuple
    text: str  # the range as given

    @property
    def size(self) -> int:
        return len(self.low)

    def labels(self) -> tuple[str, ...]:
        """One label per component: ``d_max``; ``ball.at[x]``, ``ball.at[y]``, ``ball.at[z]``."""
        if self.scalar:
            return (self.name,)
        axes = "xyz" if self.size == 3 else [str(i) for i in range(self.size)]
        return tuple(f"{self.name}[{a}]" for a in axes)

    def value(self, components: tuple[float, ...]) -> Number:
        return components[0] if self.scalar else components


def parse_vary(spec: str) -> tuple[str, str]:
    """``'ball.at=±10cm'`` -> ``('ball.at', '±10cm')``; VaryError without a ``=``."""
    name, sep, rng = spec.partition("=")
    if not sep or not name.strip() or not rng.strip():
        raise VaryError(
            f"--vary {spec!r}: expected NAME=LOW..HIGH or NAME=±DELTA "
            "(e.g. d_max=0.6m..0.7m, ball.at=±10cm)"
        )
    return name.strip(), rng.strip()


def resolve_vary(spec: str, mission: CheckedMission) -> Varied:
    """Check one ``--vary`` option against ``mission``; VaryError says what is wrong."""
    name, rng = parse_vary(spec)
    kind, target, declared, dim = _target(name, mission)
    size = None if isinstance(declared, float) else len(declared)
    for prefix in _PLUS_MINUS:
        if rng.startswith(prefix):
            delta = _bound(name, "the half-width", rng[len(prefix) :], dim, size, declared, True)
            low, high = _spread(declared, delta, subtract=True), _spread(declared, delta)
            break
    else:
        parts = _RANGE.split(rng, maxsplit=1)
        if len(parts) != 2 or not parts[0].strip() or not parts[1].strip():
            raise VaryError(
                f"--vary {name}: expected LOW..HIGH or ±DELTA, got {rng!r} "
                f"(e.g. {name}={_example(declared, dim)})"
            )
        low = _components(_bound(name, "LOW", parts[0], dim, size, declared, False))
        high = _components(_bound(name, "HIGH", parts[1], dim, size, declared, False))
    bad = [i for i, (a, b) in enumerate(zip(low, high, strict=True)) if a > b]
    if bad:
        where = f" in component {bad[0] + 1}" if size else ""
        raise VaryError(
            f"--vary {name}: LOW must not exceed HIGH, but {low[bad[0]]:g} > {high[bad[0]]:g} "
            f"{dim.si_unit}{where}".rstrip()
        )
    return Varied(name, kind, target, low, high, dim, size is None, rng)


def si_text(value: Number, dim: Dimension) -> str:
    """A value in the language, in SI, exactly (``repr`` round-trips): ``(1.3, -0.4, 1.0) m``."""
    unit = dim.si_unit
    shown = (
        "(" + ", ".join(repr(float(v)) for v in value) + ")"
        if isinstance(value, tuple)
        else repr(float(value))
    )
    return f"{shown} {unit}" if unit else shown


def _target(name: str, mission: CheckedMission) -> tuple[str, str, Number, Dimension]:
    if "." in name:
        obj, _, attr = name.partition(".")
        if obj not in mission.objects:
            raise VaryError(_unknown(f"object '{obj}'", obj, mission))
        if attr not in _ATTRIBUTES:
            raise VaryError(
                f"--vary {name}: an object's '{attr}' cannot be varied; "
                f"what can: {', '.join(f'{obj}.{a}' for a in _ATTRIBUTES)}"
            )
        at = mission.objects[obj].args.get("at")
        if not isinstance(at, tuple):
            raise VaryError(f"--vary {name}: object '{obj}' has no start position")
        return "object", obj, at, LENGTH
    const = mission.consts.get(name)
    if const is None:
        raise VaryError(_unknown(f"constant '{name}'", name, mission))
    try:
        parse_unit(const.dimension.si_unit) if const.dimension.si_unit else None
    except UnitError:
        raise VaryError(
            f"--vary {name}: a constant in {const.dimension.si_unit} cannot be varied "
            "(its unit cannot be written in the language)"
        ) from None
    return "const", name, const.value, const.dimension


def _unknown(what: str, name: str, mission: CheckedMission) -> str:
    consts = list(mission.consts)
    positions = [f"{o}.at" for o in mission.objects]
    listed = (
        f"the mission's constants: {', '.join(consts) or 'none'}; "
        f"its objects' positions: {', '.join(positions) or 'none'}"
    )
    if name in mission.objects:
        match: str | None = f"{name}.at"
    else:
        close = difflib.get_close_matches(name, [*consts, *positions, *mission.objects], 1, 0.6)
        match = close[0] if close else None
        if match in mission.objects:
            match = f"{match}.at"
    hint = f"; did you mean '{match}'?" if match else ""
    return f"--vary names unknown {what}; {listed}{hint}"


def _bound(
    name: str,
    which: str,
    text: str,
    dim: Dimension,
    size: int | None,
    declared: Number,
    delta: bool,
) -> Number:
    value, got_dim, got_size = _evaluate(name, which, text.strip())
    scalar_delta = delta and got_size is None and size is not None
    if got_dim != dim or (got_size != size and not scalar_delta):
        expected = article(dim.name) if size is None else f"a tuple of {size} {dim.name}s"
        found = article(got_dim.name) if got_size is None else f"a tuple of {got_size} values"
        if got_size is not None and got_dim != dim:
            found = f"a tuple of {got_size} {got_dim.name}s"
        also = " (or one for every component)" if delta and size is not None else ""
        raise VaryError(
            f"--vary {name}: {which} {text.strip()!r} must be {expected}{also} like the declared "
            f"{format_quantity(declared, dim)}, found {found}"
        )
    if delta and any(v < 0 for v in _components(value)):
        raise VaryError(f"--vary {name}: the half-width {text.strip()!r} must not be negative")
    return value


def _evaluate(name: str, which: str, text: str) -> tuple[Number, Dimension, int | None]:
    """The SI value of a constant expression written in the language, its dimension and size."""
    result = parse(f"const v = {text}", f"--vary {name}")
    diags = list(result.diagnostics)
    stmts = result.module.statements
    typed = None
    if not diags and len(stmts) == 1 and isinstance(stmts[0], ast.ConstStmt):
        typed = Expressions(Scope(None, frozenset()), diags).check(stmts[0].value)
    value = typed.value if typed is not None else None
    if typed is None or typed.dim is None or not isinstance(value, float | tuple):
        why = diags[0].message if diags else "not a number or a quantity"
        raise VaryError(f"--vary {name}: {which} {text!r} is not a value: {why}")
    return value, typed.dim, typed.size


def _components(value: Number) -> tuple[float, ...]:
    return tuple(float(v) for v in value) if isinstance(value, tuple) else (float(value),)


def _spread(declared: Number, delta: Number, subtract: bool = False) -> tuple[float, ...]:
    base = _components(declared)
    d = _components(delta)
    d = d * len(base) if len(d) == 1 else d
    sign = -1.0 if subtract else 1.0
    return tuple(b + sign * x for b, x in zip(base, d, strict=True))


def _example(declared: Number, dim: Dimension) -> str:
    lo = tuple(round(v * 0.9, 3) for v in _components(declared))
    hi = tuple(round(v * 1.1, 3) for v in _components(declared))
    if isinstance(declared, float):
        return f"{format_quantity(lo[0], dim)}..{format_quantity(hi[0], dim)}".replace(" ", "")
    return f"{format_quantity(lo, dim)}..{format_quantity(hi, dim)}".replace(" ", "")
