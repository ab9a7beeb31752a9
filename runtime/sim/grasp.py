"""Gripper commands and grasp detection.

``close``/``open`` move the gripper joint's reference towards the profile's closed/open position
at the joint's URDF velocity limit (1 rad/s on Talos: about 1 s to close, as in the paper). The
servo's effort limit (1 N·m) then sets how hard the fingers squeeze an object that stops them.

**Holding** (the paper's "torque sensors detect that the gripper is closed on the object") is a
debounced state with hysteresis, judged once per control tick by :class:`GraspMonitor`. A grip is
*firm* when

- the gripper is commanded closed;
- the object touches finger geometry of *both* jaws (links on either side of the grip frame's
  Y = 0 plane) with a normal force of at least ``min_force`` on each;
- the object barely moves relative to the gripper: ‖v_o − (v_g + ω_g × (p_o − p_g))‖ below
  ``max_slip`` (v_g, ω_g: the grip frame's twist), and its centre is within ``reach`` of the
  grip frame's origin.

``holding`` becomes true once the grip has been firm for ``settle`` s, and false again only once it
has not been firm for ``loss`` s (a momentary dip of one jaw's force while the arm swings is not a
release) or at once when the gripper is commanded open. The person's hand lets go on that rising
edge, when the grip is already established (:mod:`runtime.sim.dynamic`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from runtime.robots.profile import GripperSpec

__all__ = [
    "GraspCriteria",
    "GraspMonitor",
    "GripperDrive",
    "jaw_forces",
    "jaw_sides",
    "relative_speed",
]

Command = Literal["open", "close"]


@dataclass(frozen=True)
class GraspCriteria:
    """Thresholds of :class:`GraspMonitor` (see the module docstring)."""

    min_force: float = 1.0  # N, normal force on each jaw (the squeeze is ≈ 8-12 N at 1 N·m)
    max_slip: float = 0.03  # m/s, object speed relative to the gripper
    reach: float = 0.08  # m, object centre to grip frame origin
    settle: float = 0.1  # s the grip must be firm before it counts as holding
    loss: float = 0.05  # s the grip must stay lost before holding ends


class GraspMonitor:
    """``holding`` of one gripper and one object, updated once per control tick."""

    def __init__(self, criteria: GraspCriteria) -> None:
        self.criteria = criteria
        self.holding = False
        self._since: float | None = None  # when the current firm (or lost) spell began

    def reset(self) -> None:
        self.holding = False
        self._since = None

    def update(self, t: float, firm: bool, closing: bool = True) -> bool:
        """Feed whether the grip is firm at time ``t`` (s); returns ``holding``."""
        if not closing:
            self.reset()
            return False
        if firm == self.holding:  # nothing is changing
            self._since = None
            return self.holding
        if self._since is None:
            self._since = t
        wait = self.criteria.loss if self.holding else self.criteria.settle
        if t - self._since >= wait - 1e-9:
            self.holding = firm
            self._since = None
        return self.holding

    def firm(self, plus: float, minus: float, slip: float, distance: float) -> bool:
        """Whether jaw forces ``plus``, ``minus`` (N), relative speed ``slip`` (m/s) and
        ``distance`` (m) to the grip frame make a firm grip."""
        c = self.criteria
        return min(plus, minus) >= c.min_force and slip <= c.max_slip and distance <= c.reach


class GripperDrive:
    """The references of a gripper's joints, each ramped towards its commanded position at its
    own speed (rad/s, in the profile's joint order)."""

    def __init__(self, spec: GripperSpec, speeds: list[float]) -> None:
        self.spec = spec
        self.speeds = speeds  # rad/s
        self.command: Command = "open"
        self.goals = [j.open for j in spec.joints]  # rad, where the command drives the joints
        self.references = list(self.goals)  # rad

    def set(self, command: Command, references: list[float] | None = None) -> None:
        self.command = command
        closing = command == "close"
        self.goals = [j.closed if closing else j.open for j in self.spec.joints]
        if references is not None:
            self.references = list(references)

    def advance(self, duration: float) -> list[float]:
        """Move the references towards the goals for ``duration`` s; returns them (rad). One at
        its goal stays (the step would add 0.0): nothing computed."""
        references = self.references
        for i, (reference, goal) in enumerate(zip(references, self.goals, strict=True)):
            if reference != goal:
                step = self.speeds[i] * duration
                references[i] = reference + _clamp(goal - reference, -step, step)
        return references


def _clamp(x: float, lo: float, hi: float) -> float:
    """``float(np.clip(x, lo, hi))`` for a Python float, without numpy's call overhead (10 µs):
    min(max(x, lo), hi) with numpy's tie and NaN rules (x is kept when equal, NaN propagates)."""
    if x != x:  # NaN
        return x
    x = lo if x < lo else x
    return hi if x > hi else x


def jaw_sides(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    site_id: int,
    bodies: tuple[str, ...],
    contype: int,
) -> dict[int, int]:
    """Geom id -> jaw (+1 or −1) for the gripper's contact geoms: the sign of the y of the geom's
    body origin in the grip frame (every link of the linkage stays on its side of the grip
    plane while the gripper is open). ``data`` must hold the kinematics of a reference pose."""
    R = data.site_xmat[site_id].reshape(3, 3)
    origin = data.site_xpos[site_id]
    sides = {}
    for name in bodies:
        body = model.body(name).id
        y = float((R.T @ (data.xpos[body] - origin))[1])
        for g in range(
            model.body_geomadr[body], model.body_geomadr[body] + model.body_geomnum[body]
        ):
            if model.geom_contype[g] & contype:
                sides[g] = 1 if y > 0 else -1
    return sides


def relative_speed(
    model: mujoco.MjModel, data: mujoco.MjData, site_id: int, body_id: int
) -> tuple[float, float]:
    """Speed (m/s) of body ``body_id``'s origin relative to the frame of site ``site_id`` moving
    rigidly with the gripper, and its distance (m) to the site."""
    twist = np.zeros(6)  # (ω, v) of the site, world axes
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site_id, twist, 0)
    body = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, body_id, body, 0)
    r = data.xpos[body_id] - data.site_xpos[site_id]
    relative = body[3:] - (twist[3:] + np.cross(twist[:3], r))
    return float(np.linalg.norm(relative)), float(np.linalg.norm(r))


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
