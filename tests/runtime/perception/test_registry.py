"""Perceptions by name."""

import pytest

from runtime.perception import (
    PERCEPTIONS,
    CameraPerception,
    ObjectSpec,
    OraclePerception,
    PerceptionError,
    available_perceptions,
    make_perception,
)

BALL = [ObjectSpec("ball", "red", 0.04)]


def test_names_and_kinds():
    assert available_perceptions() == ("camera", "oracle")
    assert PERCEPTIONS["camera"] is CameraPerception
    assert isinstance(make_perception("oracle", BALL), OraclePerception)
    for name in available_perceptions():
        assert make_perception(name, BALL).kind == name


def test_unknown_name_lists_the_choices():
    with pytest.raises(
        PerceptionError, match=r"unknown perception 'lidar'; choices: camera, oracle"
    ):
        make_perception("lidar", BALL)


def test_unknown_option_is_a_perception_error():
    with pytest.raises(PerceptionError, match=r"perception 'oracle'.*segmentation"):
        make_perception("oracle", BALL, segmentation=None)
