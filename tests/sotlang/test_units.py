from __future__ import annotations

import math

import pytest

from sotlang.units import (
    ANGLE,
    FREQUENCY,
    LENGTH,
    NUMBER,
    RATE,
    SPEED,
    TIME,
    UnitError,
    format_quantity,
    parse_unit,
)


@pytest.mark.parametrize(
    ("unit", "dim", "factor"),
    [
        ("m", LENGTH, 1.0),
        ("cm", LENGTH, 0.01),
        ("mm", LENGTH, 0.001),
        ("deg", ANGLE, math.pi / 180),
        ("rad", ANGLE, 1.0),
        ("ms", TIME, 0.001),
        ("min", TIME, 60.0),
        ("Hz", FREQUENCY, 1.0),
        ("kHz", FREQUENCY, 1000.0),
        ("/s", RATE, 1.0),
        ("/ms", RATE, 1000.0),
        ("cm/s", SPEED, 0.01),
        ("m/s", SPEED, 1.0),
    ],
)
def test_units_convert_to_si(unit: str, dim: object, factor: float) -> None:
    got_dim, got_factor = parse_unit(unit)
    assert got_dim == dim
    assert got_factor == pytest.approx(factor)


def test_rate_and_frequency_are_different_dimensions() -> None:
    assert RATE != FREQUENCY
    assert RATE.si_unit == "/s" and FREQUENCY.si_unit == "Hz"
    assert (LENGTH / TIME) == SPEED and (LENGTH * LENGTH).name == "quantity in m^2"
    assert NUMBER.name == "number" and (LENGTH / LENGTH) == NUMBER


@pytest.mark.parametrize(
    ("unit", "suggestion"), [("sec", "s"), ("dge", "deg"), ("hz", "Hz"), ("xyz", None)]
)
def test_unknown_units_suggest_the_closest(unit: str, suggestion: str | None) -> None:
    with pytest.raises(UnitError) as err:
        parse_unit(unit)
    assert err.value.atom == unit and err.value.suggestion == suggestion


def test_quantities_show_in_si() -> None:
    assert format_quantity(0.65, LENGTH) == "0.65 m"
    assert format_quantity((1.4, -0.35, 1.0), LENGTH) == "(1.4, -0.35, 1) m"
    assert format_quantity(10.0, RATE) == "10 /s"
    assert format_quantity(0.1, NUMBER) == "0.1"
