"""The simulation behind the robot port: MuJoCo's sensor elements, and the kinematic world's."""

import math

import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import half_sitting

from runtime.estimation.base import BaseEstimator
from runtime.estimation.zmp import zmp_from_wrenches
from runtime.sim import Simulation
from runtime.sim.port import SimulationPort
from runtime.sim.sensor_noise import SensorNoise


@pytest.fixture(scope="module")
def standing(robot):
    sim = Simulation(robot, mode="dynamic")
    sim.reset()
    q = half_sitting(sim)
    arm = [sim.controlled.index(j) for j in robot.profile.joint_groups["right_arm"]]
    q[arm[1]] -= 0.3  # an arm held out: the CoM and the ZMP off the feet's middle
    for _ in range(100):
        sim.step(q)
    return sim


def test_dynamic_readings_are_the_last_physics_steps_sensors(robot, standing):
    sim = standing
    port = SimulationPort(sim)
    r = port.read()
    assert r.t == pytest.approx(sim.t - sim.world.model.opt.timestep)
    assert np.allclose(r.encoders.position, sim.q[7:], atol=1e-4)  # 1 ms of a still robot
    R_imu = pin.Quaternion(r.imu.orientation).toRotationMatrix()
    assert np.allclose(R_imu, sim.base_pose.rotation, atol=1e-5)  # the IMU sits on the pelvis
    assert np.linalg.norm(r.imu.linear_acceleration) == pytest.approx(9.81, rel=1e-2)
    weight = sim.total_mass * 9.81
    loads = sum(f.force[2] for f in r.feet.values())
    assert loads == pytest.approx(weight, rel=2e-3)  # the floor carries the robot
    for side, f in r.feet.items():  # each sensor reads its foot's contact force, in sole axes
        R_sole = sim.world.frame_pose(robot.profile.feet[side].frame).rotation
        assert np.allclose(R_sole @ f.force, sim.foot_contacts()[side].force, atol=1.5)
    assert set(r.grippers) == set(robot.profile.grippers)
    for name, frame in robot.profile.sensors.wrists.items():  # each wrist carries its hand
        hand = sim.world.model.body(frame.parent)
        weight = float(hand.subtreemass[0]) * 9.81
        assert robot.subtree_mass(frame.parent) == pytest.approx(hand.subtreemass[0])  # URDF's
        assert np.linalg.norm(r.grippers[name].wrist_force) == pytest.approx(weight, rel=2e-2)


def test_the_feet_sensors_give_the_contacts_zmp(robot, standing):
    """The ZMP of the soles' force/torque readings, at the sensors' true poses, is the one of
    the contact forces (truth), to a millimetre (the sole link's 10 g and a step's lag)."""
    sim = standing
    r = SimulationPort(sim).read()
    data = sim.world.data
    sites = {s: sim.world.model.site(f"sensor:{s}_force").id for s in robot.profile.feet}
    zmp = zmp_from_wrenches(
        (
            data.site_xmat[sites[s]].reshape(3, 3),
            data.site_xpos[sites[s]],
            r.feet[s].force,
            r.feet[s].torque,
        )
        for s in robot.profile.feet
    )
    assert np.linalg.norm(zmp[:2] - sim.zmp()[:2]) < 1e-3
    estimator = BaseEstimator(robot, sim.robot.q_reference)  # not where the run started: moot
    assert math.isfinite(estimator.update(r).zmp[0])


def test_kinematic_readings_are_the_world_a_robot_standing_on_its_fixed_foot_feels(robot):
    sim = Simulation(robot, mode="kinematic")
    sim.reset()
    q = half_sitting(sim)
    q[sim.controlled.index("torso_1_joint")] = 0.2
    sim.step(q)
    r = SimulationPort(sim).read()
    assert r.t == sim.t
    assert np.array_equal(r.encoders.position, sim.q[7:])
    assert np.allclose(pin.Quaternion(r.imu.orientation).toRotationMatrix(), sim.base_pose.rotation)
    assert r.imu.linear_acceleration == pytest.approx(sim.base_pose.rotation.T @ [0, 0, 9.81])
    fixed = sim.mode.support_foot
    assert np.linalg.norm(r.feet[fixed].force) == pytest.approx(sim.total_mass * 9.81)
    assert not any(np.any(w.force) for s, w in r.feet.items() if s != fixed)
    # its centre of pressure is under the CoM: the static ZMP
    est = BaseEstimator(robot, sim.q)
    estimate = est.update(r)
    assert np.allclose(estimate.zmp[:2], sim.com()[:2], atol=1e-9)
    # the servo's effort of a gripper closing on nothing: its lag times kp, within ±τ_max
    sim.close("right_gripper")
    for _ in range(20):
        sim.step(q)
    grip = SimulationPort(sim).read().grippers["right_gripper"]
    assert grip.effort == 0.0 and grip.position < -0.09
    assert grip.wrist_force is None  # no contact forces in a kinematic world


def test_imu_noise_has_the_datasheets_levels_and_the_seeds_draws(robot):
    spec = robot.profile.sensors.imu_noise
    dt_sample, dt_read = 0.001, 0.005
    noise = SensorNoise(spec, 1.0, 0.0, dt_sample, dt_read, seed=3)
    again = SensorNoise(spec, 1.0, 0.0, dt_sample, dt_read, seed=3)
    quaternion = np.array([0.0, 0.0, 0.0, 1.0])
    gyros, tilts = [], []
    for _ in range(20000):
        q, g, _ = noise.imu_reading(quaternion, np.zeros(3), np.array([0, 0, 9.81]))
        R = pin.Quaternion(q).toRotationMatrix()
        gyros.append(g)
        tilts.append(math.acos(min(1.0, R[2, 2])))
    gyros = np.array(gyros)
    sigma = spec.gyro_density / math.sqrt(dt_sample)
    assert np.std(gyros, axis=0) == pytest.approx([sigma] * 3, rel=0.05)
    # the tilt: two axes of RMS σ each, the angle's RMS √2·σ (a slow process: 100 s of it)
    rms = math.sqrt(np.mean(np.square(tilts)))
    assert rms == pytest.approx(math.sqrt(2) * spec.tilt_rms, rel=0.25)
    q1, g1, _a1 = again.imu_reading(quaternion, np.zeros(3), np.zeros(3))
    q0, g0, _a0 = SensorNoise(spec, 1.0, 0.0, dt_sample, dt_read, seed=3).imu_reading(
        quaternion, np.zeros(3), np.zeros(3)
    )
    assert np.array_equal(q0, q1) and np.array_equal(g0, g1)
    off = SensorNoise(spec, 0.0, 0.0, dt_sample, dt_read, seed=3)
    assert not off.any
