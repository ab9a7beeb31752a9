"""``--fault NAME=VALUE``: faults injected into a run, written with units like the language.

Each fault has a name and a value in the language's notation, checked for its dimension:

    drop_frames=0.2                  fraction of camera frames lost, in [0, 1)
    pixel_noise=2                    px, standard deviation added to each centroid coordinate
    latency=50 ms                    delay of each camera frame, on top of the vision
                                     loop's own 30 ms
    occlusion=5 s..5.5 s             the objects hidden from the cameras in that window
                                     (several windows: 5 s..5.5 s, 8 s..8.2 s)
    actuator_noise=0.02              torque noise on every joint, as a fraction of its effort
                                     limit (standard deviation, redrawn each control tick)
    imu_noise=1                      the IMU's noise as a multiple of its datasheet's (the
                                     robot profile's: attitude error, gyro and accelerometer
                                     noise and biases)
    encoder_noise=0.001 deg          standard deviation of each joint encoder's reading
    push=(0, 0.3, 0) m/s @ 6 s       the base's velocity changed by that much at that time
                                     (a 0.1 s force; "@ 6 s for 200 ms" to set its length)

:func:`parse_faults` turns the strings into :class:`runtime.faults.Faults`; a wrong name,
unit or range raises :class:`FaultError` with the valid choices. What each fault does is
documented in :mod:`runtime.faults`. Importing this module loads no heavy dependency.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from sotlang import ast
from sotlang.errors import SotlangError
from sotlang.parser import parse
from sotlang.units import ANGLE, NUMBER, SPEED, TIME, Dimension, UnitError, parse_unit

if TYPE_CHECKING:
    from runtime.faults import Faults

__all__ = ["FAULT_NAMES", "FaultError", "parse_faults"]


class FaultError(SotlangError, ValueError):
    """A ``--fault`` that is not understood; the message says what was expected."""


def _quantity(name: str, text: str, dim: Dimension, size: int | None = None) -> Any:
    """The SI value of ``text`` (a number or a tuple with a unit), which must have ``dim``."""
    result = parse(f"const _ = {text}", f"--fault {name}")
    stmts = result.module.statements
    if result.diagnostics or len(stmts) != 1 or not isinstance(stmts[0], ast.ConstStmt):
        raise FaultError(f"--fault {name}={text}: not a value (expected {_example(dim, size)})")
    value, got = _literal(name, text, stmts[0].value)
    if not all(math.isfinite(v) for v in (value if isinstance(value, tuple) else (value,))):
        raise FaultError(
            f"--fault {name}={text}: not a finite number (expected {_example(dim, size)})"
        )
    count = len(value) if isinstance(value, tuple) else None
    if got != dim or count != size:
        shown = f"{got.name}" + (f" ×{count}" if count else "")
        raise FaultError(
            f"--fault {name}={text}: expected {_example(dim, size)}, got a {shown or 'number'}"
        )
    return value


def _literal(name: str, text: str, e: ast.Expr) -> tuple[Any, Dimension]:
    match e:
        case ast.Number(value=v, unit=u):
            dim, factor = _unit(name, text, u)
            return v * factor, dim
        case ast.Neg(operand=o):
            v, dim = _literal(name, text, o)
            return (tuple(-x for x in v) if isinstance(v, tuple) else -v), dim
        case ast.Tuple(items=items, unit=u):
            dim, factor = _unit(name, text, u)
            parts = [_literal(name, text, item) for item in items]
            if any(d != NUMBER for _, d in parts):
                raise FaultError(f"--fault {name}={text}: give one unit, after the tuple")
            return tuple(float(v) * factor for v, _ in parts), dim
    raise FaultError(f"--fault {name}={text}: expected a number or a tuple, with its unit")


def _unit(name: str, text: str, u: ast.Unit | None) -> tuple[Dimension, float]:
    if u is None:
        return NUMBER, 1.0
    try:
        return parse_unit(u.text)
    except UnitError as err:
        raise FaultError(f"--fault {name}={text}: unknown unit '{err.atom}'") from None


def _example(dim: Dimension, size: int | None) -> str:
    unit = dim.si_unit
    one = f"a {dim.name}" + (f" in {unit}" if unit else "")
    return f"a tuple of {size} values in {unit}" if size else one


def _windows(name: str, text: str) -> tuple[tuple[float, float], ...]:
    out = []
    for part in text.split(","):
        start, sep, end = part.partition("..")
        if not sep:
            raise FaultError(f"--fault {name}={text}: expected windows like '5 s..5.5 s'")
        a, b = _quantity(name, start, TIME), _quantity(name, end, TIME)
        if not 0.0 <= a < b:
            raise FaultError(f"--fault {name}={text}: a window needs 0 ≤ start < end")
        out.append((a, b))
    return tuple(out)


def _push(name: str, text: str) -> tuple[tuple[float, float, float], float, float]:
    velocity, sep, when = text.partition("@")
    if not sep:
        raise FaultError(f"--fault {name}={text}: expected '(dx, dy, dz) m/s @ TIME'")
    at, _, duration = when.partition(" for ")
    t = _quantity(name, at, TIME)
    length = _quantity(name, duration, TIME) if duration else 0.1
    if t < 0.0 or length <= 0.0:
        raise FaultError(f"--fault {name}={text}: the time must be ≥ 0 s, the length > 0 s")
    return _quantity(name, velocity, SPEED, 3), t, length


def _fraction(name: str, text: str) -> float:
    value = float(_quantity(name, text, NUMBER))
    if not 0.0 <= value < 1.0:
        raise FaultError(f"--fault {name}={text}: expected a fraction in [0, 1)")
    return value


def _non_negative(dim: Dimension) -> Callable[[str, str], float]:
    def parse_one(name: str, text: str) -> float:
        value = float(_quantity(name, text, dim))
        if value < 0.0:
            raise FaultError(f"--fault {name}={text}: expected a value ≥ 0")
        return value

    return parse_one


# fault name -> (the Faults field it sets, its parser)
_FAULTS: dict[str, tuple[str, Callable[[str, str], Any]]] = {
    "drop_frames": ("drop_rate", _fraction),
    "pixel_noise": ("pixel_noise", _non_negative(NUMBER)),
    "latency": ("latency", _non_negative(TIME)),
    "occlusion": ("occlusions", _windows),
    "actuator_noise": ("actuator_noise", _fraction),
    "push": ("pushes", _push),
    "imu_noise": ("imu_noise", _non_negative(NUMBER)),
    "encoder_noise": ("encoder_noise", _non_negative(ANGLE)),
}
FAULT_NAMES = tuple(_FAULTS)


_PHYSICAL = ("push", "actuator_noise")  # forces: only the dynamic mode has them


def parse_faults(faults: Mapping[str, str], mode: str = "dynamic") -> Faults:
    """The runtime's :class:`Faults` from ``{name: value}`` strings (``--fault name=value``),
    for a run in ``mode``."""
    from runtime.faults import Faults, PushFault

    physical = [name for name in _PHYSICAL if name in faults]
    if physical and mode != "dynamic":
        raise FaultError(
            f"--fault {', '.join(physical)} needs --mode dynamic: a {mode} world has no forces"
        )

    fields: dict[str, Any] = {}
    for name, text in faults.items():
        if name not in _FAULTS:
            close = difflib.get_close_matches(name, FAULT_NAMES, n=1, cutoff=0.5)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise FaultError(f"unknown fault '{name}'; faults: {', '.join(FAULT_NAMES)}{hint}")
        field, parser = _FAULTS[name]
        fields[field] = parser(name, text.strip())
    if "pushes" in fields:
        velocity, t, length = fields["pushes"]
        fields["pushes"] = (PushFault(t, velocity, length),)
    return Faults(**fields)
