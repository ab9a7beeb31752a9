"""Joint position servos: gains from the profile and the URDF effort limits, gravity feed-forward,
and the reference each physics step.

Every actuated joint gets a MuJoCo position actuator, τ = kp (u − q) − kv q̇, clamped to the
joint's URDF effort limit τ_max (N·m). Gains per servo group, from the robot profile's
``servos:`` (:class:`~runtime.robots.profile.ServoGains`):

- ``kp = τ_max / saturation``: the servo reaches its effort limit at a position error of
  ``saturation`` rad (Talos's legs: 0.005 rad, 60 000 N·m/rad at the 300 N·m knee);
- ``kv`` from ``damping_ratio`` with MuJoCo's ``dampratio`` (kv = 2ζ√(kp·M₀), M₀ the joint-space
  inertia at the model's reference pose, rotor ``armature`` included), integrated implicitly
  (``implicitfast``) so stiff servos are stable at 1 kHz;
- ``armature`` (kg·m²): the reflected rotor inertia of the harmonic drives, which the URDF lacks.

The command each physics step (k of n in a control tick of length T) follows the reference ramp
from the previous target q⁻ to the new one q⁺ with a velocity feed-forward, a clamped integral
and, for the groups with ``gravity_compensation``, the gravity torque g(q) at the measured
configuration:

    r = q⁻ + (k/n)(q⁺ − q⁻),   ṙ = (q⁺ − q⁻)/T (or the caller's q̇*),
    I ← clamp(I + (r − q)·dt, ±I_max),   u = r + (kv/kp)·ṙ + (ki/kp)·I + g(q)/kp,

so that τ = kp (r − q) + kv (ṙ − q̇) + ki·I + g(q), clamped to ±τ_max: a PID servo on the moving
reference (ki = rate·kp, I_max such that ki·I_max = limit·τ_max) with gravity compensation, the
"PD plus gravity" law of Takegaki & Arimoto (1981, "A new feedback method for dynamic control of
manipulators", ASME J. Dyn. Syst. Meas. Control 103(2), 119–125), whose rest point is q = r for
any positive gains: without it the integral (capped at a fraction of τ_max) leaves a raised arm
sagging under its own weight. g(q) is the generalised gravity force of the whole model at the
measured qpos with no velocity and no acceleration (``mj_rne``), i.e. for a joint the torque
that holds every body beyond it still: right for a joint whose far side touches nothing (the
torso, neck and arms), not for a stance leg, which carries the robot through its foot (there the
profile leaves it off). Where g(q) exceeds τ_max the clamp holds, and the joint sags: no servo
of that motor can hold the posture.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from runtime.robots.profile import RobotProfile, ServoGains

__all__ = ["ServoBank", "ServoGains", "add_servos", "profile_gains", "servo_groups"]


def servo_groups(profile: RobotProfile) -> dict[str, tuple[str, ...]]:
    """Servo group -> joints, from the profile (each actuated joint in one group)."""
    return {name: spec.joints for name, spec in profile.servos.items()}


def profile_gains(profile: RobotProfile) -> dict[str, ServoGains]:
    """Servo group -> gains, from the profile."""
    return {name: spec.gains for name, spec in profile.servos.items()}


def add_servos(
    spec: mujoco.MjSpec,
    profile: RobotProfile,
    gains: Mapping[str, ServoGains] | None = None,
) -> tuple[str, ...]:
    """Add a position actuator per joint (named after it); returns the joints in actuator order:
    the ``controlled`` joints, then the grippers'. ``gains`` default to the profile's."""
    gains = profile_gains(profile) if gains is None else gains
    group_of = {j: grp for grp, joints in servo_groups(profile).items() for j in joints}
    order = (
        *profile.joint_groups["controlled"],
        *(j for g in profile.grippers.values() for j in g.joint_names),
    )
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
        gains: Mapping[str, ServoGains] | None = None,
    ) -> None:
        gains = profile_gains(profile) if gains is None else gains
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
        # g(q)/kp of the compensated actuators (s·rad/rad: N·m over N·m/rad), at the measured q
        compensated = np.array([gains[group_of[j]].gravity_compensation for j in joints])
        self.compensated = np.flatnonzero(compensated)  # indices into the actuators
        dofs = np.array([model.joint(j).dofadr[0] for j in joints], dtype=int)
        self._gravity_dofs = dofs[self.compensated]  # (nc_g,) their DoF in qfrc
        self._inverse_kp = 1.0 / kp[self.compensated]  # (nc_g,) rad/(N·m)
        self._model = model
        self._scratch = mujoco.MjData(model) if self.compensated.size else None
        self._gravity = np.zeros(model.nv)  # g(q) (nv,) N·m or N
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
        u = r + self._feed_forward + self.ki_over_kp * self.integral
        if self._scratch is not None:
            u[self.compensated] += self.gravity(data)[self._gravity_dofs] * self._inverse_kp
        data.ctrl[self.actuators] = u

    def gravity(self, data: mujoco.MjData) -> np.ndarray:
        """g(q) (nv,): the generalised gravity force at ``data``'s qpos, q̇ = q̈ = 0 (N·m for a
        hinge), by MuJoCo's recursive Newton–Euler on a scratch copy of the configuration."""
        scratch = self._scratch
        if scratch is None:
            scratch = self._scratch = mujoco.MjData(self._model)
        scratch.qpos[:] = data.qpos
        scratch.qvel[:] = 0.0
        mujoco.mj_kinematics(self._model, scratch)
        mujoco.mj_comPos(self._model, scratch)  # the bodies' inertias about the subtree origin
        mujoco.mj_rne(self._model, scratch, 0, self._gravity)  # bias only: gravity at q̇ = 0
        return self._gravity
