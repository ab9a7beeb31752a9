"""The one interface between the controller and the robot it drives (DESIGN.md §4.2).

The controller sees the robot only through :class:`RobotPort`: each control tick it
:meth:`~RobotPort.read`\\ s the sensors (:class:`~runtime.port.records.SensorReadings`), at the
camera rate it asks for the stereo images of now (:meth:`~RobotPort.capture`), and it
:meth:`~RobotPort.send`\\ s one :class:`~runtime.port.records.RobotCommand`, which the robot
follows for one control period. The MuJoCo simulation implements it in both of its modes
(:class:`runtime.sim.port.SimulationPort`); a recorded run can implement it from its records.
Nothing here says where the robot is: the base, its velocity, the CoM, the cameras' poses and
whether a gripper holds something are the estimator's (:mod:`runtime.estimation`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from runtime.port.records import RobotCommand, SensorReadings

__all__ = ["ImageCapture", "RobotPort"]


@dataclass(frozen=True)
class ImageCapture:
    """The images (camera -> (h, w, 3) uint8 RGB) the cameras took at ``t`` (s); ``images()``
    may render or fetch them later (in a worker), they are those of ``t`` all the same."""

    t: float
    images: Callable[[], Mapping[str, np.ndarray]]


class RobotPort(Protocol):
    """A robot as the controller sees it: sensors in, commands out."""

    def read(self) -> SensorReadings:
        """The latest sample of every proprioceptive sensor."""
        ...

    def capture(self, cameras: Sequence[str]) -> ImageCapture:
        """The images ``cameras`` take now."""
        ...

    def send(self, command: RobotCommand) -> None:
        """Follow ``command`` for one control period (the robot's time moves on by it)."""
        ...
