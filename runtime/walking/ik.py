"""Leg inverse kinematics with the centre of mass as a task (Pinocchio, Newton, warm-started).

The model is the robot with every joint but the 12 leg joints locked at the initial posture
(``pin.buildReducedModel``): configuration q = (base pose, q_leg) (19,), velocity v = (base
twist in the base frame, q̇_leg) (18,). Its centre of mass is the full model's with the upper body
at that posture. Given the sole poses M*_L, M*_R, the CoM c* (3,) and the waist orientation R*
(level, yaw along the path), the IK solves the square system of 18 equations in 18 unknowns::

    r(q) = [ log₆(M*_Lᵀ M_L(q)),  log₆(M*_Rᵀ M_R(q)),  c(q) − c*,  log₃(R*ᵀ R_base(q)) ] = 0
    J(q) = [ Jlog₆ ·  ᴸJ_L,        Jlog₆ · ᴸJ_R,         J_com,      Jlog₃ · [0 I 0] ]

by Newton steps q ← q ⊕ (−J⁻¹ r) (damped when J is near singular, as at a stretched knee),
warm-started from the previous sample. So the waist position is whatever puts the full-model CoM
on the preview CoM: the upper-body mass is accounted for exactly, not by a pendulum. Velocities
solve the same Jacobian for the task velocities at the solution: ᴸJ v = [ᴸν_L, ᴸν_R, ċ*, ᴮω*].
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _dgesv

from runtime.robots.model import RobotModel
from runtime.walking.errors import IKError
from runtime.walking.plans import SIDES, Side

__all__ = ["IKTarget", "LegIK"]


@dataclass(frozen=True)
class IKTarget:
    """Sole poses (world), CoM (3,) (m) and waist rotation (3, 3), with their velocities: sole
    twists (linear, angular) (6,) in the world frame, CoM velocity (3,), waist angular velocity
    (3,) in the world frame."""

    feet: Mapping[Side, pin.SE3]
    com: np.ndarray
    waist: np.ndarray
    feet_velocity: Mapping[Side, np.ndarray]
    com_velocity: np.ndarray
    waist_velocity: np.ndarray


class LegIK:
    """Inverse kinematics of the legs, CoM and waist, upper body locked at ``q0`` (nq,)."""

    def __init__(
        self, robot: RobotModel, q0: np.ndarray, tol: float = 1e-9, max_iter: int = 30
    ) -> None:
        legs = robot.profile.joint_groups["legs"]
        full = robot.model
        locked = [j for j in range(2, full.njoints) if full.names[j] not in legs]
        self.robot, self.tol, self.max_iter = robot, tol, max_iter
        self.model = pin.buildReducedModel(full, locked, np.asarray(q0, dtype=float))
        self.data = self.model.createData()
        self.sole = {s: self.model.getFrameId(robot.profile.feet[s].frame) for s in SIDES}
        jq = {self.model.names[j]: self.model.joints[j] for j in range(2, self.model.njoints)}
        self.leg_q = np.array([jq[n].idx_q for n in legs])  # (12,) profile order in reduced q
        self.leg_v = np.array([jq[n].idx_v for n in legs])  # (12,)
        self.leg_names = tuple(legs)
        lo, hi = full.lowerPositionLimit, full.upperPositionLimit
        full_q = robot.group_q("legs")
        self.lower, self.upper = lo[full_q], hi[full_q]  # (12,)
        self._limits = (self.lower.tolist(), self.upper.tolist())
        self.velocity_limit = full.velocityLimit[robot.group_v("legs")]  # (12,)
        self.full_q_legs = full_q
        self.q0 = np.asarray(q0, dtype=float).copy()
        # Live views into self.data (Pinocchio returns references to its members, updated in
        # place by every kinematics call): sole placements, base placement, CoM (3,).
        self._oMf_sole = tuple(self.data.oMf[self.sole[s]] for s in SIDES)
        self._R_sole = tuple(M.rotation for M in self._oMf_sole)  # (3, 3) each
        self._R_base = self.data.oMi[1].rotation  # (3, 3)
        self._com = self.data.com[0]
        self._J0 = np.zeros((18, self.model.nv))  # (18, 18) the constant part of J
        self._J0[15:18, 3:6] = np.eye(3)

    def reduced(self, q_full: np.ndarray) -> np.ndarray:
        """The reduced configuration (19,) of a full one (nq,)."""
        q = np.empty(self.model.nq)
        q[:7] = q_full[:7]
        q[self.leg_q] = q_full[self.full_q_legs]
        return q

    def full(self, q: np.ndarray) -> np.ndarray:
        """The full configuration (nq,): base and legs from q (19,), the rest from q0."""
        out = self.q0.copy()
        out[:7] = q[:7]
        out[self.full_q_legs] = q[self.leg_q]
        return out

    def solve(
        self, target: IKTarget, guess: np.ndarray, t: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """The configuration q (19,) meeting ``target``, by Newton from ``guess`` (19,), and the
        velocity v (18,) that realises the target's velocities there."""
        q = np.array(guess, dtype=float)
        for _ in range(self.max_iter):
            J = self._jacobian(q)  # (18, 18) local frames; the kinematics are now at q
            r, errors = self._residual(target)
            if _within(r, self.tol):
                self._check_limits(q, t)
                return q, _damped_solve(J, self._task_velocity(target))
            q = pin.integrate(self.model, q, _damped_solve(self._residual_jacobian(J, errors), -r))
        raise IKError(
            f"leg IK did not converge at t = {t:.3f} s: residual {np.max(np.abs(r)):.2e} after "
            f"{self.max_iter} iterations (feet {_fmt(target.feet)}, CoM {np.round(target.com, 4)})",
            t,
        )

    def legs(self, q: np.ndarray) -> np.ndarray:
        """Leg joint angles (12,) of q (19,), or velocities of v (18,), in profile order."""
        return q[self.leg_q] if q.size == self.model.nq else q[self.leg_v]

    def _task_velocity(self, target: IKTarget) -> np.ndarray:
        """[ᴸν_L, ᴸν_R, ċ*, ᴮω*] (18,): the target velocities in the frames of the Jacobian."""
        rhs = np.empty(18)  # .dot here: the BLAS products of @, without matmul's overhead
        for i, side in enumerate(SIDES):
            Rt = self._R_sole[i].T
            nu = target.feet_velocity[side]
            rhs[6 * i : 6 * i + 3] = Rt.dot(nu[:3])
            rhs[6 * i + 3 : 6 * i + 6] = Rt.dot(nu[3:])
        rhs[12:15] = target.com_velocity
        rhs[15:18] = self._R_base.T.dot(target.waist_velocity)
        return rhs

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, q)
        left, right = self.sole["left"], self.sole["right"]
        pin.updateFramePlacement(m, d, left)  # the soles: the only frames used
        pin.updateFramePlacement(m, d, right)
        J = self._J0.copy()
        J[0:6] = pin.getFrameJacobian(m, d, left, pin.LOCAL)
        J[6:12] = pin.getFrameJacobian(m, d, right, pin.LOCAL)
        J[12:15] = pin.jacobianCenterOfMass(m, d, False)
        return J

    def _residual(self, target: IKTarget) -> tuple[np.ndarray, tuple[pin.SE3, pin.SE3, np.ndarray]]:
        """r (18,) at the current kinematics, and the pose errors it is the log of (M*ᵀM per
        sole, R*ᵀR of the waist) for :meth:`_residual_jacobian`."""
        r = np.empty(18)
        left = target.feet["left"].actInv(self._oMf_sole[0])
        right = target.feet["right"].actInv(self._oMf_sole[1])
        r[0:6] = pin.log6(left).vector
        r[6:12] = pin.log6(right).vector
        r[12:15] = self._com - target.com
        dR = target.waist.T.dot(self._R_base)
        r[15:18] = pin.log3(dR)
        return r, (left, right, dR)

    def _residual_jacobian(
        self, J: np.ndarray, errors: tuple[pin.SE3, pin.SE3, np.ndarray]
    ) -> np.ndarray:
        """dr/dv (18, 18) from the local Jacobian J at the current q: Jlog₆ · ᴸJ per sole,
        J_com, Jlog₃ · [0 I 0] for the waist."""
        dM_left, dM_right, dR = errors
        Jr = J.copy()
        Jr[0:6] = pin.Jlog6(dM_left).dot(J[0:6])
        Jr[6:12] = pin.Jlog6(dM_right).dot(J[6:12])
        Jr[15:18] = pin.Jlog3(dR).dot(J[15:18])
        return Jr

    def _check_limits(self, q: np.ndarray, t: float) -> None:
        legs = q[self.leg_q]
        bounds = zip(legs.tolist(), self._limits[0], self._limits[1], strict=True)
        outside = [x < lo or x > hi for x, lo, hi in bounds]  # on floats: 12 comparisons
        if not any(outside):
            return
        i = outside.index(True)
        raise IKError(
            f"leg IK at t = {t:.3f} s puts {self.leg_names[i]} at {legs[i]:.4f} rad, outside "
            f"its limits [{self.lower[i]:.4f}, {self.upper[i]:.4f}]",
            t,
        )


def _within(r: np.ndarray, tol: float) -> bool:
    """max |r_i| < tol, i.e. −tol < r_i < tol for every i (False with a NaN, as the max would
    be): on floats, cheaper than np.abs(r).max() for an (18,) vector, stopping at the first
    component outside."""
    return all(-tol < x < tol for x in r.tolist())


def _damped_solve(J: np.ndarray, rhs: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """J⁻¹ rhs, or the damped least squares Jᵀ(JJᵀ + μ²I)⁻¹ rhs when J is singular.

    LAPACK's dgesv (LU with partial pivoting) directly, as ``np.linalg.solve`` calls it, without
    its re-validation of the arguments, which costs twice the solve of an (18, 18) system. (SciPy
    and NumPy link their own OpenBLAS builds; their dgesv agree to rounding, bit for bit only
    where both take the same kernels for the CPU: see the test.)"""
    _, _, x, info = _dgesv(J, rhs)
    if info == 0:
        return x
    if info < 0:
        raise ValueError(f"dgesv: argument {-info} is invalid (J {J.shape}, rhs {rhs.shape})")
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(J.shape[0]), rhs)


def _fmt(feet: Mapping[Side, pin.SE3]) -> str:
    return ", ".join(f"{s} {np.round(M.translation, 3).tolist()}" for s, M in feet.items())
