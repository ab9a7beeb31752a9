"""Random configurations around the reference posture (tests, benchmarks, sweeps)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel

__all__ = ["random_configuration"]


def random_configuration(
    robot: RobotModel, seed: int | np.random.Generator, spread: float = 0.5, tilt: float = 0.2
) -> np.ndarray:
    """q (nq,): the reference posture with every joint moved by up to ±spread/2 of its range.

    Joints stay inside their position limits; the base keeps its position and gets a random
    roll-pitch-yaw of up to ``tilt`` rad (so world and base axes differ in tests).
    """
    rng = np.random.default_rng(seed)
    q = robot.q_reference.copy()
    lo, hi = robot.position_limits
    j = slice(7, robot.nq)
    span = hi[j] - lo[j]
    q[j] = np.clip(q[j] + spread * span * rng.uniform(-0.5, 0.5, span.size), lo[j], hi[j])
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(*rng.uniform(-tilt, tilt, 3))).coeffs()
    return q
