"""Gripper commands and grasp detection.

``close``/``open`` move the gripper joint's reference towards the profile's closed/open position
at the joint's URDF velocity limit (1 rad/s on Talos: about 1 s to close, as in the paper). The
servo's effort limit (1 N·m) then sets how hard the fingers squeeze an object that stops them.

**Holding** (the paper's "torque sensors detect that the gripper is closed on the object"): the
gripper is commanded closed, the object touches finger geometry on *both* sides of the grip frame's
Y = 0 plane (the two jaws) with a total normal force of at least ``min_force`` on each side, and
this has lasted ``settle`` seconds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from runtime.robots.profile import GripperSpec

__all__ = ["GraspCriteria", "GripperDrive", "jaw_forces", "jaw_sides"]

Command = Literal["open", "close"]


@dataclass(frozen=True)
class GraspCriteria:
    min_force: float = 0.5  # N, normal force on each jaw
    settle: float = 0.05  # s the contact must last


class GripperDrive:
    """The reference of one gripper joint, ramped towards the commanded position."""

    def __init__(self, spec: GripperSpec, speed: float) -> None:
        self.spec = spec
        self.speed = speed  # rad/s
        self.command: Command = "open"
        self.reference = spec.open  # rad

    def set(self, command: Command, reference: float | None = None) -> None:
        self.command = command
        if reference is not None:
            self.reference = reference

    @property
    def goal(self) -> float:
        return self.spec.closed if self.command == "close" else self.spec.open

    def advance(self, duration: float) -> float:
        """Move the reference towards the goal for ``duration`` s; returns it (rad)."""
        step = self.speed * duration
        self.reference += float(np.clip(self.goal - self.reference, -step, step))
        return self.reference


def jaw_sides(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    site_id: int,
    bodies: tuple[str, ...],
    contype: int,
) -> dict[int, int]:
    """Geom id -> jaw (+1 or −1: sign of the geom's y in the grip frame) for the gripper's
    contact geoms; ``data`` must hold the kinematics of a reference pose."""
    R = data.site_xmat[site_id].reshape(3, 3)
    origin = data.site_xpos[site_id]
    sides = {}
    for name in bodies:
        body = model.body(name).id
        for g in range(
            model.body_geomadr[body], model.body_geomadr[body] + model.body_geomnum[body]
        ):
            if model.geom_contype[g] & contype:
                y = float((R.T @ (data.geom_xpos[g] - origin))[1])
                sides[g] = 1 if y > 0 else -1
    return sides


def jaw_forces(
    model: mujoco.MjModel, data: mujoco.MjData, sides: Mapping[int, int], object_geom: int
) -> tuple[float, float]:
    """Total normal force (N) of the object on the +Y jaw and on the −Y jaw."""
    total = {1: 0.0, -1: 0.0}
    local = np.zeros(6)
    for i in range(data.ncon):
        g1, g2 = (int(x) for x in data.contact.geom[i])
        other = g2 if g1 == object_geom else g1 if g2 == object_geom else None
        if other is None or other not in sides:
            continue
        mujoco.mj_contactForce(model, data, i, local)
        total[sides[other]] += float(local[0])
    return total[1], total[-1]
