"""Shared, expensive fixtures of the walking tests: the robot and a few precomputed patterns."""

from __future__ import annotations

import pytest

from runtime.robots.model import RobotModel, load_robot
from runtime.walking import WalkingPattern, arc, straight, to


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot("talos")


@pytest.fixture(scope="session")
def straight_pattern(robot: RobotModel) -> WalkingPattern:
    """1 m straight, 0.2 m steps every 0.8 s, second stage on (about 1.5 s to build)."""
    return WalkingPattern(robot, straight(1.0, 0.2, 0.8))


@pytest.fixture(scope="session")
def turning_patterns(robot: RobotModel) -> list[WalkingPattern]:
    """An arc to the left and a walk to a goal behind-right, first stage only."""
    return [
        WalkingPattern(robot, arc(1.0, 1.2, 0.2, 0.8), second_stage=False),
        WalkingPattern(robot, to((0.8, -0.6), -1.2, 0.2, 0.8, turn_radius=0.5), second_stage=False),
    ]
