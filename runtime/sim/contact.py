"""The contact model between the grippers and the objects they grasp.

MuJoCo's contacts are soft: a constraint's force follows a reference acceleration
a_ref = −b·v − k·r (b = 2/(d_max·τ), k = 1/(d_max²·τ²·ζ²), with τ, ζ = ``solref`` and the
impedance d ∈ (0, 1) from ``solimp``), mixed with the unconstrained motion in the ratio d : 1 − d.
Friction has no position term, so a tangential load that stays below μ·N does not stick: it makes
the contact *creep* at about

    v ≈ (1 − d)/d · a_load / b                                  (m/s)

(a_load: the acceleration the load would give the object alone). With MuJoCo's defaults
(τ = 0.02 s, d = 0.95) a 0.1 kg ball loaded by 2 N (its weight and 10 m/s² of hand acceleration)
creeps out of the fingers at 0.8-45 mm/s, depending on where they hold it: measured, the ball left
a tip pinch in under 3 s of arm motion. A rubber ball between rubber-padded fingers does not slip
below μ·N, so the grip contacts get

- ``solref`` τ = 2 ms (2 physics steps at 1 kHz: the stiffest MuJoCo keeps stable), ζ = 1: a
  stiff, critically damped contact, 10× the default b; it also cut the slow outward ratchet of a
  ball under 1 m/s arm swings from ≈ 1 mm/s (τ = 5 ms) to ≈ 0.3 mm/s;
- ``solimp`` d from 0.99 to 0.999 within 1 mm of penetration: 1 − d is 5-50× smaller;
- ``impratio`` 10: friction rows 10× stiffer than normal rows (the elliptic-cone option MuJoCo
  documents "to prevent slip" without raising μ). It is a global option: the soles creep less too.

Together they take the creep under that 2 N load to ≤ 0.06 mm/s (measured, ball at the tips or
deep in the hand). Sliding friction μ = 1 (rubber on
rubber); the torsional (m) and rolling (m) coefficients of condim 6 stand for the contact patch of
a soft ball (a few mm across) resisting spin and rolling.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

__all__ = ["DEFAULT_GRIP_CONTACT", "GripContact"]


@dataclass(frozen=True)
class GripContact:
    """Contact parameters of the gripper geoms and the objects (see the module docstring)."""

    friction: float = 1.0  # sliding coefficient of the finger pads
    torsional: float = 0.005  # m: spin resistance, μ_t·N N·m
    rolling: float = 0.0005  # m: rolling resistance, μ_r·N N·m
    condim: int = 6  # sliding, spin and rolling friction
    solref: tuple[float, float] = (0.002, 1.0)  # s, damping ratio
    solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.001, 0.5, 2.0)
    impratio: float = 10.0  # friction-to-normal impedance ratio (global option)

    def apply(self, geom: mujoco.MjsGeom, friction: float | None = None) -> None:
        """Give ``geom`` this contact model (``friction``: its own sliding coefficient)."""
        mu = self.friction if friction is None else friction
        geom.friction = [mu, self.torsional, self.rolling]
        geom.condim = self.condim
        geom.solref = list(self.solref)
        geom.solimp = list(self.solimp)


DEFAULT_GRIP_CONTACT = GripContact()
