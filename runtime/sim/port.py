"""The simulation as the robot the controller drives: :class:`runtime.port.RobotPort`.

:class:`SimulationPort` reads the robot's sensors and applies its commands; it never says where
the robot is. Its readings, by mode:

- **dynamic**: MuJoCo's sensor elements (:mod:`runtime.sim.sensors`): ``sensordata`` as the last
  physics step computed it (stamped with that step's start, one physics step before the
  simulation's clock). The force/torque sensors read the ankle's force on the sole body; the
  floor's wrench on the foot is its opposite. A wrist's force sensor reads the arm's force on the
  hand as MuJoCo gives it.
- **kinematic**: the kinematic world has no dynamics, so its sensors report what a robot standing
  still in that posture would: the encoders are the applied joints and their finite-difference
  rates, the IMU's attitude is its site's, its gyro the finite-difference angular velocity, its
  accelerometer gravity alone (a − g with a = 0); the foot the world keeps fixed carries the whole
  weight m·g, its centre of pressure under the CoM (the static ZMP), the other foot nothing; a
  gripper's effort is its servo's law, kp·(reference − q) within ±τ_max (the profile's gains),
  and a wrist force sensor reads nothing (None).

Sensor noise and bias (faults) are added by :class:`runtime.sim.sensor_noise.SensorNoise`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from runtime.port.protocol import ImageCapture
from runtime.port.records import (
    GripperReading,
    ImuReading,
    JointEncoders,
    RobotCommand,
    SensorReadings,
    WrenchReading,
)
from runtime.sim.camera_worker import CameraWorker
from runtime.sim.dynamic import DynamicMode
from runtime.sim.kinematic import KinematicMode
from runtime.sim.sensor_noise import SensorNoise
from runtime.sim.sensors import SensorLayout
from runtime.sim.simulation import Simulation

__all__ = ["SimulationPort"]

GRAVITY = 9.81  # m/s², MuJoCo's default |g|


def _product(a: list[float], b: list[float]) -> tuple[float, float, float, float]:
    """The quaternion product a ⊗ b of two (x, y, z, w) quaternions, in Python floats."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


class SimulationPort:
    """A :class:`~runtime.sim.simulation.Simulation` behind the robot port (see the module
    docstring); ``cameras``: the worker that renders snapshots (None: render in the caller's
    thread when the images are asked for)."""

    def __init__(
        self,
        sim: Simulation,
        noise: SensorNoise | None = None,
        cameras: CameraWorker | None = None,
    ) -> None:
        self.sim = sim
        self.noise = noise if noise is not None and noise.any else None
        self.cameras = cameras
        world = sim.world
        robot = sim.robot
        profile = robot.profile
        self.layout = SensorLayout.of(world.model, profile, tuple(robot.joints))
        self._sensordata = world.data.sensordata
        self._dynamic = isinstance(sim.mode, DynamicMode)
        self._sides = tuple(profile.feet)
        # kinematic readings: the IMU site, the force sensors' sites, the grippers' servos
        self._imu_site = world.model.site("sensor:imu").id
        assert profile.sensors is not None
        data = world.data  # live views of its arrays, kept (each attribute read builds one)
        self._force_views = {
            side: (
                data.site_xmat[world.model.site(f.name).id].reshape(3, 3),
                data.site_xpos[world.model.site(f.name).id],
            )
            for side, f in profile.sensors.force_torque.items()
        }
        self._com = data.subtree_com[world.base_body]  # (3,) the robot's CoM, live
        self._zero = np.zeros(3)  # an unloaded foot's force and torque (read-only)
        self._zero.setflags(write=False)
        mount = robot.model.frames[robot.frame_id("sensor:imu")].placement
        self._imu_mount_t = mount.rotation.T.copy()  # (3, 3) base axes -> IMU axes
        self._mount_quaternion = pin.Quaternion(mount.rotation).coeffs().tolist()  # x, y, z, w
        lay = self.layout
        o = lay.orientation.start  # MuJoCo's (w, x, y, z) -> (x, y, z, w)
        self._quaternion = np.array([o + 1, o + 2, o + 3, o], dtype=int)
        self._wrenches = np.concatenate(
            [np.r_[lay.feet[side][0], lay.feet[side][1]] for side in self._sides]
        )
        self._imu = np.r_[lay.gyro, lay.accelerometer]
        self._weight = sim.total_mass * GRAVITY  # N
        # gripper -> the indices of its joints in q, and in the encoders (q[7:])
        self._gripper_q = {
            name: np.array([robot.joint(j).idx_q for j in g.joint_names], dtype=int)
            for name, g in profile.grippers.items()
        }
        self._gripper_joint = {name: i - 7 for name, i in self._gripper_q.items()}
        gains = {j: spec.gains for spec in profile.servos.values() for j in spec.joints}
        efforts = robot.model.effortLimit
        # gripper -> each joint's servo stiffness kp (N·m/rad) and effort limit (N·m), (n,)
        self._servo = {
            name: (
                np.array(
                    [efforts[robot.joint(j).idx_v] / gains[j].saturation for j in g.joint_names]
                ),
                np.array([efforts[robot.joint(j).idx_v] for j in g.joint_names]),
            )
            for name, g in profile.grippers.items()
        }

    # -- sensors ----------------------------------------------------------------------------
    def read(self) -> SensorReadings:
        """Every proprioceptive sensor's latest sample (see the module docstring)."""
        if self._dynamic:
            return self._read_dynamic()
        return self._read_kinematic()

    def _read_dynamic(self) -> SensorReadings:
        mode = self.sim.mode
        assert isinstance(mode, DynamicMode)
        t = mode.sensor_time
        d = self._sensordata
        lay = self.layout
        quaternion = d[self._quaternion]  # (4,) x, y, z, w: new arrays, gathered
        position, velocity = d[lay.encoders], d[lay.rates]
        wrenches = d[self._wrenches]  # (n_feet·6,) force, torque of each foot
        np.negative(wrenches, out=wrenches)  # the floor's on the foot: minus the ankle's
        feet = {
            side: WrenchReading(t, wrenches[6 * i : 6 * i + 3], wrenches[6 * i + 3 : 6 * i + 6])
            for i, side in enumerate(self._sides)
        }
        imu = d[self._imu]  # (6,) gyro, accelerometer
        efforts = {name: d[a] for name, a in lay.efforts.items()}  # (n,) new arrays, gathered
        wrists = {g: d[span].copy() for g, span in lay.wrists.items()}  # a slice is a view
        return self._readings(
            t, position, velocity, quaternion, imu[:3], imu[3:], feet, efforts, wrists
        )

    def _read_kinematic(self) -> SensorReadings:
        sim = self.sim
        mode = sim.mode
        assert isinstance(mode, KinematicMode)
        t = sim.t
        q, v = mode.q, mode.v
        x, y, z, w = _product(q[3:7].tolist(), self._mount_quaternion)  # world <- IMU
        quaternion = np.array([x, y, z, w])
        # Rᵀ(0, 0, g): the specific force of gravity alone, the last row of R times g
        accel = np.array(
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)]
        )
        accel *= GRAVITY
        gyro = self._imu_mount_t.dot(v[3:6])  # the base's ω (base axes) in the IMU's
        fixed = mode.support_foot
        zero = self._zero
        feet = {side: WrenchReading(t, zero, zero) for side in self._sides if side != fixed}
        Rs, p = self._force_views[fixed]  # the sensor's axes in the world, its origin (live)
        px, py, _ = p.tolist()
        cx, cy, _ = self._com.tolist()
        m = self._weight
        # the weight m·g up, its moment about the sensor with the centre of pressure under the
        # CoM: (c − p) × (0, 0, m·g), both in the sensor's axes
        force = Rs[2] * m
        torque = Rs.T.dot(np.array([(cy - py) * m, -(cx - px) * m, 0.0]))
        feet[fixed] = WrenchReading(t, force, torque)
        efforts = {}
        for name, drive in sim.grippers.items():
            kp, limit = self._servo[name]
            e = kp * (np.array(drive.references) - q[self._gripper_q[name]])
            efforts[name] = np.minimum(np.maximum(e, -limit), limit)
        # no contact forces in a kinematic world: the wrists read nothing (None)
        return self._readings(t, q[7:], v[6:], quaternion, gyro, accel, feet, efforts, {})

    def _readings(
        self,
        t: float,
        position: np.ndarray,
        velocity: np.ndarray,
        quaternion: np.ndarray,
        gyro: np.ndarray,
        accel: np.ndarray,
        feet: Mapping[str, WrenchReading],
        efforts: Mapping[str, np.ndarray],
        wrists: Mapping[str, np.ndarray],
    ) -> SensorReadings:
        """The records of one read (the arrays are new: the records' own)."""
        noise = self.noise
        if noise is not None:
            position, velocity = noise.encoders(position, velocity)
            quaternion, gyro, accel = noise.imu_reading(quaternion, gyro, accel)
        grippers = {
            name: GripperReading(t, position[i], efforts[name], wrists.get(name))
            for name, i in self._gripper_joint.items()
        }
        return SensorReadings(
            t,
            JointEncoders(t, position, velocity),
            ImuReading(t, quaternion, gyro, accel),
            feet,
            grippers,
        )

    # -- cameras and commands ---------------------------------------------------------------
    def capture(self, cameras: Sequence[str]) -> ImageCapture:
        """The images of ``cameras`` now: a snapshot rendered in the worker, if there is one."""
        sim = self.sim
        if self.cameras is not None:
            return ImageCapture(sim.t, self.cameras.grab(cameras))
        names = tuple(cameras)
        return ImageCapture(sim.t, lambda: {c: sim.render(c) for c in names})

    def send(self, command: RobotCommand) -> None:
        """One control period of ``command`` (:meth:`Simulation.step`)."""
        self.sim.step(
            command.joints,
            grippers=command.grippers,
            velocities=command.rates,
            support=command.support,
            support_foot=command.support_foot,
        )
