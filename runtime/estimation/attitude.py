"""Orientations of the base estimator: a heading, and a tilt merged with another heading.

The **heading** (yaw) of a rotation R is the direction of its x axis seen from above,
ψ = atan2(R₁₀, R₀₀): for R = Rz(ψ)·Ry(θ)·Rx(φ) (roll φ, pitch θ, yaw ψ) it is ψ. The **tilt**
of R is where the vertical is in its axes, Rᵀe_z, the last row of R, which roll and pitch set
and the heading does not: Rz(α)·R has the tilt of R and the heading ψ + α. So the rotation with
the tilt of R₁ and the heading ψ₂ of R₂ is

    merge(R₁, ψ₂) = Rz(ψ₂ − ψ₁)·R₁,

what mc_rtc's kinematic-inertial observer does with the IMU's roll and pitch and the
kinematics' yaw (``mergeRoll1Pitch1WithYaw2``, from the state-observation library of
Benallegue et al.): an IMU observes the tilt from gravity, never the heading, and leg
kinematics anchored on a foot flat on the floor observes the heading.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["heading", "merge_tilt_heading", "rotation_z", "tilt_error"]


def heading(R: np.ndarray) -> float:
    """ψ = atan2(R₁₀, R₀₀) (rad) of a rotation (3, 3)."""
    return math.atan2(float(R[1, 0]), float(R[0, 0]))


def rotation_z(angle: float) -> np.ndarray:
    """Rz(angle) (3, 3)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def merge_tilt_heading(R_tilt: np.ndarray, psi: float) -> np.ndarray:
    """The rotation (3, 3) with the tilt of ``R_tilt`` (3, 3) and the heading ``psi`` (rad):
    Rz(ψ − ψ₁)·R₁ (module docstring)."""
    return rotation_z(psi - heading(R_tilt)).dot(R_tilt)


def tilt_error(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """The angle (rad) between the vertical seen in the axes of R_a and of R_b (3, 3): between
    their last rows, what a heading error does not change."""
    c = float(np.dot(R_a[2], R_b[2]))
    return math.acos(max(-1.0, min(1.0, c)))
