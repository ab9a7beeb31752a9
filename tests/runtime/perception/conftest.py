"""Fixtures of the perception tests; the rendered world is in ``perception_scene.py``."""

import sys
from collections.abc import Iterator
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import perception_scene``

import pytest
from perception_scene import Ball, StereoScene


@pytest.fixture(scope="module")
def red_scene() -> Iterator[StereoScene]:
    """A red 4 cm ball (the mission's), a green one parked out of view, and an occluder."""
    scene = StereoScene(
        [
            Ball("ball", "red", 0.04, (1.4, 0.0, 1.0)),
            Ball("other", "green", 0.04, (0.0, 5.0, -3.0)),
        ],
        occluder=True,
    )
    yield scene
    scene.close()
