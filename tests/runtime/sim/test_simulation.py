"""The interface the engine calls: inputs checked, names listed, ground truth consistent."""

import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import half_sitting

from runtime.sim import DriftSpec, GroundTruth, Simulation, SimulationError, sphere
from runtime.sim.truth import has_fallen


@pytest.fixture(scope="module")
def sim(robot):
    ball = sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))
    s = Simulation(robot, objects=[ball], motions={"ball": DriftSpec(0.02, 0.05)}, seed=7)
    s.reset()
    return s


def test_unknown_names_list_the_choices(robot, sim):
    with pytest.raises(SimulationError, match=r"unknown simulation mode 'physics'.*dynamic"):
        Simulation(robot, mode="physics")
    with pytest.raises(SimulationError, match="unknown object in motions 'cube'"):
        Simulation(robot, motions={"cube": DriftSpec(0.01, 0.01)})
    with pytest.raises(SimulationError, match=r"unknown gripper 'left_hand'.*right_gripper"):
        sim.close("left_hand")
    with pytest.raises(SimulationError, match=r"unknown camera 'top'.*left"):
        sim.render("top")
    with pytest.raises(SimulationError, match=r"unknown object 'cube'.*ball"):
        sim.object_position("cube")
    with pytest.raises(SimulationError, match="unknown object 'cube'"):
        sim.holding("right_gripper", "cube")


def test_targets_must_be_controlled_joints_or_a_configuration(sim):
    with pytest.raises(SimulationError, match=r"shape \(30,\).*or \(39,\), got \(12,\)"):
        sim.step(np.zeros(12))
    with pytest.raises(SimulationError, match="duration must be > 0"):
        sim.step(half_sitting(sim), duration=0.0)


def test_a_full_configuration_drives_the_same_joints(robot):
    a, b = Simulation(robot, stabilizer=None), Simulation(robot, stabilizer=None)
    a.reset()
    b.reset()
    q = robot.q_reference.copy()
    q[robot.joint("arm_left_4_joint").idx_q] -= 0.1
    for _ in range(20):
        a.step(q)
        b.step(q[a.controlled_q])
    assert np.array_equal(a.q, b.q)


def test_measurements_follow_pinocchio_conventions(sim, robot):
    q, v = sim.q, sim.v
    assert q.shape == (robot.nq,) and v.shape == (robot.nv,)
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0)
    pose = sim.base_pose
    np.testing.assert_allclose(pin.XYZQUATToSE3(q[:7]).homogeneous, pose.homogeneous, atol=1e-12)
    data = robot.create_data()
    pin.centerOfMass(robot.model, data, q)
    np.testing.assert_allclose(sim.com(), data.com[0], atol=1e-9)  # same CoM in both models
    np.testing.assert_allclose(sim.world.frame_pose("left_sole").translation[2], 0.0, atol=2e-3)


def test_ball_follows_the_hand_until_grasped(sim):
    q = half_sitting(sim)
    for _ in range(100):
        sim.step(q)
    assert sim.t == pytest.approx(0.5)
    hand = sim.hand_position("ball")
    assert np.linalg.norm(hand - np.array([1.4, -0.35, 1.0])) > 1e-3  # it drifts
    assert np.linalg.norm(sim.object_position("ball") - hand) < 2e-3  # held by the soft hand


def test_truth_snapshot(sim):
    q = half_sitting(sim)
    for _ in range(100):  # settled on both feet whatever ran before on this module's sim
        sim.step(q)
    truth = sim.truth()
    assert isinstance(truth, GroundTruth)
    assert truth.t == sim.t and not truth.fell
    assert set(truth.foot_forces) == {"left", "right"} and set(truth.objects) == {"ball"}
    assert truth.foot_forces["left"][2] > 100.0 and truth.foot_forces["right"][2] > 100.0


def test_collapsing_legs_is_a_fall(robot):
    sim = Simulation(robot, stabilizer=None)
    sim.reset()
    q = half_sitting(sim)
    q[sim.controlled.index("leg_left_4_joint")] = 2.0
    for _ in range(400):
        sim.step(q)
        if sim.fell():
            break
    assert sim.fell()


@pytest.mark.parametrize(
    ("height", "tilt_deg"), [(1.0, 0.0), (0.55, 0.0), (1.0, 34.0), (1.0, 36.0)]
)
def test_fell_agrees_with_the_exact_test_on_the_base_pose(robot, height, tilt_deg):
    """The cheap test first, the exact one near the limits: the answer of has_fallen."""
    sim = Simulation(robot, mode="kinematic")
    sim.reset()
    q = sim.q
    R = pin.rpy.rpyToMatrix(0.0, np.radians(tilt_deg), 0.4)
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3(R, np.array([0.3, -0.2, height])))
    sim.world.set_q(q)
    z, (w, x, y, qz) = sim.world.base_height_quaternion()
    assert z == height and [x, y, qz, w] == q[3:7].tolist()
    expected = has_fallen(sim.base_pose.translation, sim.base_pose.rotation, sim.fall_limits)
    assert sim.fell() is expected is (height < 0.6 or tilt_deg > 35.0)


def test_support_phase_is_read_from_the_foot_loads_when_not_given(robot):
    sim = Simulation(robot)
    sim.reset()
    q = half_sitting(sim)
    sim.step(q)
    assert sim.support == "double"
    hip = sim.controlled.index("leg_right_3_joint")
    knee = sim.controlled.index("leg_right_4_joint")
    shift = sim.controlled.index("leg_left_2_joint"), sim.controlled.index("leg_left_6_joint")
    for k in range(200):  # lean onto the left foot, then lift the right one
        s = min(1.0, k / 100)
        q[list(shift)] = half_sitting(sim)[list(shift)] + np.array([-0.08, 0.08]) * s
        if k > 120:
            q[hip] -= 0.003
            q[knee] += 0.006
        sim.step(q)
    assert sim.support == "left" and sim.support_foot == "left"
    assert sim.foot_contacts()["right"].normal == pytest.approx(0.0, abs=1e-6)
    assert not sim.fell()


def test_the_worlds_qpos_and_qvel_views_stay_mujocos_buffers(sim):
    """World.qpos/qvel are views of data's buffers: still so after a reset and steps."""
    sim.reset()
    sim.step(half_sitting(sim))
    w = sim.world
    assert np.shares_memory(w.qpos, w.data.qpos) and np.shares_memory(w.qvel, w.data.qvel)
    assert w.qpos.shape == (w.model.nq,) and w.qvel.shape == (w.model.nv,)
    assert np.array_equal(sim.q, w.joint_map.from_mujoco_qpos(w.data.qpos))
