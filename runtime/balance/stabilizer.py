"""Balance: capture-point feedback on the leg references (hip strategy), on the estimate.

The paper's HRP-2 relied on its own stabiliser; this one plays that part for the simulated Talos.
The walking pattern (or standing) plans the CoM for the upper body at its nominal posture; when
the upper body reaches or waves, or the real dynamics depart from the cart-table model and the
servos yield under load, the measured CoM c departs from that plan c*. With ω = √(g/z_c), the
capture-point (DCM) error

    ξ = (c − c*) + (ċ − ċ*)/ω        (horizontal, world frame)

is fed back into a horizontal displacement of the pelvis relative to the feet, with proportional
and integral action (the integral stops while the shift is at its bound):

    Δp = −k_p ξ − k_i ∫ξ dt,    ‖Δp‖ ≤ max_shift.

Moving the pelvis back accelerates it back, which moves the ZMP forward of the CoM and so pushes
the CoM back (p = c − (z_c/g) c̈); the integral removes the steady offset of an arm held out.

c* is the CoM of the reference legs with the upper body at its nominal posture (the one given
to :meth:`Stabilizer.reset`), standing on the support sole laid flat where it is; ċ* is the
change of c* over the tick on the same sole. ċ is the finite difference of the CoM, low-passed.
The CoM c and the support sole's pose are the caller's: in a run, the base estimator's
(:mod:`runtime.estimation`), from the robot's own sensors; a simulation driven without a
controller (:class:`runtime.sim.Simulation`'s own stabiliser, for tests) gives its truth.

Shifting the pelvis by Δp while every foot keeps its world pose changes each leg's
joints by Δq_leg = J_leg⁻¹ (−Δp, 0), J_leg (6, 6) the sole's world-aligned Jacobian w.r.t. that
leg's joints (damped least squares), so the swing foot still lands where the plan puts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel
from runtime.robots.profile import BalanceSpec, RobotProfile

__all__ = ["DEFAULT_STABILIZER", "Stabilizer", "StabilizerGains", "stabilizer_gains"]

GRAVITY = 9.81  # m/s²


@dataclass(frozen=True)
class StabilizerGains:
    """Feedback gains and bounds (see the module docstring)."""

    # defaults: a profile's without a balance section (runtime.robots.profile.BalanceSpec)
    com_p: float = BalanceSpec.com_p  # k_p, m of pelvis shift per m of capture-point error
    com_i: float = BalanceSpec.com_i  # k_i, 1/s
    max_shift: float = BalanceSpec.max_shift  # m
    velocity_cutoff: float = (
        BalanceSpec.velocity_cutoff
    )  # Hz, low-pass on the measured CoM velocity
    damping: float = 1e-4  # of the leg Jacobian's least-squares inverse


DEFAULT_STABILIZER = StabilizerGains()


def stabilizer_gains(profile: RobotProfile) -> StabilizerGains:
    """The gains of the robot's profile (its ``balance:`` section)."""
    b = profile.balance
    return StabilizerGains(b.com_p, b.com_i, b.max_shift, b.velocity_cutoff)


class Stabilizer:
    """Corrects the leg part of the ``controlled`` references once per control tick."""

    def __init__(self, robot: RobotModel, gains: StabilizerGains, control_dt: float) -> None:
        self.robot = robot
        self.gains = gains
        self.dt = control_dt
        self.data = robot.create_data()
        profile = robot.profile
        controlled = profile.joint_groups["controlled"]
        self.legs = {
            side: np.array([controlled.index(j) for j in profile.joint_groups[f"{side}_leg"]])
            for side in profile.feet
        }
        self.leg_v = {side: robot.group_v(f"{side}_leg") for side in profile.feet}
        self.soles = {side: robot.frame_id(f.frame) for side, f in profile.feet.items()}
        self.controlled_q = np.array([robot.joint(j).idx_q for j in controlled])
        self._damping = gains.damping * np.eye(6)  # of A = J Jᵀ + λI, made once
        self.reset(robot.q_reference)

    def reset(self, q0: np.ndarray) -> None:
        """Nominal posture ``q0`` (nq,); clears the filter and the integral."""
        self.nominal = np.array(q0, dtype=float)
        pin.framesForwardKinematics(self.robot.model, self.data, self.nominal)
        sole_z = min(self.data.oMf[f].translation[2] for f in self.soles.values())
        com = pin.centerOfMass(self.robot.model, self.data, self.nominal)
        self.omega = math.sqrt(GRAVITY / max(0.3, float(com[2] - sole_z)))  # 1/s
        self.integral = np.zeros(2)  # ∫ξ dt, m·s
        self.shift = np.zeros(3)  # Δp, m
        self.com_rate = np.zeros(3)  # low-passed ċ, m/s
        self.xi = np.zeros(2)  # last capture-point error, m
        self.previous_legs: np.ndarray | None = None
        self.previous_com: np.ndarray | None = None

    def correct(
        self, controlled: np.ndarray, com: np.ndarray, side: str, sole: pin.SE3
    ) -> np.ndarray:
        """Leg references (of the ``controlled`` (30,)) corrected for balance, the other entries
        unchanged, with the CoM ``com`` (3,) m and the world pose ``sole`` of the support foot
        ``side`` now."""
        g = self.gains
        anchor = self._anchor(side, sole)
        q_plan, plan = self._plan(controlled, anchor)
        plan_rate = np.zeros(3)
        if self.previous_legs is not None:  # on the same sole: no jump when the support changes
            plan_rate = (plan - self._plan(self.previous_legs, anchor)[1]) / self.dt
        self.previous_legs = controlled.copy()
        if self.previous_com is not None:
            alpha = 1.0 - math.exp(-2.0 * math.pi * g.velocity_cutoff * self.dt)
            self.com_rate += alpha * ((com - self.previous_com) / self.dt - self.com_rate)
        self.previous_com = com
        self.xi = (com - plan)[:2] + (self.com_rate - plan_rate)[:2] / self.omega
        integral = self.integral + self.xi * self.dt
        shift = -g.com_p * self.xi - g.com_i * integral
        norm = float(np.linalg.norm(shift))
        if norm > g.max_shift:  # saturated: clamp and do not integrate (anti-windup)
            shift *= g.max_shift / norm
        else:
            self.integral = integral
        self.shift[:2] = shift
        return self._apply(q_plan, controlled)

    def _anchor(self, side: str, real: pin.SE3) -> tuple[str, pin.SE3]:
        """The support sole and its pose laid flat (z = 0, yaw kept) where it is."""
        yaw = math.atan2(real.rotation[1, 0], real.rotation[0, 0])
        flat = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([*real.translation[:2], 0.0]))
        return side, flat

    def _plan(
        self, controlled: np.ndarray, anchor: tuple[str, pin.SE3]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Nominal configuration with these legs standing on the anchor, and its CoM (3,)."""
        q_plan = self.nominal.copy()
        for idx in self.legs.values():
            q_plan[self.controlled_q[idx]] = controlled[idx]
        q_plan[:7] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        pin.framesForwardKinematics(self.robot.model, self.data, q_plan)
        side, sole = anchor
        q_plan[:7] = pin.SE3ToXYZQUAT(sole * self.data.oMf[self.soles[side]].inverse())
        return q_plan, np.array(pin.centerOfMass(self.robot.model, self.data, q_plan))

    def _apply(self, q_plan: np.ndarray, controlled: np.ndarray) -> np.ndarray:
        model, data = self.robot.model, self.data
        q_ref = q_plan.copy()
        q_ref[self.controlled_q] = controlled
        pin.computeJointJacobians(model, data, q_ref)
        out = controlled.copy()
        wanted = np.concatenate([-self.shift, np.zeros(3)])  # each sole, relative to the pelvis
        for side, idx in self.legs.items():
            J = pin.getFrameJacobian(model, data, self.soles[side], pin.LOCAL_WORLD_ALIGNED)
            J_leg = J[:, self.leg_v[side]]  # (6, 6)
            A = J_leg @ J_leg.T + self._damping
            out[idx] = controlled[idx] + J_leg.T @ np.linalg.solve(A, wanted)
        return out
