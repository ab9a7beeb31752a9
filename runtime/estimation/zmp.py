"""The ZMP from the soles' force/torque sensors.

Each foot's sensor at world pose (R_s, p_s) reads the floor's force f and torque n about its
origin, in its axes. In the world, f_w = R_s f and the moment about the world origin is
p_s × f_w + R_s n. Summed over the feet (F, N), the ZMP on the floor z = 0 is the point
p = (p_x, p_y, 0) about which the feet's moment has no horizontal part, N − p × F:

    p_x = −N_y / F_z,    p_y = N_x / F_z

(Kajita et al., *Introduction to Humanoid Robotics*, Springer 2014, §3.2: the ZMP from the
force sensors of both feet), the formula the simulation's truth applies to the contact forces
(:func:`runtime.sim.truth.zmp`, which the controller does not import). NaN when the feet carry
nothing (F_z ≤ ``min_load``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = ["zmp_from_wrenches"]

_NAN3 = (math.nan, math.nan, math.nan)


def zmp_from_wrenches(
    wrenches: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    min_load: float = 1e-6,
) -> np.ndarray:
    """The ZMP (3,) m on the floor z = 0 of the feet's ``(R_s (3, 3), p_s (3,), f (3,) N,
    n (3,) N·m)``, each sensor's world pose and reading (see the module docstring)."""
    Nx = Ny = Fz = 0.0
    for R, p, f, n in wrenches:
        fx, fy, fz = R.dot(f).tolist()
        mx, my, _ = R.dot(n).tolist()
        px, py, pz = p.tolist()
        Nx += py * fz - pz * fy + mx
        Ny += pz * fx - px * fz + my
        Fz += fz
    if Fz <= min_load:
        return np.array(_NAN3)
    return np.array([-Ny / Fz, Nx / Fz, 0.0])
