"""Balance in dynamic mode: CoM (capture-point) feedback and base attitude on the leg references.

The paper's HRP-2 relied on its own stabiliser; this one plays that part for the simulated Talos.
The walking pattern (or standing) plans the CoM for the upper body at its nominal posture; when
the upper body reaches or waves, or the real dynamics depart from the cart-table model, the
measured CoM c departs from that plan c*. With ω = √(g/z_c), the capture-point error

    ξ = (c − c*) + (ċ − ċ*)/ω        (horizontal, world frame)

is fed back into a horizontal displacement of the pelvis relative to the feet (hip strategy)
with proportional and integral action, and the base's roll and pitch error δθ into a small
rotation of the pelvis:

    Δp = −k_p ξ − k_i ∫ξ dt,   Δθ = −a_p δθ − a_i ∫δθ dt     (clamped to max_shift, max_tilt).

The plan c* is the CoM of the reference configuration with the upper body at its nominal posture
(the one given to :meth:`reset`) and the support sole laid flat where it is measured. Moving the
pelvis by (Δp, Δθ) while every foot keeps its world pose changes each leg's joints by

    Δq_leg = J_leg⁻¹ · [−(Δp + Δθ × (p_foot − p_base)); −Δθ],

J_leg (6, 6) the sole's world-aligned Jacobian w.r.t. that leg's joints (damped inverse), so the
swing foot still lands where the plan puts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel

if TYPE_CHECKING:
    from runtime.sim.simulation import Simulation

__all__ = ["DEFAULT_STABILIZER", "Stabilizer", "StabilizerGains"]


@dataclass(frozen=True)
class StabilizerGains:
    """Feedback gains and bounds (see the module docstring)."""

    com_p: float = 0.3  # k_p, m of pelvis shift per m of capture-point error
    com_i: float = 4.0  # k_i, 1/s
    max_shift: float = 0.05  # m
    attitude_p: float = 0.0  # a_p, rad/rad
    attitude_i: float = 0.0  # a_i, 1/s
    max_tilt: float = 0.1  # rad
    damping: float = 1e-4  # of the leg Jacobian's inverse
    velocity_cutoff: float = 10.0  # Hz, low-pass on the measured CoM velocity


DEFAULT_STABILIZER = StabilizerGains()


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
        self.base = robot.frame_id(profile.model.base)
        self.nominal = robot.q_reference.copy()
        self.omega = math.sqrt(9.81 / 0.8)
        self.reset(robot.q_reference)

    def reset(self, q0: np.ndarray) -> None:
        """Nominal posture ``q0`` (nq,); clears the integrators."""
        self.nominal = np.array(q0, dtype=float)
        pin.centerOfMass(self.robot.model, self.data, self.nominal)
        pin.framesForwardKinematics(self.robot.model, self.data, self.nominal)
        sole_z = min(self.data.oMf[f].translation[2] for f in self.soles.values())
        self.omega = math.sqrt(9.81 / max(0.3, float(self.data.com[0][2] - sole_z)))
        self.integral_com = np.zeros(2)
        self.integral_tilt = np.zeros(2)
        self.previous_plan: np.ndarray | None = None
        self.previous_com: np.ndarray | None = None
        self.com_rate = np.zeros(3)
        self.shift = np.zeros(3)
        self.tilt = np.zeros(3)

    def correct(self, sim: Simulation, controlled: np.ndarray) -> np.ndarray:
        """Leg references corrected for balance; the other entries are returned unchanged."""
        g, model, data = self.gains, self.robot.model, self.data
        q_plan = self.nominal.copy()
        for idx in self.legs.values():
            q_plan[self.controlled_q[idx]] = controlled[idx]
        q_plan[:7] = pin.SE3ToXYZQUAT(self._base_on_support(sim, q_plan))
        pin.centerOfMass(model, data, q_plan)
        plan = data.com[0].copy()
        plan_rate = (
            np.zeros(3) if self.previous_plan is None else (plan - self.previous_plan) / self.dt
        )
        self.previous_plan = plan
        R_plan = data.oMi[1].rotation.copy()
        com = sim.com()
        if self.previous_com is not None:  # finite difference over the tick, then low-pass
            alpha = 1.0 - math.exp(-2.0 * math.pi * g.velocity_cutoff * self.dt)
            self.com_rate += alpha * ((com - self.previous_com) / self.dt - self.com_rate)
        self.previous_com = com
        xi = (com - plan)[:2] + (self.com_rate - plan_rate)[:2] / self.omega
        self.integral_com += xi * self.dt
        self.shift[:2] = _clamp(-g.com_p * xi - g.com_i * self.integral_com, g.max_shift)
        tilt_error = pin.log3(R_plan.T @ sim.base_pose.rotation)
        tilt_error = (R_plan @ tilt_error)[:2]  # world roll, pitch
        self.integral_tilt += tilt_error * self.dt
        self.tilt[:2] = _clamp(
            -g.attitude_p * tilt_error - g.attitude_i * self.integral_tilt, g.max_tilt
        )
        return self._apply(q_plan, controlled)

    def _base_on_support(self, sim: Simulation, q_plan: np.ndarray) -> pin.SE3:
        """Base pose that puts the support sole flat (z = 0) where the real one is now."""
        side = sim.support_foot if sim.support == "double" else sim.support
        q = q_plan.copy()
        q[:7] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        pin.framesForwardKinematics(self.robot.model, self.data, q)
        sole_in_base = self.data.oMf[self.soles[side]]
        real = sim.world.frame_pose(self.robot.profile.feet[side].frame)
        yaw = math.atan2(real.rotation[1, 0], real.rotation[0, 0])
        flat = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([*real.translation[:2], 0.0]))
        return flat * sole_in_base.inverse()

    def _apply(self, q_plan: np.ndarray, controlled: np.ndarray) -> np.ndarray:
        if not (self.shift.any() or self.tilt.any()):
            return controlled
        model, data = self.robot.model, self.data
        q_ref = q_plan.copy()
        q_ref[self.controlled_q] = controlled
        pin.computeJointJacobians(model, data, q_ref)
        pin.updateFramePlacements(model, data)
        p_base = data.oMi[1].translation
        out = controlled.copy()
        for side, idx in self.legs.items():
            J = pin.getFrameJacobian(model, data, self.soles[side], pin.LOCAL_WORLD_ALIGNED)
            J_leg = J[:, self.leg_v[side]]  # (6, 6)
            p_foot = data.oMf[self.soles[side]].translation
            wanted = -np.concatenate([self.shift + _cross(self.tilt, p_foot - p_base), self.tilt])
            A = J_leg @ J_leg.T + self.gains.damping * np.eye(6)
            out[idx] = controlled[idx] + J_leg.T @ np.linalg.solve(A, wanted)
        return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _clamp(x: np.ndarray, bound: float) -> np.ndarray:
    n = float(np.linalg.norm(x))
    return x if n <= bound else x * (bound / n)
