"""Joint position servos: gains from the URDF effort limits, and the reference each physics step.

Every actuated joint gets a MuJoCo position actuator, τ = kp (u − q) − kv q̇, clamped to the
joint's URDF effort limit τ_max (N·m). Gains per joint group (:data:`DEFAULT_GAINS`):

- ``kp = τ_max / saturation``: the servo reaches its effort limit at a position error of
  ``saturation`` rad (0.05 rad for the legs: 6000 N·m/rad at the 300 N·m knee, 3200 at the hips);
- ``kv`` from ``damping_ratio`` with MuJoCo's ``dampratio`` (kv = 2ζ√(kp·M₀), M₀ the joint-space
  inertia at the model's reference pose, rotor ``armature`` included), integrated implicitly
  (``implicitfast``) so stiff servos are stable at 1 kHz;
- ``armature`` (kg·m²): the reflected rotor inertia of the harmonic drives, which the URDF lacks.

The command each physics step (k of n in a control tick of length T) follows the reference ramp
from the previous target q⁻ to the new one q⁺ with a velocity feed-forward and a clamped integral:

    r = q⁻ + (k/n)(q⁺ − q⁻),   ṙ = (q⁺ − q⁻)/T (or the caller's q̇*),
    I ← clamp(I + (r − q)·dt, ±I_max),   u = r + (kv/kp)·ṙ + (ki/kp)·I,

so that τ = kp (r − q) + kv (ṙ − q̇) + ki·I: a PID servo on the moving reference (ki = rate·kp,
I_max such that ki·I_max = limit·τ_max).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from runtime.robots.profile import RobotProfile

__all__ = ["DEFAULT_GAINS", "ServoBank", "ServoGains", "add_servos", "servo_groups"]


@dataclass(frozen=True)
class ServoGains:
    """Gains of one joint group (see the module docstring for the law)."""

    saturation: float  # rad: position error at which kp·error = τ_max
    damping_ratio: float  # ζ of the joint with the rest of the robot held still
    armature: float  # kg·m²: reflected rotor inertia
    integral_rate: float  # 1/s: ki/kp
    integral_limit: float  # fraction of τ_max the integral term may supply


DEFAULT_GAINS: Mapping[str, ServoGains] = {
    "legs": ServoGains(0.005, 1.0, 0.10, 0.0, 0.0),
    "torso": ServoGains(0.05, 1.0, 0.10, 5.0, 0.3),
    "neck": ServoGains(0.10, 1.0, 0.01, 5.0, 0.3),
    "arms": ServoGains(0.10, 1.0, 0.02, 5.0, 0.3),
    "grippers": ServoGains(0.10, 1.0, 0.001, 0.0, 0.0),
}


def servo_groups(profile: RobotProfile) -> dict[str, tuple[str, ...]]:
    """Servo group -> joints. Actuator order: the ``controlled`` joints, then the grippers."""
    g = profile.joint_groups
    return {
        "legs": g["legs"],
        "torso": g["torso"],
        "neck": g["neck"],
        "arms": g["right_arm"] + g["left_arm"],
        "grippers": tuple(spec.joint for spec in profile.grippers.values()),
    }


def add_servos(
    spec: mujoco.MjSpec,
    profile: RobotProfile,
    gains: Mapping[str, ServoGains] = DEFAULT_GAINS,
) -> tuple[str, ...]:
    """Add a position actuator per joint (named after it); returns the joints in actuator order."""
    group_of = {j: grp for grp, joints in servo_groups(profile).items() for j in joints}
    order = (*profile.joint_groups["controlled"], *servo_groups(profile)["grippers"])
    for name in order:
        g = gains[group_of[name]]
        joint = spec.joint(name)
        effort = float(joint.actfrcrange[1])
        joint.armature = g.armature
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=effort / g.saturation, dampratio=g.damping_ratio)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-effort, effort]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    return order


class ServoBank:
    """The servo references of all actuators, advanced once per physics step."""

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str],
        profile: RobotProfile,
        gains: Mapping[str, ServoGains] = DEFAULT_GAINS,
    ) -> None:
        group_of = {j: grp for grp, js in servo_groups(profile).items() for j in js}
        self.actuators = np.array([model.actuator(j).id for j in joints], dtype=int)
        self.qpos = np.array([model.joint(j).qposadr[0] for j in joints], dtype=int)
        kp = model.actuator_gainprm[self.actuators, 0]
        kv = -model.actuator_biasprm[self.actuators, 2]
        effort = model.actuator_forcerange[self.actuators, 1]
        rate = np.array([gains[group_of[j]].integral_rate for j in joints])
        limit = np.array([gains[group_of[j]].integral_limit for j in joints])
        self.kv_over_kp = kv / kp  # (nu,) s
        self.ki_over_kp = rate  # (nu,) 1/s
        self.integral_max = np.where(rate > 0, limit * effort / (np.maximum(rate, 1e-12) * kp), 0.0)
        n = len(joints)
        self.previous = np.zeros(n)  # q⁻ (nu,) rad
        self.target = np.zeros(n)  # q⁺ (nu,) rad
        self.rate = np.zeros(n)  # ṙ (nu,) rad/s
        self.integral = np.zeros(n)  # I (nu,) rad·s
        self._integral_min = -self.integral_max  # (nu,)
        self._ramp = np.zeros(n)  # q⁺ − q⁻ of the current ramp (nu,) rad
        self._feed_forward = np.zeros(n)  # (kv/kp)·ṙ of the current ramp (nu,) rad

    def reset(self, q: np.ndarray) -> None:
        """Hold position ``q`` (nu,) with no motion and an empty integral."""
        self.previous[:] = q
        self.target[:] = q
        self.rate[:] = 0.0
        self.integral[:] = 0.0
        self._ramp[:] = 0.0
        self._feed_forward[:] = 0.0

    def set_target(self, target: np.ndarray, duration: float, rate: np.ndarray | None) -> None:
        """Start a ramp from the current target to ``target`` (nu,) over ``duration`` (s)."""
        self.previous[:] = self.target
        self.target[:] = target
        self.rate[:] = (target - self.previous) / duration if rate is None else rate
        # the parts of the command that stay the same over the ramp, computed once
        np.subtract(self.target, self.previous, out=self._ramp)
        np.multiply(self.kv_over_kp, self.rate, out=self._feed_forward)

    def apply(self, data: mujoco.MjData, fraction: float, dt: float) -> None:
        """Write ``data.ctrl`` for the physics step at ``fraction`` ∈ (0, 1] of the ramp."""
        r = self.previous + fraction * self._ramp
        integral = self.integral + (r - data.qpos[self.qpos]) * dt
        self.integral = np.minimum(np.maximum(integral, self._integral_min), self.integral_max)
        data.ctrl[self.actuators] = r + self._feed_forward + self.ki_over_kp * self.integral
