"""The base from leg kinematics and the IMU's tilt, on readings made from known poses."""

import math

import numpy as np
import pinocchio as pin
import pytest

from runtime.estimation.base import BaseEstimator
from runtime.port.records import (
    GripperReading,
    ImuReading,
    JointEncoders,
    SensorReadings,
    WrenchReading,
)
from runtime.robots.model import load_robot
from runtime.robots.sampling import random_configuration


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


def readings(robot, q, t=0.0, loads=None, imu_turn=0.0, imu_tilt=(0.0, 0.0)):
    """What the sensors of a robot at ``q`` (nq,) read: the encoders, the IMU's attitude (turned
    about the world's vertical by ``imu_turn`` and tilted by ``imu_tilt`` rad, its errors),
    ``loads`` (side -> N, along the sole's normal; default all on the left foot)."""
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q)
    R_imu = data.oMf[robot.frame_id("sensor:imu")].rotation
    R_imu = pin.rpy.rpyToMatrix(*imu_tilt, imu_turn) @ R_imu
    loads = {"left": 900.0, "right": 0.0} if loads is None else loads
    z = np.zeros(3)
    feet = {s: WrenchReading(t, np.array([0.0, 0.0, f]), z) for s, f in loads.items()}
    grippers = {g: GripperReading(t, 0.0, 0.0) for g in robot.profile.grippers}
    return SensorReadings(
        t,
        JointEncoders(t, q[7:].copy(), np.zeros(robot.nv - 6)),
        ImuReading(t, pin.Quaternion(R_imu).coeffs().copy(), z, np.array([0, 0, 9.81])),
        feet,
        grippers,
    )


def sole(robot, q, side):
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.frame_id(robot.profile.feet[side].frame)]


def base_error(robot, q, estimate):
    M, E = pin.XYZQUATToSE3(q[:7]), pin.XYZQUATToSE3(estimate.q[:7])
    return np.linalg.norm(M.translation - E.translation), np.linalg.norm(
        pin.log3(M.rotation.T @ E.rotation)
    )


@pytest.mark.parametrize("seed", range(5))
def test_the_base_of_a_still_anchor_is_recovered_whatever_the_imus_heading(robot, seed):
    """The legs move, the left sole stays where the run started: the base follows from the
    encoders and the IMU's tilt; the IMU's heading (wrong by 0.4 rad) plays no part."""
    q0 = robot.q_reference.copy()
    estimator = BaseEstimator(robot, q0)
    q = random_configuration(robot, seed, spread=0.2, tilt=0.0)
    # the base placed so that the left sole is where it was at q0
    start, now = sole(robot, q0, "left"), sole(robot, q, "left")
    base = start * now.inverse() * pin.XYZQUATToSE3(q[:7])
    q[:7] = pin.SE3ToXYZQUAT(base)
    estimate = estimator.update(readings(robot, q, imu_turn=0.4))
    position, rotation = base_error(robot, q, estimate)
    assert position < 1e-9 and rotation < 1e-9
    assert np.allclose(estimate.q[7:], q[7:])  # the encoders' joints
    assert estimate.anchor == "left"
    data = robot.create_data()
    com = pin.centerOfMass(robot.model, data, q)
    assert np.allclose(estimate.com, com, atol=1e-9)


def test_the_tilt_is_the_imus_and_the_anchor_stays_put(robot):
    q0 = robot.q_reference.copy()
    estimator = BaseEstimator(robot, q0)
    estimate = estimator.update(readings(robot, q0, imu_tilt=(0.02, -0.01)))
    R = pin.Quaternion(estimate.q[3:7]).toRotationMatrix()
    expected = pin.rpy.rpyToMatrix(0.02, -0.01, 0.0) @ pin.XYZQUATToSE3(q0[:7]).rotation
    assert np.allclose(R[2], expected[2], atol=1e-12)  # the IMU's tilt
    _R_sole, p_sole = estimator.frame_pose(robot.profile.feet["left"].frame)
    assert np.allclose(p_sole, sole(robot, q0, "left").translation, atol=1e-12)


def test_the_anchor_passes_to_the_loaded_foot_laid_on_the_floor(robot):
    """Once the right foot carries more than the profile's share of the load it is the anchor,
    where the estimate had it, at the floor's height; a light load does not move it."""
    q0 = robot.q_reference.copy()
    estimator = BaseEstimator(robot, q0, floor_height=0.0)
    share = robot.profile.estimation.anchor_share
    light = {"left": 900.0 * (1 - share) + 50.0, "right": 900.0 * share - 50.0}
    assert estimator.update(readings(robot, q0, 0.005, light)).anchor == "left"
    heavy = {"left": 900.0 * (1 - share) - 50.0, "right": 900.0 * share + 50.0}
    before = estimator.frame_pose(robot.profile.feet["right"].frame)[1]
    estimate = estimator.update(readings(robot, q0, 0.01, heavy))
    assert estimate.anchor == "right" and estimator.switches == 1
    after = estimator.frame_pose(robot.profile.feet["right"].frame)[1]
    assert np.allclose(after[:2], before[:2], atol=1e-12) and after[2] == pytest.approx(0.0)
    # feet in the air (a fall, a jump): the anchor stays
    air = {"left": 1.0, "right": 0.0}
    assert estimator.update(readings(robot, q0, 0.015, air)).anchor == "right"


def on_left_sole(robot, q, q0):
    """``q`` with its base placed so that the left sole is where it is at ``q0``."""
    start, now = sole(robot, q0, "left"), sole(robot, q, "left")
    q = q.copy()
    q[:7] = pin.SE3ToXYZQUAT(start * now.inverse() * pin.XYZQUATToSE3(q[:7]))
    return q


def test_the_velocity_is_the_low_passed_change_of_the_estimate(robot):
    """The knees bend slowly on a still left foot: the filtered velocity is the base's, in
    its axes, once the low-pass has settled."""
    q0 = robot.q_reference.copy()
    estimator = BaseEstimator(robot, q0)
    knees = [robot.joint(f"leg_{s}_4_joint").idx_q for s in ("left", "right")]
    dt, rate = 0.005, 0.1  # rad/s of knee
    for k in range(200):
        q = q0.copy()
        q[knees] += rate * k * dt
        q = on_left_sole(robot, q, q0)
        estimate = estimator.update(readings(robot, q, k * dt))
    q_next = q0.copy()
    q_next[knees] += rate * 200 * dt
    q_next = on_left_sole(robot, q_next, q0)
    velocity = (q_next[:3] - q[:3]) / dt  # m/s, world
    R = pin.Quaternion(q[3:7]).toRotationMatrix()
    assert np.linalg.norm(velocity) > 0.005
    assert np.allclose(estimate.v[:3], R.T @ velocity, atol=5e-4)  # 1 %: the filter's lag
    assert math.isfinite(estimate.zmp[0])
