"""The kinematic state: controlled columns, support-fixed Jacobians, CoM."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from runtime.errors import ProfileError
from runtime.robots.model import RobotModel, load_robot
from runtime.robots.sampling import random_configuration
from runtime.robots.state import KinematicState, group_columns
from runtime.robots.support import integrate_support_fixed


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


def test_controlled_columns_follow_eq_13(robot):
    s = KinematicState(robot, robot.q_reference, "left")
    assert s.nc == 30
    np.testing.assert_array_equal(s.columns("legs"), np.arange(12))
    np.testing.assert_array_equal(s.columns("torso"), [12, 13])
    np.testing.assert_array_equal(s.columns("neck"), [14, 15])
    np.testing.assert_array_equal(s.columns("right_arm"), np.arange(16, 23))
    np.testing.assert_array_equal(s.columns("left_arm"), np.arange(23, 30))


def test_a_group_with_a_gripper_joint_is_not_driven(robot):
    groups = {**robot.profile.joint_groups, "hand": ("gripper_right_joint",)}
    other = RobotModel(replace(robot.profile, joint_groups=groups), robot.model, robot.q_reference)
    with pytest.raises(ProfileError, match="not drive: gripper_right_joint"):
        group_columns(other, "hand")
    np.testing.assert_array_equal(group_columns(other, "upper_body"), np.arange(12, 30))


@pytest.mark.parametrize("foot", ["left", "right"])
def test_com_and_frame_jacobians_predict_support_fixed_motion(robot, foot):
    rng = np.random.default_rng(4)
    q = random_configuration(robot, 4)
    s = KinematicState(robot, q, foot)
    dq = rng.normal(size=30)
    h = 1e-6
    plus = KinematicState(robot, integrate_support_fixed(robot, q, dq, h, foot), foot)
    minus = KinematicState(robot, integrate_support_fixed(robot, q, dq, -h, foot), foot)
    np.testing.assert_allclose((plus.com - minus.com) / (2 * h), s.com_jacobian @ dq, atol=1e-7)
    for frame in ("right_gripper", "left", "head"):
        fd = (plus.position(frame) - minus.position(frame)) / (2 * h)
        np.testing.assert_allclose(fd, s.jacobian(frame, "world")[:3] @ dq, atol=1e-7)
    sole = robot.profile.feet[foot].frame
    np.testing.assert_allclose(plus.position(sole), s.position(sole), atol=1e-12)


def test_integration_keeps_the_support_sole_over_large_steps(robot):
    q = robot.q_reference
    s0 = KinematicState(robot, q, "right")
    q1 = integrate_support_fixed(robot, q, np.full(30, 0.5), 0.4, "right")
    s1 = KinematicState(robot, q1, "right")
    np.testing.assert_allclose(s1.position("right_sole"), s0.position("right_sole"), atol=1e-12)
    np.testing.assert_allclose(s1.rotation("right_sole"), s0.rotation("right_sole"), atol=1e-12)
    assert np.linalg.norm(s1.position("left_sole") - s0.position("left_sole")) > 0.05


def test_bad_inputs(robot):
    with pytest.raises(ProfileError, match="feet: left, right"):
        KinematicState(robot, robot.q_reference, "middle")  # type: ignore[arg-type]
    with pytest.raises(ProfileError, match="nq = 39"):
        KinematicState(robot, np.zeros(3), "left")


def test_copy_false_takes_the_callers_float_array_and_copies_anything_else(robot):
    q = robot.q_reference.copy()
    s = KinematicState(robot, q, "left", copy=False)
    assert s.q is q and not q.flags.writeable  # handed over: read-only from now on
    as_list = robot.q_reference.tolist()
    s = KinematicState(robot, as_list, "left", copy=False)
    assert isinstance(s.q, np.ndarray) and s.q.tolist() == as_list
    q32 = robot.q_reference.astype(np.float32)
    assert KinematicState(robot, q32, "left", copy=False).q.dtype == np.float64
    q = robot.q_reference.copy()
    assert KinematicState(robot, q, "left").q is not q and q.flags.writeable


def test_states_of_two_robots_in_turn_read_their_own_feet_and_shapes(robot):
    """The last robot's facts are kept: another robot's state must not read them."""
    profile = replace(robot.profile, feet={"left": robot.profile.feet["left"]})
    other = RobotModel(profile, robot.model, robot.q_reference)
    KinematicState(robot, robot.q_reference, "right")
    with pytest.raises(ProfileError, match="'right' is not a foot"):
        KinematicState(other, robot.q_reference, "right")
    KinematicState(robot, robot.q_reference, "right")  # and back
    with pytest.raises(ProfileError, match="nq = 39"):
        KinematicState(other, np.zeros(38), "left")


def test_placements_and_jacobians_on_a_borrowed_data_are_those_of_a_fresh_one(robot):
    """Frames are placed when first read: a state on a data left by another configuration
    reads the same bits as one on a fresh data with every frame placed."""
    rng = np.random.default_rng(3)
    q_other = robot.q_reference.copy()
    q_other[7:] += rng.uniform(-0.3, 0.3, robot.nq - 7)
    q = robot.q_reference.copy()
    q[7:] += rng.uniform(-0.3, 0.3, robot.nq - 7)
    data = robot.create_data()
    KinematicState(robot, q_other, "left", data).placement("right_gripper")
    state = KinematicState(robot, q, "left", data)
    fresh = robot.create_data()
    pin.computeJointJacobians(robot.model, fresh, q)
    pin.updateFramePlacements(robot.model, fresh)
    for frame in ("right_gripper", "left_sole", "right_shoulder", "head", "left"):
        fid = robot.frame_id(frame)
        M = state.placement(frame)
        assert np.array_equal(M.homogeneous, fresh.oMf[fid].homogeneous)
        for ref, rf in (("local", pin.LOCAL), ("world", pin.LOCAL_WORLD_ALIGNED)):
            J = state.support_fixed(pin.getFrameJacobian(robot.model, fresh, fid, rf))
            assert np.array_equal(state.jacobian(frame, ref), J)


@pytest.mark.parametrize("foot", ["left", "right"])
def test_base_map_is_the_adjoint_formula(robot, foot):
    """K = −Ad(oMb⁻¹)·J^W_sc (world axes, the base read through its JOINT frame) bit for bit,
    which is −J_sb⁻¹ J_sc = −Ad(base⁻¹·sole)·J_sc in the sole's axes to rounding; T's other rows
    are the selection of the controlled joints."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = random_configuration(robot, rng)
        state = KinematicState(robot, q, foot)
        sole = robot.frame_id(robot.profile.feet[foot].frame)
        Jw = pin.getFrameJacobian(robot.model, state.data, sole, pin.WORLD)
        K = state.data.oMi[1].actionInverse.dot(-Jw[:, state.controlled_v])
        assert state.base_map.tobytes() == K.tobytes()
        Js = pin.getFrameJacobian(robot.model, state.data, sole, pin.LOCAL)
        A = (state.data.oMi[1].inverse() * state.placement(robot.profile.feet[foot].frame)).action
        np.testing.assert_allclose(state.base_map, (-A).dot(Js[:, state.controlled_v]), atol=1e-13)
        T = state._velocity_map
        assert not T.flags.writeable
        expected = np.zeros((robot.nv, 30))
        expected[state.controlled_v, np.arange(30)] = 1.0
        np.testing.assert_array_equal(T[6:], expected[6:])


def test_pose_is_the_placement_as_read_only_arrays(robot):
    state = KinematicState(robot, robot.q_reference, "right")
    R, p = state.pose("right_gripper")
    M = state.placement("right_gripper")
    assert np.array_equal(R, M.rotation) and np.array_equal(p, M.translation)
    assert state.pose("right_gripper")[0] is R  # kept
    with pytest.raises(ValueError):
        R[0, 0] = 2.0
    with pytest.raises(ValueError):
        p[0] = 2.0


def test_group_positions_views_consecutive_groups_and_gathers_the_others(robot):
    from runtime.robots.state import group_q, group_q_selector

    q = random_configuration(robot, np.random.default_rng(5))
    state = KinematicState(robot, q, "left")
    for group in robot.profile.joint_groups:
        np.testing.assert_array_equal(state.group_positions(group), q[group_q(robot, group)])
    assert isinstance(group_q_selector(robot, "legs"), slice)
    assert not isinstance(group_q_selector(robot, "upper_body"), slice)  # torso, neck, arms
    assert not state.group_positions("legs").flags.writeable  # a view of the read-only q
