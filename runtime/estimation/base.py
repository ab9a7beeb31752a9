"""The floating base from the robot's own sensors: leg kinematics anchored at the loaded foot,
fused with the IMU's tilt (a kinematic-inertial observer).

This follows mc_rtc's ``KinematicInertial`` observer (its pose part, ``KinematicInertialPose``,
after Benallegue et al.'s state-observation library) and what HRP-2's stack did: the support
foot is the anchor, flat on a flat floor where it landed, the IMU gives the tilt, and the legs'
joint encoders give the rest. Each tick, with the encoders' joints q_j and the base at the
origin (Pinocchio's forward kinematics), ᵇT_a = (ᵇR_a, ᵇp_a) is the anchor sole in the base
frame and ᵇR_i the IMU's mount; with ʷR_i the IMU's attitude and ʷT_a = (ʷR_a, ʷp_a) the
anchor's world pose:

    R_imu = ʷR_i · ᵇR_iᵀ                 the base's orientation by the IMU (its tilt is right)
    R_kin = ʷR_a · ᵇR_aᵀ                 by the legs (its heading is right)
    ʷR_b  = Rz(ψ(R_kin) − ψ(R_imu))·R_imu   the IMU's tilt with the legs' heading
    ʷp_b  = ʷp_a − ʷR_b · ᵇp_a              the base where the anchor stays put

(:mod:`runtime.estimation.attitude`). The **anchor** is the foot that carries the load, by the
soles' force sensors: it passes to the other foot once that one carries more than
``anchor_share`` (the profile's, above one half) of the feet's vertical load, which happens in
double support with both soles on the floor; the new anchor's world pose is then where the
estimate puts it, lowered onto the floor (z = the floor's height: the floor is flat, at the
height the robot starts on, so the height never drifts). The first anchor is where the run
starts: the world frame is the robot's initial stance (the mission's coordinates are given in
it). Heading and horizontal position drift only as the feet slip, which no proprioceptive
sensor sees.

The base's linear velocity is the change of ʷp_b over the readings' period, low-passed at
``velocity_cutoff`` (first order); its angular velocity is the gyro's, in the base's axes. The
CoM is the model's at (ʷT_b, q_j); the ZMP is the feet's (:mod:`runtime.estimation.zmp`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from runtime.estimation.attitude import heading, rotation_z
from runtime.estimation.estimate import RobotEstimate
from runtime.estimation.zmp import zmp_from_wrenches
from runtime.port.records import SensorReadings
from runtime.robots.model import RobotModel
from runtime.robots.profile import EstimationSpec

__all__ = ["BaseEstimator"]

GRAVITY = 9.81  # m/s²
_MIN_LOAD = 0.05  # of the robot's weight: below it the feet carry nothing (the anchor stays)


class BaseEstimator:
    """The kinematic-inertial base estimator (module docstring) of ``robot``, starting at the
    configuration ``q_start`` (nq,) where the run starts (the world frame)."""

    def __init__(
        self,
        robot: RobotModel,
        q_start: np.ndarray,
        spec: EstimationSpec | None = None,
        floor_height: float = 0.0,
    ) -> None:
        profile = robot.profile
        if profile.sensors is None:
            raise ValueError(f"robot {profile.name!r}: its profile declares no sensors")
        self.robot = robot
        self.spec = spec or profile.estimation
        self.model = model = robot.model
        self.data = robot.create_data()
        self.floor = float(floor_height)
        self.sides = tuple(profile.feet)
        self._soles = {side: robot.frame_id(f.frame) for side, f in profile.feet.items()}
        self._sensors = {
            side: robot.frame_id(f.name) for side, f in profile.sensors.force_torque.items()
        }
        self._weight = float(sum(model.inertias[i].mass for i in range(model.njoints))) * GRAVITY
        imu = model.frames[robot.frame_id(profile.sensors.imu.name)]
        if imu.parentJoint != 1:  # the IMU must ride on the base (the free flyer's body)
            raise ValueError(f"robot {profile.name!r}: its IMU is not on the base link")
        self._imu_t = imu.placement.rotation.T.copy()  # ᵇR_iᵀ (3, 3)
        self._imu = imu.placement.rotation.copy()  # ᵇR_i
        self._q = np.array(q_start, dtype=float)  # (nq,) the base at the origin, joints
        start = pin.XYZQUATToSE3(self._q[:7])
        self._q[:7] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        pin.framesForwardKinematics(model, self.data, np.array(q_start, dtype=float))
        # every foot's world pose at the start; the first anchor is the first foot
        self.anchor = self.sides[0]
        sole = self.data.oMf[self._soles[self.anchor]]
        self._anchor_R = sole.rotation.copy()  # ʷR_a (3, 3)
        self._anchor_p = sole.translation.copy()  # ʷp_a (3,)
        self.R = start.rotation.copy()  # ʷR_b of the last update
        self.p = start.translation.copy()  # ʷp_b
        self.velocity = np.zeros(3)  # low-passed ʷṗ_b, m/s
        self._t: float | None = None  # the last readings' time (s)
        self._previous = self.p  # ʷp_b at the last readings
        self.estimate: RobotEstimate | None = None
        self.switches = 0  # anchor changes so far

    def update(self, readings: SensorReadings) -> RobotEstimate:
        """The estimate at the readings' time (module docstring)."""
        model, data = self.model, self.data
        q = self._q
        q[7:] = readings.encoders.position
        com_b = pin.centerOfMass(model, data, q, False)  # forward kinematics, base at the origin
        x, y, z, w = readings.imu.orientation.tolist()
        R_imu = _quaternion_matrix(x, y, z, w).dot(self._imu_t)  # ʷR_i · ᵇR_iᵀ
        R_b, p_b, anchor = self._pose(R_imu)
        feet = readings.feet
        other = self._other(anchor)
        loads = {side: float(f.force[2]) for side, f in feet.items()}
        total = loads[anchor] + loads[other]
        if total > _MIN_LOAD * self._weight and loads[other] > self.spec.anchor_share * total:
            M = pin.updateFramePlacement(model, data, self._soles[other])
            self._anchor_R = R_b.dot(M.rotation)
            p = p_b + R_b.dot(M.translation)
            p[2] = self.floor
            self._anchor_p = p
            self.anchor = other
            self.switches += 1
            R_b, p_b, anchor = self._pose(R_imu)
        self.R, self.p = R_b, p_b
        t = readings.t
        if self._t is not None and t > self._t:
            dt = t - self._t
            alpha = 1.0 - math.exp(-2.0 * math.pi * self.spec.velocity_cutoff * dt)
            self.velocity = self.velocity + alpha * ((p_b - self._previous) / dt - self.velocity)
        self._t, self._previous = t, p_b
        q_est = q.copy()
        q_est[:3] = p_b
        q_est[3:7] = pin.Quaternion(R_b).coeffs()
        v = np.empty(model.nv)
        v[:3] = R_b.T.dot(self.velocity)
        v[3:6] = self._imu.dot(readings.imu.angular_velocity)
        v[6:] = readings.encoders.velocity
        com = R_b.dot(com_b) + p_b
        zmp = zmp_from_wrenches(
            (*self.frame_pose(self._sensors[side]), feet[side].force, feet[side].torque)
            for side in self.sides
        )
        self.estimate = RobotEstimate(t, q_est, v, com, zmp, anchor)
        return self.estimate

    def _pose(self, R_imu: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
        """(ʷR_b, ʷp_b) from the IMU's orientation of the base and the anchor (docstring)."""
        M = pin.updateFramePlacement(self.model, self.data, self._soles[self.anchor])
        R_a = M.rotation  # ᵇR_a
        R_kin = self._anchor_R.dot(R_a.T)
        R_b = rotation_z(heading(R_kin) - heading(R_imu)).dot(R_imu)
        p_b = self._anchor_p - R_b.dot(M.translation)
        return R_b, p_b, self.anchor

    def _other(self, side: str) -> str:
        a, b = self.sides
        return b if side == a else a

    def frame_pose(self, frame: int | str) -> tuple[np.ndarray, np.ndarray]:
        """World pose (R (3, 3), p (3,) m) of a frame of the model at the last update: its
        placement in the base (the encoders' joints) moved by the estimated base."""
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        M = pin.updateFramePlacement(self.model, self.data, fid)
        return self.R.dot(M.rotation), self.p + self.R.dot(M.translation)

    def frame_poses(self, frames: Mapping[str, int]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        return {name: self.frame_pose(fid) for name, fid in frames.items()}


def _quaternion_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation (3, 3) of the unit quaternion (x, y, z, w)."""
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    return np.array(
        [
            [1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)],
            [2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)],
            [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)],
        ]
    )
