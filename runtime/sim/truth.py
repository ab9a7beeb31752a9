"""Ground truth of a dynamic run: contact forces on the feet, ZMP, centre of mass, falls.

Contact forces come from MuJoCo's constraint solver (``efc_force`` of each contact, elliptic
friction cones), the same quantity a 6-axis force sensor under each ankle would measure. The ZMP
on flat ground z = 0 is the point
where the moment of all foot contact forces f_i (applied at p_i) has no horizontal component:

    p_x = Σ (x_i f_zi − z_i f_xi) / Σ f_zi,    p_y = Σ (y_i f_zi − z_i f_yi) / Σ f_zi,

which is also the centre of pressure of the normal forces (z_i ≈ 0: the penetration depth).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from runtime.robots.profile import BalanceSpec

__all__ = ["FallLimits", "FootContact", "foot_contacts", "has_fallen", "surely_standing", "zmp"]


@dataclass(frozen=True)
class FootContact:
    """Sum of the contact forces on one sole: ``force`` (3,) N in the world, ``cop`` (3,) m.

    ``cop`` is the centre of pressure on the floor (NaN when the foot carries no load).
    """

    force: np.ndarray
    cop: np.ndarray
    moment_sum: np.ndarray  # (3,) Σ p_i × f_i about the world origin, N·m

    @property
    def normal(self) -> float:
        """Vertical load (N)."""
        return float(self.force[2])


def foot_contacts(
    model: mujoco.MjModel, data: mujoco.MjData, sole_geoms: Mapping[str, int]
) -> dict[str, FootContact]:
    """Forces of the floor on each sole geom (side -> :class:`FootContact`).

    A plain loop: a handful of contacts (4 per flat sole) costs less than numpy's call overhead.
    """
    side_of = {int(g): s for s, g in sole_geoms.items()}
    force = {s: [0.0, 0.0, 0.0] for s in sole_geoms}
    moment = {s: [0.0, 0.0, 0.0] for s in sole_geoms}
    pressure = {s: [0.0, 0.0, 0.0] for s in sole_geoms}  # Σ p_i f_zi
    n = data.ncon
    geoms, addresses = data.contact.geom[:n].tolist(), data.contact.efc_address[:n].tolist()
    frames, positions = data.contact.frame[:n].tolist(), data.contact.pos[:n].tolist()
    efc = data.efc_force.tolist()
    for i in range(n):
        g1, g2 = geoms[i]
        side = side_of.get(g1) or side_of.get(g2)
        adr = addresses[i]
        if side is None or adr < 0:
            continue
        # Elliptic cones (the scene's): efc_force holds (normal, tangent 1, tangent 2).
        fn, f1, f2 = efc[adr], efc[adr + 1], efc[adr + 2]
        a = frames[i]  # rows: normal, tangent 1, tangent 2
        sign = -1.0 if g1 in side_of else 1.0  # the force acts on geom2
        f = [sign * (a[k] * fn + a[3 + k] * f1 + a[6 + k] * f2) for k in range(3)]
        p = positions[i]
        acc, mom, pre = force[side], moment[side], pressure[side]
        for k in range(3):
            acc[k] += f[k]
            pre[k] += p[k] * f[2]
        mom[0] += p[1] * f[2] - p[2] * f[1]
        mom[1] += p[2] * f[0] - p[0] * f[2]
        mom[2] += p[0] * f[1] - p[1] * f[0]
    out = {}
    for side in sole_geoms:
        total = np.array(force[side])
        fz = total[2]
        cop = np.array(pressure[side]) / fz if fz > 1e-6 else np.full(3, np.nan)
        out[side] = FootContact(total, cop, np.array(moment[side]))
    return out


def zmp(contacts: Mapping[str, FootContact]) -> np.ndarray:
    """ZMP (3,) on the floor z = 0 from all feet (NaN when nothing touches the floor)."""
    f = sum((c.force for c in contacts.values()), np.zeros(3))
    m = sum((c.moment_sum for c in contacts.values()), np.zeros(3))
    if f[2] <= 1e-6:
        return np.full(3, np.nan)
    # moment about p = (px, py, 0): m − p × f; its x, y parts vanish.
    return np.array([-m[1] / f[2], m[0] / f[2], 0.0])


@dataclass(frozen=True)
class FallLimits:
    """The robot has fallen when its base is lower than ``min_height`` (m) or tilted more than
    ``max_tilt`` (rad) from upright."""

    # defaults: a profile's without a balance section (runtime.robots.profile.BalanceSpec)
    min_height: float = BalanceSpec.fall_height
    max_tilt: float = BalanceSpec.fall_tilt


def has_fallen(base_position: np.ndarray, base_rotation: np.ndarray, limits: FallLimits) -> bool:
    """Whether a base at ``base_position`` (3,) with rotation (3, 3) is out of ``limits``."""
    tilt = math.acos(max(-1.0, min(1.0, float(base_rotation[2, 2]))))
    return bool(base_position[2] < limits.min_height or tilt > limits.max_tilt)


_UPRIGHT_MARGIN = 1e-9  # on cos(tilt): far above the rounding of a unit quaternion's products


def surely_standing(height: float, quaternion: list[float], limits: FallLimits) -> bool:
    """A cheap test that a base at ``height`` (m) with unit ``quaternion`` (w, x, y, z) has not
    fallen: True only where :func:`has_fallen` is False for certain, else False (ask it then).

    The base's up axis has world z-component R₂₂ = w² − x² − y² + z² (the last entry of
    MuJoCo's ``mju_quat2Mat``), and tilt = acos R₂₂ exceeds ``max_tilt`` iff R₂₂ < cos max_tilt;
    the test keeps a margin of 1e-9 on R₂₂ against rounding. The height is the same number
    :func:`has_fallen` compares. No 3 × 3 matrix and no arrays are built (0.6 µs against 6).
    """
    w, x, y, z = quaternion
    up = w * w - x * x - y * y + z * z
    return height >= limits.min_height and up > math.cos(limits.max_tilt) + _UPRIGHT_MARGIN
