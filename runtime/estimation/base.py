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

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from runtime.estimation import base_kernel
from runtime.estimation.estimate import RobotEstimate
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
        if len(self.sides) != 2:  # the kernel's layouts are those of two feet
            raise ValueError(f"robot {profile.name!r}: the base estimator needs two feet")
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
        self._nv = int(model.nv)
        pin.framesForwardKinematics(model, self.data, np.array(q_start, dtype=float))
        # the first anchor is the first foot, where the run starts
        self.anchor = self.sides[0]
        sole = self.data.oMf[self._soles[self.anchor]]
        self._sole_ids = tuple(self._soles[side] for side in self.sides)
        # the kernel's arrays (runtime.estimation.base_kernel's layouts)
        self._state = np.zeros(base_kernel.STATE)
        self._state[1:10] = sole.rotation.ravel()  # ʷR_a, row-major
        self._state[10:13] = sole.translation  # ʷp_a
        self._params = np.zeros(base_kernel.PARAMS)
        self._params[:9] = self._imu.ravel()
        self._params[9:13] = (
            self.spec.anchor_share,
            self.floor,
            _MIN_LOAD * self._weight,
            self.spec.velocity_cutoff,
        )
        self._offsets = np.empty((len(self.sides), 4, 4))  # each force sensor in its sole frame
        for i, side in enumerate(self.sides):
            sensor, sole_frame = model.frames[self._sensors[side]], model.frames[self._soles[side]]
            if sensor.parentJoint != sole_frame.parentJoint:
                raise ValueError(f"the {side} foot's force sensor is not on its sole's link")
            self._offsets[i] = (sole_frame.placement.inverse() * sensor.placement).homogeneous
        self._placements = np.empty((len(self.sides), 4, 4))
        self._wrench = np.empty((len(self.sides), 6))
        self._out = np.empty(base_kernel.OUT)
        # the last update's kernel output (ʷp_b its first 3, ʷR_b its last 9): the start's
        self._base = np.zeros(base_kernel.OUT)
        self._base[:3], self._base[16:25] = start.translation, start.rotation.ravel()
        self.estimate: RobotEstimate | None = None
        self.switches = 0  # anchor changes so far
        base_kernel.prepare_kernel()

    def update(self, readings: SensorReadings) -> RobotEstimate:
        """The estimate at the readings' time (module docstring; the arithmetic is
        :func:`runtime.estimation.base_kernel.kinematic_inertial`'s). Written flat, for the
        kernel's two feet: it runs every control tick."""
        model, data = self.model, self.data
        q = self._q
        encoders = readings.encoders
        q[7:] = encoders.position
        com_b = pin.centerOfMass(model, data, q, False)  # forward kinematics, base at the origin
        soles, place = self._placements, pin.updateFramePlacement
        first, second = self._sole_ids
        soles[0] = place(model, data, first).homogeneous
        soles[1] = place(model, data, second).homogeneous
        feet, (a, b), wrench = readings.feet, self.sides, self._wrench
        wrench[0, :3], wrench[0, 3:] = feet[a].force, feet[a].torque
        wrench[1, :3], wrench[1, 3:] = feet[b].force, feet[b].torque
        out, state, imu = self._out, self._state, readings.imu
        if base_kernel.kinematic_inertial(
            soles, self._offsets, com_b, imu.orientation, wrench, state, self._params,
            readings.t, out,
        ):  # fmt: skip
            self.switches += 1
        self.anchor = anchor = self.sides[int(state[0])]
        self._out = np.empty(base_kernel.OUT)  # the estimate keeps its arrays (views of out)
        self._base = out
        q_est = np.concatenate((out[:7], encoders.position))
        v = np.concatenate((out[13:16], self._imu.dot(imu.angular_velocity), encoders.velocity))
        self.estimate = RobotEstimate(readings.t, q_est, v, out[7:10], out[10:13], anchor)
        return self.estimate

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The base's world pose (ʷR_b (3, 3), ʷp_b (3,) m) at the last update."""
        return self._base[16:25].reshape(3, 3), self._base[:3]

    def frame_pose(self, frame: int | str) -> tuple[np.ndarray, np.ndarray]:
        """World pose (R (3, 3), p (3,) m) of a frame of the model at the last update: its
        placement in the base (the encoders' joints) moved by the estimated base."""
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        M = pin.updateFramePlacement(self.model, self.data, fid)
        R, p = self.base_pose()
        return R.dot(M.rotation), p + R.dot(M.translation)

    def frame_poses(self, frames: Mapping[str, int]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        return {name: self.frame_pose(fid) for name, fid in frames.items()}
