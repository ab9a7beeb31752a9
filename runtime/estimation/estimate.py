"""What the controller believes about its own body at one tick: :class:`RobotEstimate`."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["RobotEstimate"]


class RobotEstimate(NamedTuple):
    """The robot's state at ``t`` (s) as the estimator sees it from the sensors alone.

    ``q`` (nq,): the estimated base pose (position m, quaternion x, y, z, w) and the encoders'
    joints; ``v`` (nv,): the base twist (linear, angular, base axes) and the encoders' rates;
    ``com`` (3,) m and ``zmp`` (3,) m (on the floor; NaN when the feet carry nothing) in the
    world; ``anchor``: the foot the base is anchored on. (A named tuple, like the port's
    records: one is built every tick. Its arrays are its own: read, never write.)
    """

    t: float
    q: np.ndarray  # (nq,)
    v: np.ndarray  # (nv,)
    com: np.ndarray  # (3,) m, world
    zmp: np.ndarray  # (3,) m, world floor
    anchor: str
