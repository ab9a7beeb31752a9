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

__all__ = ["FallLimits", "FootContact", "foot_contacts", "has_fallen", "zmp"]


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
    """Forces of the floor on each sole geom (side -> :class:`FootContact`)."""
    ncon = data.ncon
    geoms = data.contact.geom[:ncon]  # (ncon, 2)
    out = {}
    for side, geom in sole_geoms.items():
        rows = np.flatnonzero((geoms == geom).any(axis=1) & (data.contact.efc_address[:ncon] >= 0))
        # Elliptic cones (the scene's): efc_force holds (normal, tangent 1, tangent 2) per contact.
        adr = data.contact.efc_address[rows]
        local = data.efc_force[adr[:, None] + np.arange(3)]  # (k, 3) in each contact frame
        frames = data.contact.frame[rows].reshape(-1, 3, 3)  # rows of each: the frame's axes
        sign = np.where(geoms[rows, 0] == geom, -1.0, 1.0)  # the force acts on geom2
        forces = sign[:, None] * np.einsum("kij,ki->kj", frames, local)  # (k, 3) world
        points = data.contact.pos[rows]  # (k, 3)
        force = forces.sum(axis=0)
        moment = _cross(points, forces).sum(axis=0)
        fz = force[2]
        cop = (points * forces[:, 2:3]).sum(axis=0) / fz if fz > 1e-6 else np.full(3, np.nan)
        out[side] = FootContact(force, cop, moment)
    return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k, 3) arrays (np.cross is slow on small arrays)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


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

    min_height: float = 0.6
    max_tilt: float = math.radians(35.0)


def has_fallen(base_position: np.ndarray, base_rotation: np.ndarray, limits: FallLimits) -> bool:
    """Whether a base at ``base_position`` (3,) with rotation (3, 3) is out of ``limits``."""
    tilt = math.acos(max(-1.0, min(1.0, float(base_rotation[2, 2]))))
    return bool(base_position[2] < limits.min_height or tilt > limits.max_tilt)
