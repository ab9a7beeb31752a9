"""The stabiliser a :class:`~runtime.sim.simulation.Simulation` driven without a controller
balances with (tests, benchmarks): :mod:`runtime.balance.stabilizer` fed the simulation's
truth. A run's engine turns it off and balances on the base estimator's state instead."""

from runtime.balance.stabilizer import (
    DEFAULT_STABILIZER,
    Stabilizer,
    StabilizerGains,
    stabilizer_gains,
)

__all__ = ["DEFAULT_STABILIZER", "Stabilizer", "StabilizerGains", "stabilizer_gains"]
