"""--vary: ranges of constants and object positions, units checked, helpful errors."""

from __future__ import annotations

from pathlib import Path

import pytest

import sotlang
from sotlang.sweep.vary import VaryError, resolve_vary, si_text
from sotlang.units import LENGTH, RATE, TIME

FIXTURE = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"


@pytest.fixture(scope="module")
def mission() -> sotlang.CheckedMission:
    return sotlang.load(FIXTURE)  # const wait = 0.5 s; ball at (0.6, -0.2, 1.0) m


def test_a_scalar_constant_range_in_si(mission: sotlang.CheckedMission) -> None:
    v = resolve_vary("wait=300ms..0.6s", mission)
    assert (v.kind, v.target, v.scalar, v.dimension) == ("const", "wait", True, TIME)
    assert v.low == pytest.approx((0.3,)) and v.high == pytest.approx((0.6,))
    assert v.labels() == ("wait",)
    assert v.value((0.4,)) == 0.4


def test_plus_minus_around_the_declared_value(mission: sotlang.CheckedMission) -> None:
    v = resolve_vary("wait=±100ms", mission)
    assert v.low == pytest.approx((0.4,)) and v.high == pytest.approx((0.6,))
    assert resolve_vary("wait=+-0.1s", mission).high == pytest.approx((0.6,))


def test_object_position_componentwise(mission: sotlang.CheckedMission) -> None:
    v = resolve_vary("ball.at=(0.5,-0.3,0.9)m..(70,-10,110)cm", mission)
    assert (v.kind, v.target, v.scalar, v.dimension) == ("object", "ball", False, LENGTH)
    assert v.low == pytest.approx((0.5, -0.3, 0.9)) and v.high == pytest.approx((0.7, -0.1, 1.1))
    assert v.labels() == ("ball.at[x]", "ball.at[y]", "ball.at[z]")


def test_object_shorthand_scalar_and_per_axis(mission: sotlang.CheckedMission) -> None:
    v = resolve_vary("ball.at=±10cm", mission)
    assert v.low == pytest.approx((0.5, -0.3, 0.9)) and v.high == pytest.approx((0.7, -0.1, 1.1))
    w = resolve_vary("ball.at=±(1, 2, 0) cm", mission)
    assert w.low == pytest.approx((0.59, -0.22, 1.0)) and w.high == pytest.approx(
        (0.61, -0.18, 1.0)
    )


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ("wait=0.3..0.6", ["LOW '0.3'", "must be a time", "0.5 s", "found a number"]),
        ("wait=1m..2m", ["must be a time", "found a length"]),
        ("wait=0.6s..0.3s", ["LOW must not exceed HIGH", "0.6 > 0.3 s"]),
        ("wait=±-1s", ["must not be negative"]),
        ("wiat=1s..2s", ["unknown constant 'wiat'", "constants: wait", "ball.at", "'wait'"]),
        ("ball=±1cm", ["unknown constant 'ball'", "did you mean 'ball.at'?"]),
        ("bal.at=±1cm", ["unknown object 'bal'", "did you mean 'ball.at'?"]),
        ("ball.radius=±1cm", ["'radius' cannot be varied", "what can: ball.at"]),
        ("ball.at=(1,2)m..(1,2)m", ["a tuple of 3 lengths", "found a tuple of 2 values"]),
        ("ball.at=1m..2m", ["a tuple of 3 lengths", "found a length"]),
        ("ball.at=±1s", ["or one for every component", "found a time"]),
        ("wait", ["expected NAME=LOW..HIGH or NAME=±DELTA"]),
        ("wait=1s..", ["expected LOW..HIGH or ±DELTA", "e.g. wait="]),
        ("wait=foo..2s", ["'foo' is not a value", "unknown constant 'foo'"]),
        ("wait=(1s..2s", ["is not a value", "never closed"]),
    ],
)
def test_errors_say_what_is_wrong(
    mission: sotlang.CheckedMission, spec: str, words: list[str]
) -> None:
    with pytest.raises(VaryError) as err:
        resolve_vary(spec, mission)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_si_text_round_trips_through_the_checker(mission: sotlang.CheckedMission) -> None:
    """The drawn value reaches the run exactly: repr of the SI float, parsed back as SI."""
    x = 0.1 + 0.2  # 0.30000000000000004: not representable in a few decimals
    text = si_text(x, TIME)
    assert text == "0.30000000000000004 s"
    assert sotlang.load(FIXTURE, overrides={"wait": text}).consts["wait"].value == x
    assert si_text((1.5, -2e-7, 0.0), LENGTH) == "(1.5, -2e-07, 0.0) m"
    assert si_text(3.0, RATE) == "3.0 /s"
