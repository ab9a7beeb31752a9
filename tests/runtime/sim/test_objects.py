"""Scene inputs: objects and their motions are validated plain values."""

import pytest

from runtime.colors import NAMED_COLORS
from runtime.sim.errors import SimulationError
from runtime.sim.objects import DriftSpec, ObjectSpec, sphere


def test_sphere_takes_its_colour_from_the_shared_table():
    ball = sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))
    assert ball.rgb == NAMED_COLORS["red"].rgb
    assert ball.position == (1.4, -0.35, 1.0)
    assert ball.radius == 0.04


def test_unknown_colour_lists_the_colours():
    with pytest.raises(SimulationError, match=r"unknown colour 'pink'.*red"):
        sphere("ball", 0.04, "pink", (1.0, 0.0, 1.0))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"radius": 0.0}, "radius must be > 0"),
        ({"radius": float("nan")}, "radius must be > 0"),
        ({"mass": -1.0}, "mass must be > 0"),
        ({"position": (1.0, 2.0)}, "position must be 3 finite numbers"),
        ({"rgb": (2.0, 0.0, 0.0)}, "rgb must be 3 numbers in"),
        ({"name": "my ball"}, "not an identifier"),
    ],
)
def test_bad_objects_say_what_is_wrong(kwargs, message):
    values = {"name": "ball", "radius": 0.04, "rgb": (1.0, 0.0, 0.0), "position": (1, 0, 1)}
    values.update(kwargs)
    with pytest.raises(SimulationError, match=message):
        ObjectSpec(**values)


def test_drift_rejects_negative_values():
    with pytest.raises(SimulationError, match="speed must be >= 0"):
        DriftSpec(speed=-0.01, within=0.05)
