"""Vertical gripper: ``vertical(gripper, axis)``, e_vert of paper eq. (24)-(25).

The grip frame is ``(x_rh, y_rh, z_rh)`` (z_rh along the opening). The task turns the plane
``P = (x_rh, z_rh)`` into the reference plane ``P_ref = (a, z_rh)``: the plane through the opening
axis that contains the world axis ``a``. The paper writes ``a = x_w``; its world x is read here as
the *vertical* ("regulates the plane P to the vertical"), which is also the only reading that is
defined when the gripper points forward, so the default is our world vertical a = (0, 0, 1). A
plane is regulated through its normal:

    s     = y_rh                          (3,) world axes, unit
    s*    = y_ref = ±(z_rh × a)/‖z_rh × a‖ the normal of P_ref, sign nearest to y_rh
    e     = y_rh − y_ref                  (3,) dimensionless, eq. (24)
    J     = −[y_rh]× · J_ω^world           (3, nc), eq. (25): L_vert = [0₃  −[y_rh]×]

As in the paper, y_ref is a reference: it is re-computed from the current z_rh every tick and held
fixed in J (the frozen-reference Jacobian of :meth:`Task.frozen`). L_vert has 3 rows and rank 2
(rotations about y_rh leave y_rh unchanged). The sign of y_ref is the one closest to y_rh because
a plane's normal is defined up to sign; the paper's eq. (25) differs from ours by the sign
convention of its cross-product matrix.

**Near the singularity.** When the opening axis z_rh comes close to a (a hand pointing down, as
Talos's hangs at half-sitting) the plane (a, z_rh) is ill-defined: y_ref swings round as z_rh
passes by a, and the error with it. The task fades out there: e and J are scaled by

    w = min(1, ‖z_rh × a‖ / sin 30°)²

(1 when the opening axis is more than 30° from a), a weight held fixed in J like y_ref. When z_rh
is parallel to a, w = 0: no error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, TaskError, as_vector, gripper_frame, register
from runtime.tasks.world import TaskWorld

__all__ = ["Vertical", "vertical_reference"]

_PARALLEL = 1e-9
_FADE = 0.5  # sin 30°: below this ‖z_rh × a‖ the task fades out


def vertical_reference(y_rh: np.ndarray, z_rh: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """y_ref (3,): unit normal of the plane (axis, z_rh), with the sign nearest to y_rh."""
    n = pin.skew(z_rh).dot(axis)  # z_rh × a (np.cross is slow on 3-vectors)
    return _reference(y_rh, n, _norm(n))


def _reference(y_rh: np.ndarray, n: np.ndarray, norm: float) -> np.ndarray:
    """:func:`vertical_reference` from n = z_rh × a (3,) and its norm (n is divided in place)."""
    if norm < _PARALLEL:
        return np.array(y_rh, dtype=float)
    n /= norm
    return n if float(n.dot(y_rh)) >= 0.0 else -n


def _norm(v: np.ndarray) -> float:
    """‖v‖ with ``np.linalg.norm``'s arithmetic (√(v·v)), without its call overhead."""
    return math.sqrt(float(v.dot(v)))


@register
@dataclass(frozen=True)
class Vertical(Task):
    kind = "vertical"
    gripper: str
    axis: Any = (0.0, 0.0, 1.0)  # world axis a contained in the reference plane
    normal: Any = None  # a fixed y_ref (3,), world; None: from the current z_rh each tick
    # a fixed fade weight w (the frozen task's); None: from the current z_rh each tick. Not a
    # mission parameter: metadata "internal" keeps it out of the language's signature.
    weight: Any = field(default=None, metadata={"internal": True})
    _frame: str = field(init=False, repr=False, compare=False)
    _axis: np.ndarray = field(init=False, repr=False, compare=False)
    _ref: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        a = as_vector(f"vertical({self.gripper}) axis", self.axis, 3)
        if np.linalg.norm(a) < 1e-12:
            raise TaskError(f"vertical({self.gripper}): axis must be a non-zero vector, got {a}")
        ref = None
        if self.normal is not None:
            ref = as_vector(f"vertical({self.gripper}) normal", self.normal, 3)
        object.__setattr__(self, "_frame", gripper_frame(self.robot, self.gripper))
        object.__setattr__(self, "_axis", a / np.linalg.norm(a))
        object.__setattr__(self, "_ref", ref)

    @property
    def dim(self) -> int:
        return 3

    def _y_ref(self, R: np.ndarray) -> np.ndarray:
        return (
            self._ref if self._ref is not None else vertical_reference(R[:, 1], R[:, 2], self._axis)
        )

    def _weight(self, R: np.ndarray) -> float:
        return self._fade(_norm(pin.skew(R[:, 2]).dot(self._axis)))

    def _fade(self, norm: float) -> float:
        """w from ‖z_rh × a‖ (the fixed weight if the task has one)."""
        if self.weight is not None:
            return float(self.weight)
        return min(1.0, norm / _FADE) ** 2

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        R = state.pose(self._frame)[0]
        return self._weight(R) * (R[:, 1] - self._y_ref(R))

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        R = state.pose(self._frame)[0]
        return self._weight(R) * self._jacobian(R, state)

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        R = state.pose(self._frame)[0]
        y_rh = R[:, 1]
        n = pin.skew(R[:, 2]).dot(self._axis)  # z_rh × a, for both w and y_ref
        norm = _norm(n)
        w = self._fade(norm)
        y_ref = self._ref if self._ref is not None else _reference(y_rh, n, norm)
        if w == 1.0:  # away from the singularity: 1·x is x, bit for bit (two products fewer)
            return y_rh - y_ref, self._jacobian(R, state)
        return w * (y_rh - y_ref), w * self._jacobian(R, state)

    def _jacobian(self, R: np.ndarray, state: KinematicState) -> np.ndarray:
        # −[y]× R ω_l = −R (e_y × ω_l) = −R (ω_z, 0, −ω_x): from the local Jacobian, which the
        # gripper's other tasks already asked for
        w = state.jacobian(self._frame, "local")  # (6, nc)
        return R[:, 2, None] * w[3] - R[:, 0, None] * w[5]  # np.outer's products, fewer calls

    def frozen(self, state: KinematicState, world: TaskWorld) -> Task:
        R = state.pose(self._frame)[0]
        return Vertical(
            self.robot, self.gripper, tuple(self._axis), tuple(self._y_ref(R)), self._weight(R)
        )
