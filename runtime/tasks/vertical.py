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
# C (3, 3): −R (e_y × ω) = (R·C) ω for any R (columns e_z, 0, −e_x)
_TURN = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
_TURN.setflags(write=False)


def vertical_reference(y_rh: np.ndarray, z_rh: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """y_ref (3,): unit normal of the plane (axis, z_rh), with the sign nearest to y_rh."""
    n = pin.skew(z_rh).dot(axis)  # z_rh × a (np.cross is slow on 3-vectors)
    norm = math.sqrt(float(n.dot(n)))
    if norm < _PARALLEL:
        return np.array(y_rh, dtype=float)
    n /= norm
    return n if float(n.dot(y_rh)) >= 0.0 else -n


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
    _axis_floats: tuple[float, float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        a = as_vector(f"vertical({self.gripper}) axis", self.axis, 3)
        if np.linalg.norm(a) < 1e-12:
            raise TaskError(f"vertical({self.gripper}): axis must be a non-zero vector, got {a}")
        ref = None
        if self.normal is not None:
            ref = as_vector(f"vertical({self.gripper}) normal", self.normal, 3)
        object.__setattr__(self, "_frame", gripper_frame(self.robot, self.gripper))
        object.__setattr__(self, "_axis", a / np.linalg.norm(a))
        object.__setattr__(self, "_axis_floats", tuple(self._axis.tolist()))
        object.__setattr__(self, "_ref", ref)

    @property
    def dim(self) -> int:
        return 3

    def _error(self, R: np.ndarray) -> tuple[np.ndarray, float]:
        """(y_rh − y_ref (3,), w), on floats: at this size numpy's calls cost more than the
        arithmetic (z_rh × a, its norm, the sign of y_ref are a dozen products)."""
        (_, y0, z0), (_, y1, z1), (_, y2, z2) = R.tolist()  # rows: (x, y, z)_rh components
        a0, a1, a2 = self._axis_floats
        n0, n1, n2 = z1 * a2 - z2 * a1, z2 * a0 - z0 * a2, z0 * a1 - z1 * a0  # z_rh × a
        norm = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        w = self._fade(norm)
        if self._ref is not None:
            return R[:, 1] - self._ref, w
        if norm < _PARALLEL:  # y_ref = y_rh
            return np.zeros(3), w
        if n0 * y0 + n1 * y1 + n2 * y2 < 0.0:  # the sign of the normal nearest to y_rh
            norm = -norm
        return np.array([y0 - n0 / norm, y1 - n1 / norm, y2 - n2 / norm]), w

    def _fade(self, norm: float) -> float:
        """w from ‖z_rh × a‖ (the fixed weight if the task has one)."""
        if self.weight is not None:
            return float(self.weight)
        return min(1.0, norm / _FADE) ** 2

    def error(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        e, w = self._error(state.pose(self._frame)[0])
        return e if w == 1.0 else w * e

    def jacobian(self, state: KinematicState, world: TaskWorld) -> np.ndarray:
        return self.evaluate(state, world)[1]

    def evaluate(self, state: KinematicState, world: TaskWorld) -> tuple[np.ndarray, np.ndarray]:
        R = state.pose(self._frame)[0]
        e, w = self._error(R)
        if w == 1.0:  # away from the singularity: 1·x is x, bit for bit (two products fewer)
            return e, self._jacobian(R, state)
        return w * e, w * self._jacobian(R, state)

    def _jacobian(self, R: np.ndarray, state: KinematicState) -> np.ndarray:
        # −[y]× R ω_l = −R (e_y × ω_l) = −R (ω_z, 0, −ω_x) = (R·C) ω_l, C's columns (e_z, 0, −e_x):
        # from the local Jacobian, which the gripper's other tasks already asked for
        w = state.jacobian(self._frame, "local")  # (6, nc)
        return R.dot(_TURN).dot(w[3:])  # (3, nc)

    def frozen(self, state: KinematicState, world: TaskWorld) -> Task:
        R = state.pose(self._frame)[0]
        y_ref = (
            self._ref if self._ref is not None else vertical_reference(R[:, 1], R[:, 2], self._axis)
        )
        return Vertical(
            self.robot, self.gripper, tuple(self._axis), tuple(y_ref), self._error(R)[1]
        )
