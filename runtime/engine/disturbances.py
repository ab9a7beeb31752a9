"""The physical faults a run injects into its simulation: :class:`Disturbances`.

A ``push`` fault is a force m·Δv/duration on the base for its duration; ``actuator_noise`` is
a torque on every controlled joint, redrawn each control tick, Gaussian with a standard
deviation of that fraction of the joint's effort limit (:mod:`runtime.faults`). Both act on the
simulated world, never through the robot port: the controller only sees what they do to the
robot's sensors. A replay has no world to push (its recorded stream holds their effects).
"""

from __future__ import annotations

import numpy as np

from runtime.faults import Faults
from runtime.sim.simulation import Simulation

__all__ = ["Disturbances"]


class Disturbances:
    """The pushes and torque noise of ``faults`` on ``sim``, tick by tick; the noise is drawn
    from its own stream (``seed``), apart from every other random draw of the run."""

    def __init__(
        self, sim: Simulation, faults: Faults, effort_limits: np.ndarray, seed: int
    ) -> None:
        self.sim = sim
        self.faults = faults
        self._sigma = faults.actuator_noise * effort_limits  # (nc,) N·m
        self._rng = np.random.default_rng([seed, 0xAC7])

    @staticmethod
    def of(faults: Faults) -> bool:
        """Whether ``faults`` disturb the world at all."""
        return bool(faults.pushes or faults.actuator_noise > 0.0)

    def apply(self, t: float) -> None:
        """This tick's pushes on the base and torque noise on the joints, at ``t`` (s)."""
        faults, sim = self.faults, self.sim
        if faults.pushes:
            force = np.zeros(3)
            for push in faults.pushes:
                if push.t - 1e-9 <= t < push.t + push.duration - 1e-9:
                    force += sim.total_mass * np.asarray(push.velocity) / push.duration
            sim.set_base_force(force)
        if faults.actuator_noise > 0.0:
            sigma = self._sigma
            sim.set_joint_torques(self._rng.normal(0.0, 1.0, sigma.size) * sigma)
