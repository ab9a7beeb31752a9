"""Fixtures of the stack tests: the robot and the paper's tasks."""

import pytest

from runtime.robots.model import RobotModel, load_robot


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot("talos")
