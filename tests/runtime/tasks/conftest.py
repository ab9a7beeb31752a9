"""Shared fixtures of the task tests: the robot and a world built around a configuration."""

from collections.abc import Callable

import numpy as np
import pytest

from runtime.robots.model import RobotModel, load_robot
from runtime.robots.state import KinematicState
from runtime.tasks import StaticWorld
from runtime.walking import LegReference


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot("talos")


def _world_around(state: KinematicState, seed: int = 0) -> StaticWorld:
    """A ball 1 m in front of the left camera (off-centre), a cube near the right gripper's
    opening, and a leg reference near the current legs."""
    rng = np.random.default_rng(seed)
    cam = state.placement("left")
    ball = cam.translation + cam.rotation @ np.array([0.1, -0.08, 1.0])
    grip = state.placement("right_gripper")
    cube = grip.translation + grip.rotation @ np.array([0.03, -0.02, 0.25])
    legs = state.group_positions("legs")
    ref = LegReference(legs + rng.normal(0, 0.05, 12), rng.normal(0, 0.3, 12), "right", "right")
    return StaticWorld({"ball": ball, "cube": cube}, {"path": ref}, time=0.0)


@pytest.fixture(scope="session")
def world_around() -> Callable[..., StaticWorld]:
    return _world_around
