"""Balance on the robot's estimated state: the capture-point stabiliser under the stack."""

from runtime.balance.stabilizer import (
    DEFAULT_STABILIZER,
    Stabilizer,
    StabilizerGains,
    stabilizer_gains,
)

__all__ = ["DEFAULT_STABILIZER", "Stabilizer", "StabilizerGains", "stabilizer_gains"]
