"""Swing-foot trajectories: lift-off and touch-down at rest, along the foot's track, landing flat.

With σ = (t − t_lift)/(t_land − t_lift) ∈ [0, 1], the quintic time scaling
u = h(σ) = 10σ³ − 15σ⁴ + 6σ⁵ (h′ = h″ = 0 at both ends) and the lift profile
b(σ) = 64σ³(1 − σ)³ (peak 1 at σ = ½; b = b′ = b″ = 0 at both ends)::

    p_xy(t) = track(u) + (1 − u) δ₀ + u δ₁          ψ(t) = ψ_track(u) + (1 − u) δψ₀ + u δψ₁
    p_z(t)  = z₀ + (z₁ − z₀) u + H b(σ)             R(t) = R_z(ψ) exp((1 − u) w₀)

The horizontal path is the foot's *track*: the plan's centre line offset by the foot's lateral
distance, from the arc length where the foot was to the one of its footstep (so that on a turn
the swing foot keeps the step width from the stance foot instead of cutting the chord towards
it; on a straight walk the track is the chord). δ₀, δ₁ and δψ₀, δψ₁ are the (tiny) differences
between the track's ends and the real start and end poses. w₀ = log(R_z(ψ₀)ᵀ R₀) is the start's
tilt (the half-sitting soles roll by 1.7 mrad), blended out so that the sole lands level: flat on
the ground with R₁ = R_z(ψ₁). H (m) is the step height. The foot leaves and reaches the ground
with zero velocity and acceleration; velocities are the exact time derivatives (along a track
with curvature κ and lateral offset d, dp/ds = (1 − κd)·t(s), dψ/ds = κ). Without a track the
horizontal path is the straight chord and R a geodesic from R₀ to R₁.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from runtime.walking.path import Path, wrap_angle
from runtime.walking.plans import TIME_EPS

__all__ = [
    "FootSample",
    "FootTrajectory",
    "SwingFoot",
    "Track",
    "lift_profile",
    "smoothstep5",
]


def smoothstep5(sigma: float) -> tuple[float, float]:
    """h(σ) = 10σ³ − 15σ⁴ + 6σ⁵ on [0, 1] (clamped) and dh/dσ."""
    s = min(max(sigma, 0.0), 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2


def lift_profile(sigma: float) -> tuple[float, float]:
    """b(σ) = 64σ³(1 − σ)³ on [0, 1] (clamped; peak 1 at σ = ½) and db/dσ."""
    s = min(max(sigma, 0.0), 1.0)
    return 64.0 * (s * (1.0 - s)) ** 3, 192.0 * (s * (1.0 - s)) ** 2 * (1.0 - 2.0 * s)


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


@dataclass(frozen=True)
class Track:
    """A foot's track: ``path`` offset by ``lateral`` (m, to the left), from arc length ``s0`` to
    ``s1`` (m) along the path."""

    path: Path
    lateral: float
    s0: float
    s1: float

    def at(self, u: float) -> tuple[np.ndarray, float, np.ndarray, float]:
        """Position (2,), yaw, d(position)/du (2,), d(yaw)/du at u ∈ [0, 1]."""
        x, y, yaw, dx, dy, dyaw = self.at_scalars(u)
        return np.array([x, y]), yaw, np.array([dx, dy]), dyaw

    def at_scalars(self, u: float) -> tuple[float, float, float, float, float, float]:
        """:meth:`at` as floats: x, y, yaw, dx/du, dy/du, d(yaw)/du."""
        ds = self.s1 - self.s0
        pose, kappa = self.path.pose_and_curvature(self.s0 + ds * u)
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        d = self.lateral
        g = (1.0 - kappa * d) * ds
        return pose.x + d * -s, pose.y + d * c, pose.yaw, g * c, g * s, kappa * ds


@dataclass(frozen=True)
class FootSample:
    """A sole's pose and velocity in the world: position (3,) m, rotation (3, 3), linear
    velocity (3,) m/s and angular velocity (3,) rad/s, both in the world frame."""

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class SwingFoot:
    """One swing from sole pose ``start`` to ``end`` between ``t_lift`` and ``t_land`` (s),
    along ``track`` (None: the straight chord)."""

    start: pin.SE3
    end: pin.SE3
    t_lift: float
    t_land: float
    height: float  # m
    track: Track | None = None

    def sample(self, t: float) -> FootSample:
        """Pose and velocity at time t (s); at rest at ``start``/``end`` outside the swing."""
        span = self.t_land - self.t_lift
        sigma = (t - self.t_lift) / span
        u, du = smoothstep5(sigma)
        b, db = lift_profile(sigma)
        rate = 1.0 / span if 0.0 < sigma < 1.0 else 0.0  # dσ/dt
        if self.track is None:
            return self._chord(u, du * rate, b, db * rate)
        p0, p1 = self.start.translation, self.end.translation
        (d0x, d0y), (d1x, d1y), dy0, dy1, tilt = self._track_ends
        ax, ay, yaw, dax, day, dyaw = self.track.at_scalars(u)  # floats: the same arithmetic
        x = ax + (1.0 - u) * d0x + u * d1x  # as on (2,) arrays, per component
        y = ay + (1.0 - u) * d0y + u * d1y
        vx = (dax - d0x + d1x) * du * rate
        vy = (day - d0y + d1y) * du * rate
        psi = yaw + (1.0 - u) * dy0 + u * dy1
        psi_rate = (dyaw - dy0 + dy1) * du * rate
        z = p0[2] + (p1[2] - p0[2]) * u + self.height * b
        vz = (p1[2] - p0[2]) * du * rate + self.height * db * rate
        R = pin.rpy.rpyToMatrix(0.0, 0.0, psi).dot(pin.exp3((1.0 - u) * tilt))
        omega = np.array([0.0, 0.0, psi_rate]) - R.dot(tilt) * du * rate
        return FootSample(np.array([x, y, z]), R, np.array([vx, vy, vz]), omega)

    @cached_property
    def _track_ends(
        self,
    ) -> tuple[tuple[float, float], tuple[float, float], float, float, np.ndarray]:
        """What a swing along its track does not change: the offsets δ₀, δ₁ (2,) and δψ₀, δψ₁
        of the real start and end poses from the track's ends, and the start's tilt w₀ (3,)."""
        assert self.track is not None
        R0, R1 = self.start.rotation, self.end.rotation
        a0, yaw0, _, _ = self.track.at(0.0)
        a1, yaw1, _, _ = self.track.at(1.0)
        d0x, d0y = (self.start.translation[:2] - a0).tolist()
        d1x, d1y = (self.end.translation[:2] - a1).tolist()
        dy0, dy1 = wrap_angle(_yaw(R0) - yaw0), wrap_angle(_yaw(R1) - yaw1)
        tilt = pin.log3(pin.rpy.rpyToMatrix(0.0, 0.0, _yaw(R0)).T @ R0)  # (3,) w₀
        return (d0x, d0y), (d1x, d1y), dy0, dy1, tilt

    @cached_property
    def _chord_rotation(self) -> np.ndarray:
        """w₀₁ = log(R₀ᵀ R₁) (3,), the body-frame rotation vector of the chord's geodesic."""
        return pin.log3(self.start.rotation.T @ self.end.rotation)

    def _chord(self, u: float, du: float, b: float, db: float) -> FootSample:
        p0, p1 = self.start.translation, self.end.translation
        R0 = self.start.rotation
        w01 = self._chord_rotation  # (3,) body-frame rotation vector
        lift = np.array([0.0, 0.0, self.height])
        rot = R0 @ pin.exp3(u * w01)
        return FootSample(
            p0 + (p1 - p0) * u + lift * b,
            rot,
            (p1 - p0) * du + lift * db,
            rot @ (w01 * du),  # world frame (ω_body = u̇ w₀₁ commutes with the exponential)
        )


@dataclass(frozen=True)
class FootTrajectory:
    """One foot over a whole plan: at rest on the ground except during its swings."""

    side: str
    initial: pin.SE3
    swings: tuple[SwingFoot, ...]  # in time order

    def sample(self, t: float) -> FootSample:
        here = self.initial
        for swing in self.swings:
            if t < swing.t_lift:
                break
            if t < swing.t_land:
                return swing.sample(t)
            here = swing.end
        zero = np.zeros(3)
        return FootSample(here.translation.copy(), here.rotation.copy(), zero, zero.copy())

    def in_contact(self, t: float) -> bool:
        return not any(s.t_lift - TIME_EPS <= t < s.t_land - TIME_EPS for s in self.swings)

    def table(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample` and :meth:`in_contact` at every time of ``times`` (T,) (s): position
        (T, 3), rotation (T, 3, 3), twist (T, 6) (linear, angular; world frame) and contact
        (T,) (bool). The same decisions as :meth:`sample`, swing by swing, so that the samples
        at rest are filled a whole interval at a time and only the swings are evaluated one by
        one."""
        T = times.size
        pos, rot, twist = np.empty((T, 3)), np.empty((T, 3, 3)), np.zeros((T, 6))
        undecided = np.ones(T, dtype=bool)
        here = self.initial
        for swing in self.swings:
            rest = undecided & (times < swing.t_lift)
            pos[rest], rot[rest] = here.translation, here.rotation
            undecided &= ~rest
            moving = undecided & (times < swing.t_land)
            for k in np.flatnonzero(moving):
                at = swing.sample(float(times[k]))
                pos[k], rot[k] = at.position, at.rotation
                twist[k, :3], twist[k, 3:] = at.velocity, at.angular_velocity
            undecided &= ~moving
            here = swing.end
        pos[undecided], rot[undecided] = here.translation, here.rotation
        contact = np.ones(T, dtype=bool)
        for swing in self.swings:
            contact &= ~((times >= swing.t_lift - TIME_EPS) & (times < swing.t_land - TIME_EPS))
        return pos, rot, twist, contact
