"""Whether a gripper holds something, from its own sensors (the paper: "torque sensors detect
that the gripper is closed on the object").

A gripper commanded closed whose fingers have stopped short of the closed position while its
motor pushes them closed is closing on something. With qⱼ the position (rad) of each of the
gripper's joints that a close command moves, q̇ⱼ its change over the last reading period, eⱼ its
motor's effort (N·m) and sⱼ = sign(qⱼ,closed − qⱼ,open) its closing direction, the grip is
**stalled** when

    |q̇ⱼ| ≤ stall_speed for every j,   sⱼ·(qⱼ,closed − qⱼ) > closed_margin for some j,
    maxⱼ sⱼ·eⱼ ≥ effort

(the profile's :class:`~runtime.robots.profile.GraspSpec`): every finger has stopped, one at
least short of closed, and a motor pushes. With one joint (a parallel gripper) it is the
joint's own test. ``holding`` becomes true once the
grip has been stalled for ``settle`` s and false once it has not been for ``settle`` s (the
object slipped out: the fingers close on) or at once when the gripper is commanded open.
``settle`` is the time a grip takes to be *established*, which is longer than the time to see a
stall: a mission's rules move the arm on the rising edge, and a grip reported early (after a
0.05 s stall, with the squeeze still building and the object still held by whoever offers it)
is torn out of the jaws by that motion (tests/runtime/estimation/test_grasp.py replays such a
recorded grip).

**The wrist.** When the profile gives a ``max_load`` and the robot has a force sensor in that
gripper's wrist, the rising edge also waits until the force F it reads, turned into the world's
axes by the robot's own kinematics, is within ``max_load`` of the hand's own weight W (the
links below the sensor, from the robot model): ‖F − W·e_z‖ ≤ max_load, the hand carries the
object and nothing else pushes on it. Fingers that jam the object against the palm while the
person who offers it still holds it stall exactly as a grip does (the motor saturated, the
fingers short of closed), but the arm then pushes on that person's hold: 13–140 N at the wrist
in recorded sweep runs, against the ball's 1 N once the person let go. The paper's hand-over is
a person letting go of a firm grip; the wrist is how the robot feels it. (Against the force at
the close command instead of W, a hand that already pressed on the ball then never read the
hand's own weight again.) Once established, the grip is kept by the stall alone.

*Which* object it holds is decided at the rising edge from the estimate of where the objects
are: the one nearest the grip frame's origin (in the robot's own kinematics), if within
``reach``; none nearer, and the gripper holds nothing the mission knows.

The simulation's contact-based judgement (jaw forces, slip) is the ground truth this is
evaluated against; the controller never sees it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from runtime.port.records import GripperReading
from runtime.robots.profile import GripperSpec
from runtime.tasks.world import UnknownWorldName

__all__ = ["GraspDetector"]


class _Gripper:
    """One gripper's debounced stall state and what it holds."""

    def __init__(self, spec: GripperSpec, weight: float | None) -> None:
        self.spec = spec
        moving = [i for i, j in enumerate(spec.joints) if j.moves]
        # the joints a close command moves (all of them: a slice, no gather each tick)
        self.moving: slice | np.ndarray = (
            slice(None) if len(moving) == len(spec.joints) else np.array(moving, dtype=int)
        )
        closed = np.array([spec.joints[i].closed for i in moving])
        opened = np.array([spec.joints[i].open for i in moving])
        self.direction = np.where(closed > opened, 1.0, -1.0)  # sⱼ
        self.closed = closed  # rad
        self.previous: tuple[float, np.ndarray] | None = None  # (t, q) of the last reading
        self.stalled = False  # the debounced state
        self.since: float | None = None  # when the raw state last differed from it
        self.holds: str | None = None  # the object held
        self.weight = weight  # N: the hand's own weight on its wrist sensor (None: no sensor)
        self.gripping = False  # the grip established: stalled, the wrist not pushed at its edge

    def stall(self, reading: GripperReading, closing: bool) -> bool:
        """Whether ``reading`` shows a stalled grip (module docstring), the speed from the last."""
        g, s = self.spec.grasp, self.direction
        t, q = reading.t, reading.position[self.moving]
        previous, self.previous = self.previous, (t, q)
        if not closing or previous is None or t <= previous[0]:
            return False
        speed = np.abs(q - previous[1]) / (t - previous[0])
        short = s * (self.closed - q) > g.closed_margin
        pushing = float(np.max(s * reading.effort[self.moving])) >= g.effort
        return bool(np.all(speed <= g.stall_speed) and np.any(short) and pushing)

    def pushing(
        self, name: str, reading: GripperReading, wrist: Callable[[str], np.ndarray] | None
    ) -> bool:
        """Whether the wrist's force, turned into the world's axes by the sensor's orientation
        ``wrist(name)``, is more than ``max_load`` from the hand's own weight (never without a
        ``max_load``, a wrist reading, its orientation and the hand's weight)."""
        limit, weight, force = self.spec.grasp.max_load, self.weight, reading.wrist_force
        if limit is None or weight is None or force is None or wrist is None:
            return False
        fx, fy, fz = wrist(name).dot(force).tolist()
        return math.sqrt(fx * fx + fy * fy + (fz - weight) ** 2) > limit

    def debounce(self, t: float, raw: bool, closing: bool) -> bool:
        """The stall state after ``raw`` at ``t`` (s): changed once ``raw`` held for settle."""
        if not closing:
            self.stalled, self.since = False, None
            return False
        if raw == self.stalled:
            self.since = None
            return self.stalled
        if self.since is None:
            self.since = t
        if t - self.since >= self.spec.grasp.settle - 1e-9:
            self.stalled, self.since = raw, None
        return self.stalled


class GraspDetector:
    """``holding(gripper, object)`` of every gripper of the profile and every object, from the
    grippers' readings and the objects' estimates (module docstring)."""

    def __init__(
        self,
        grippers: Mapping[str, GripperSpec],
        objects: Sequence[str],
        hand_weights: Mapping[str, float] | None = None,
    ) -> None:
        """``hand_weights``: gripper -> the weight (N) its wrist force sensor carries when the
        hand holds nothing (the links below the sensor, by the robot model)."""
        weights = hand_weights or {}
        self._grippers = {
            name: _Gripper(spec, weights.get(name)) for name, spec in grippers.items()
        }
        self.objects = tuple(objects)
        # (gripper, object) -> holding now, every pair (read by the rules through the engine)
        self.held: dict[tuple[str, str], bool] = {
            (g, o): False for g in self._grippers for o in self.objects
        }

    def update(
        self,
        readings: Mapping[str, GripperReading],
        commands: Mapping[str, str],
        objects: Callable[[], Mapping[str, np.ndarray]],
        grip: Callable[[str], np.ndarray],
        wrist: Callable[[str], np.ndarray] | None = None,
    ) -> dict[tuple[str, str], bool]:
        """The pairs held after this tick's ``readings`` (gripper -> its reading), given the
        grippers' last ``commands`` ("open"/"close"); at a stall's rising edge, ``objects()``
        gives the objects' estimated positions (3,) m and ``grip(gripper)`` the grip frame's
        origin (3,) m in the world, by the robot's own kinematics (asked then only).
        ``wrist(gripper)`` is the orientation (3, 3) of its wrist force sensor in the world, by
        the same kinematics: the readings are compared in the world's axes, where the hand's
        weight stays put however the hand turns (asked while a stall waits for its grip)."""
        held = self.held
        for name, gripper in self._grippers.items():
            reading = readings[name]
            closing = commands.get(name) == "close"
            if not closing and not gripper.stalled:  # open and holding nothing: the usual tick
                gripper.previous, gripper.since, gripper.holds = (
                    (reading.t, reading.position[gripper.moving]),
                    None,
                    None,
                )
                continue
            raw = gripper.stall(reading, closing)
            stalled = gripper.debounce(reading.t, raw, closing)
            if not stalled:
                gripper.gripping, gripper.holds = False, None
            elif not gripper.gripping and not gripper.pushing(name, reading, wrist):
                # the rising edge (with a wrist: once the hand carries the object alone)
                gripper.gripping = True
                gripper.holds = self._nearest(grip(name), objects(), gripper.spec.grasp.reach)
            for o in self.objects:
                held[name, o] = gripper.holds == o
        return held

    @staticmethod
    def _nearest(grip: np.ndarray, objects: Mapping[str, np.ndarray], reach: float) -> str | None:
        best, gap = None, reach
        gx, gy, gz = grip.tolist()
        for name, p in objects.items():
            px, py, pz = p.tolist()
            d = math.sqrt((px - gx) ** 2 + (py - gy) ** 2 + (pz - gz) ** 2)
            if d <= gap:
                best, gap = name, d
        return best

    def holding(self, gripper: str, obj: str) -> bool:
        """This tick's answer for one pair; an unknown gripper or object names the valid ones."""
        now = self.held.get((gripper, obj))
        if now is None:
            if gripper not in self._grippers:
                known = ", ".join(self._grippers) or "none"
                raise UnknownWorldName(f"unknown gripper {gripper!r}; grippers: {known}")
            known = ", ".join(self.objects) or "none"
            raise UnknownWorldName(f"unknown object {obj!r}; objects: {known}")
        return now
