"""The robot's sensors as MuJoCo sensor elements, declared in the scene from the profile.

:func:`add_sensors` adds to the spec, from the profile's ``sensors:`` section:

- a site ``sensor:imu`` with a ``framequat`` (its attitude in the world), a ``gyro`` (angular
  velocity, site axes) and an ``accelerometer`` (the specific force a − g, site axes);
- under each foot a site ``sensor:<side>_force`` on the body that carries the sole's contact box
  (the profile's frame) with a ``force`` and a ``torque`` sensor: the wrench the rest of that
  body's subtree receives from its parent, in the site's axes. MuJoCo's convention is the
  force the parent exerts on the child; the sole's body is the child of the ankle, so the
  reading is the ankle's force on the sole body: minus the floor's (and minus the 10 g sole
  link's weight). :class:`SensorLayout` turns it into the floor's wrench on the foot;
- at each gripper's wrist (``sensors.wrists``) a site ``sensor:<gripper>_wrist`` with a ``force``
  sensor: the force between the hand's body and its parent, in the site's axes (the hand's
  weight and inertia plus whatever pushes on the hand);
- a ``jointpos`` and a ``jointvel`` of every actuated joint (the robot model's joint order) and
  an ``actuatorfrc`` of every gripper's actuator (the motor's effort, N·m).

MuJoCo computes the sensors in ``mj_forward``, the first stage of each ``mj_step``: after a
step, ``sensordata`` is the state at the step's start, one physics step before ``data.time``
(the sample a 1 kHz sensor bus hands the controller).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from runtime.robots.profile import FrameSpec, RobotProfile
from runtime.sim.errors import SimulationError

__all__ = ["SENSOR_GROUP", "SensorLayout", "add_sensors"]

SENSOR_GROUP = 4  # the sites' group: never drawn (as the frame sites)
_IMU = "sensor:imu"


def _site(spec: mujoco.MjSpec, frame: FrameSpec) -> None:
    site = spec.body(frame.parent).add_site()
    site.name = frame.name
    site.pos = list(frame.xyz)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(pin.rpy.rpyToMatrix(*frame.rpy)).reshape(9))
    site.quat = list(q)
    site.group = SENSOR_GROUP


def _sensor(spec: mujoco.MjSpec, name: str, kind: int, objtype: int, target: str) -> None:
    s = spec.add_sensor()
    s.name = name
    s.type = kind
    s.objtype = objtype
    s.objname = target


def add_sensors(spec: mujoco.MjSpec, profile: RobotProfile, joints: Sequence[str]) -> None:
    """The profile's IMU and sole force/torque sensors, the encoders of ``joints`` (the model's
    actuated joints, in order) and the grippers' effort sensors (their actuators must exist)."""
    sensors = profile.sensors
    if sensors is None:
        raise SimulationError(f"robot {profile.name!r}: its profile declares no sensors")
    S, Obj = mujoco.mjtSensor, mujoco.mjtObj
    _site(spec, sensors.imu)
    _sensor(spec, "imu:orientation", S.mjSENS_FRAMEQUAT, Obj.mjOBJ_SITE, _IMU)
    _sensor(spec, "imu:gyro", S.mjSENS_GYRO, Obj.mjOBJ_SITE, _IMU)
    _sensor(spec, "imu:accelerometer", S.mjSENS_ACCELEROMETER, Obj.mjOBJ_SITE, _IMU)
    for side, frame in sensors.force_torque.items():
        _site(spec, frame)
        _sensor(spec, f"{side}:force", S.mjSENS_FORCE, Obj.mjOBJ_SITE, frame.name)
        _sensor(spec, f"{side}:torque", S.mjSENS_TORQUE, Obj.mjOBJ_SITE, frame.name)
    for hand, frame in sensors.wrists.items():
        _site(spec, frame)
        _sensor(spec, f"{hand}:wrist_force", S.mjSENS_FORCE, Obj.mjOBJ_SITE, frame.name)
    for joint in joints:
        _sensor(spec, f"encoder:{joint}", S.mjSENS_JOINTPOS, Obj.mjOBJ_JOINT, joint)
    for joint in joints:
        _sensor(spec, f"encoder_rate:{joint}", S.mjSENS_JOINTVEL, Obj.mjOBJ_JOINT, joint)
    for name, gripper in profile.grippers.items():
        for joint in gripper.joint_names:
            _sensor(spec, f"effort:{name}:{joint}", S.mjSENS_ACTUATORFRC, Obj.mjOBJ_ACTUATOR, joint)


def _span(model: mujoco.MjModel, name: str) -> slice:
    sensor = model.sensor(name)
    a = int(sensor.adr[0])
    return slice(a, a + int(sensor.dim[0]))


@dataclass(frozen=True)
class SensorLayout:
    """Where each sensor's numbers are in ``data.sensordata`` (a compiled scene's)."""

    orientation: slice  # (4,) w, x, y, z
    gyro: slice  # (3,)
    accelerometer: slice  # (3,)
    feet: dict[str, tuple[slice, slice]]  # side -> force (3,), torque (3,)
    encoders: np.ndarray  # (nj,) addresses, model joint order
    rates: np.ndarray  # (nj,)
    efforts: dict[str, np.ndarray]  # gripper -> the addresses (n,) of its joints' efforts
    wrists: dict[str, slice]  # gripper -> its wrist force (3,)

    @staticmethod
    def of(model: mujoco.MjModel, profile: RobotProfile, joints: Sequence[str]) -> SensorLayout:
        assert profile.sensors is not None
        return SensorLayout(
            _span(model, "imu:orientation"),
            _span(model, "imu:gyro"),
            _span(model, "imu:accelerometer"),
            {
                side: (_span(model, f"{side}:force"), _span(model, f"{side}:torque"))
                for side in profile.sensors.force_torque
            },
            np.array([_span(model, f"encoder:{j}").start for j in joints], dtype=int),
            np.array([_span(model, f"encoder_rate:{j}").start for j in joints], dtype=int),
            {
                name: np.array(
                    [_span(model, f"effort:{name}:{j}").start for j in g.joint_names], dtype=int
                )
                for name, g in profile.grippers.items()
            },
            {g: _span(model, f"{g}:wrist_force") for g in profile.sensors.wrists},
        )
