"""Swing-foot trajectories: lift-off and touch-down at rest, the sole landing flat.

With σ = (t − t_lift)/(t_land − t_lift) ∈ [0, 1] and the quintic time scaling
h(σ) = 10σ³ − 15σ⁴ + 6σ⁵ (h, h′, h″ = 0, 0, 0 at σ = 0 and 1, 0 at σ = 1)::

    p(t) = p₀ + (p₁ − p₀) h(σ) + e_z · H · b(σ),      b(σ) = 64 σ³ (1 − σ)³
    R(t) = R₀ exp(h(σ) [ω₀₁]×),                       ω₀₁ = log(R₀ᵀ R₁)

b peaks at 1 for σ = ½, so H (m) is the step height, and b, b′, b″ vanish at both ends: the foot
leaves and reaches the ground with zero velocity and acceleration, and meets it with the landing
orientation R₁ (level: flat on the ground). Velocities are the exact time derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from runtime.walking.plans import TIME_EPS

__all__ = ["FootSample", "FootTrajectory", "SwingFoot", "lift_profile", "smoothstep5"]


def smoothstep5(sigma: float) -> tuple[float, float]:
    """h(σ) = 10σ³ − 15σ⁴ + 6σ⁵ on [0, 1] (clamped) and dh/dσ."""
    s = min(max(sigma, 0.0), 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2


def lift_profile(sigma: float) -> tuple[float, float]:
    """b(σ) = 64σ³(1 − σ)³ on [0, 1] (clamped; peak 1 at σ = ½) and db/dσ."""
    s = min(max(sigma, 0.0), 1.0)
    return 64.0 * (s * (1.0 - s)) ** 3, 192.0 * (s * (1.0 - s)) ** 2 * (1.0 - 2.0 * s)


@dataclass(frozen=True)
class FootSample:
    """A sole's pose and velocity in the world: position (3,) m, rotation (3, 3), linear
    velocity (3,) m/s and angular velocity (3,) rad/s, both in the world frame."""

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class SwingFoot:
    """One swing from sole pose ``start`` to ``end`` between ``t_lift`` and ``t_land`` (s)."""

    start: pin.SE3
    end: pin.SE3
    t_lift: float
    t_land: float
    height: float  # m

    def sample(self, t: float) -> FootSample:
        """Pose and velocity at time t (s); at rest at ``start``/``end`` outside the swing."""
        span = self.t_land - self.t_lift
        sigma = (t - self.t_lift) / span
        h, dh = smoothstep5(sigma)
        b, db = lift_profile(sigma)
        inside = 0.0 < sigma < 1.0
        dsig = 1.0 / span if inside else 0.0
        p0, p1 = self.start.translation, self.end.translation
        R0 = self.start.rotation
        w01 = pin.log3(R0.T @ self.end.rotation)  # (3,) body-frame rotation vector
        pos = p0 + (p1 - p0) * h + np.array([0.0, 0.0, self.height * b])
        vel = ((p1 - p0) * dh + np.array([0.0, 0.0, self.height * db])) * dsig
        rot = R0 @ pin.exp3(h * w01)
        omega = rot @ (w01 * dh * dsig)  # world frame (ω_body = ḣ ω₀₁ commutes with exp)
        return FootSample(pos, rot, vel, omega)


@dataclass(frozen=True)
class FootTrajectory:
    """One foot over a whole plan: at rest on the ground except during its swings."""

    side: str
    initial: pin.SE3
    swings: tuple[SwingFoot, ...]  # in time order

    def sample(self, t: float) -> FootSample:
        here = self.initial
        for swing in self.swings:
            if t < swing.t_lift:
                break
            if t < swing.t_land:
                return swing.sample(t)
            here = swing.end
        zero = np.zeros(3)
        return FootSample(here.translation.copy(), here.rotation.copy(), zero, zero.copy())

    def in_contact(self, t: float) -> bool:
        return not any(s.t_lift - TIME_EPS <= t < s.t_land - TIME_EPS for s in self.swings)
