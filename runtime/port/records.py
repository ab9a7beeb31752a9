"""What a robot's sensors say, and what the controller sends it: plain, frozen records.

Every sensor record is stamped with the time ``t`` (s, the mission clock) at which it was
measured, and holds only numbers (read-only arrays): a recorded run can store and replay them
as they are (``sotlang replay``). Conventions:

- joint encoders: ``position`` (nj,) rad and ``velocity`` (nj,) rad/s of every actuated joint,
  in the robot model's joint order (Pinocchio's ``q[7:]`` and ``v[6:]``);
- the IMU: ``orientation`` (4,) the unit quaternion (x, y, z, w) of the IMU frame in the world
  (its attitude output), ``angular_velocity`` (3,) rad/s and ``linear_acceleration`` (3,)
  m/s², the specific force a − g (upward 9.81 at rest), both in the IMU's axes;
- a foot's 6-axis force/torque sensor: the wrench the floor applies to the foot, ``force`` (3,)
  N and ``torque`` (3,) N·m about the sensor's origin, in the sensor's axes;
- a gripper: its joints' ``position`` (n,) rad and their motors' ``effort`` (n,) N·m (signed as
  the joints), in the profile's order of the gripper's joints, and, with a wrist force sensor,
  the force (3,) N between the hand and the arm in the sensor's axes (the hand's weight and
  inertia included: what changes is what the hand touches).

The records are typed named tuples: immutable values like the frozen dataclasses elsewhere, but
built in a fifth of the time (a frozen dataclass sets each field through ``object.__setattr__``),
and a control tick builds seven. Their arrays belong to the record: read them, never write them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Literal, NamedTuple

import numpy as np

__all__ = [
    "GripperCommand",
    "GripperReading",
    "ImuReading",
    "JointEncoders",
    "RobotCommand",
    "SensorReadings",
    "WrenchReading",
]

GripperCommand = Literal["open", "close"]
SupportPhase = Literal["left", "right", "double"]
Foot = Literal["left", "right"]


class JointEncoders(NamedTuple):
    """The actuated joints' positions (nj,) rad and velocities (nj,) rad/s at ``t`` (s)."""

    t: float
    position: np.ndarray  # (nj,) rad, model joint order
    velocity: np.ndarray  # (nj,) rad/s


class ImuReading(NamedTuple):
    """The IMU at ``t`` (s): attitude (4,) quaternion (x, y, z, w) world <- IMU, angular
    velocity (3,) rad/s and specific force (3,) m/s² in the IMU's axes."""

    t: float
    orientation: np.ndarray  # (4,) x, y, z, w
    angular_velocity: np.ndarray  # (3,) rad/s, IMU axes
    linear_acceleration: np.ndarray  # (3,) m/s², IMU axes (a − g)


class WrenchReading(NamedTuple):
    """A 6-axis force/torque sensor at ``t`` (s): the floor's force (3,) N and torque (3,) N·m
    on the foot, about the sensor's origin, in its axes."""

    t: float
    force: np.ndarray  # (3,) N
    torque: np.ndarray  # (3,) N·m


class GripperReading(NamedTuple):
    """A gripper's joint positions (n,) rad and its motors' efforts (n,) N·m at ``t`` (s), and
    the force (3,) N its wrist's force sensor reads, in the sensor's axes (None: the robot has
    none)."""

    t: float
    position: np.ndarray  # (n,) rad, the gripper's joints in the profile's order
    effort: np.ndarray  # (n,) N·m
    wrist_force: np.ndarray | None = None  # (3,) N


class SensorReadings(NamedTuple):
    """One sample of every proprioceptive sensor of the robot, at ``t`` (s)."""

    t: float
    encoders: JointEncoders
    imu: ImuReading
    feet: Mapping[str, WrenchReading]  # side -> its sole's force/torque sensor
    grippers: Mapping[str, GripperReading]  # gripper -> its joint and motor


class RobotCommand(NamedTuple):
    """What the controller sends for one control period from ``t`` (s): the references of the
    ``controlled`` joints (nc,) rad with their rates (nc,) rad/s (the servos' feed-forward),
    the grippers' commands that changed, and the walking phase (which foot the legs stand on:
    a kinematic world keeps ``support_foot`` fixed)."""

    t: float
    joints: np.ndarray  # (nc,) rad, the profile's ``controlled`` order
    rates: np.ndarray  # (nc,) rad/s
    grippers: Mapping[str, GripperCommand]
    support: SupportPhase
    support_foot: Foot
