"""What a run drives besides the robot port: the world's truth that is not the controller's.

The controller reaches the robot through its port alone (:mod:`runtime.port`). Three readers
outside the controller need the world itself, and read it through the run's :class:`Backend`:

- the ``oracle`` perception, which is given the objects' true positions as the cameras see them
  (a labelled shortcut for speed, never the default);
- the ``occlusion`` fault, which hides an object where it truly is in the images;
- the judge, which ends a run whose robot fell.

The simulation is such a backend (:class:`runtime.sim.Simulation`); so is a recorded run being
replayed (:class:`runtime.engine.replay.ReplayBackend`), which answers from its recording.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

__all__ = ["Backend"]


class Backend(Protocol):
    """The truth of the world a run is in, for the oracle, the faults and the judge."""

    def object_position(self, name: str) -> np.ndarray:
        """The object's true position (3,) m, now."""
        ...

    def camera_frame(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """The camera's true rotation (3, 3) world <- camera and position (3,) m, now."""
        ...

    def fell(self) -> bool:
        """Whether the robot has fallen."""
        ...
