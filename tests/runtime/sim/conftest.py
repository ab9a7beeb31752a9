"""Fixtures of the simulation tests; helpers are in ``sim_helpers.py``."""

import sys
from pathlib import Path

import pytest

from runtime.robots.model import RobotModel, load_robot

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import sim_helpers``


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    return load_robot("talos")
