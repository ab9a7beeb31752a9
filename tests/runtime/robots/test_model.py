"""Pinocchio and MuJoCo built from the same URDF agree (DESIGN.md §4.2, §6)."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from runtime.errors import ProfileError
from runtime.robots.model import load_robot
from runtime.robots.mujoco_model import JointMap, load_mujoco_spec

TALOS_MASS = 90.272  # kg, with the free flyer (example-robot-data 6.0.0)


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


@pytest.fixture(scope="module")
def mj(robot):
    m = load_mujoco_spec(robot.profile).compile()
    return m, JointMap.build(m, list(robot.joints))


def test_dimensions_and_mass(robot, mj):
    m, _ = mj
    assert (robot.nq, robot.nv) == (39, 38)
    assert (m.nq, m.nv) == (39, 38)
    assert pin.computeTotalMass(robot.model) == pytest.approx(TALOS_MASS, abs=1e-3)
    assert float(np.sum(m.body_mass)) == pytest.approx(TALOS_MASS, abs=1e-3)


def test_half_sitting_stands_on_the_soles(robot):
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, robot.q_reference)
    for sole in ("left_sole", "right_sole"):
        assert data.oMf[robot.frame_id(sole)].translation[2] == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("seed", range(5))
def test_forward_kinematics_agree(robot, mj, seed):
    m, jmap = mj
    lo, hi = robot.position_limits
    np.random.seed(seed)  # pinocchio's randomConfiguration draws from numpy's global generator
    q = pin.randomConfiguration(robot.model, np.maximum(lo, -2.0), np.minimum(hi, 2.0))
    d = mujoco.MjData(m)
    jmap.to_mujoco_qpos(q, d.qpos)
    mujoco.mj_kinematics(m, d)
    pd = robot.create_data()
    pin.framesForwardKinematics(robot.model, pd, q)
    for link in (
        "right_sole_link",
        "left_sole_link",
        "gripper_right_base_link",
        "head_2_link",
        "arm_left_7_link",
        "torso_2_link",
        "base_link",
    ):
        oMf = pd.oMf[robot.frame_id(link)]
        np.testing.assert_allclose(d.body(link).xpos, oMf.translation, atol=1e-9)
        np.testing.assert_allclose(d.body(link).xmat.reshape(3, 3), oMf.rotation, atol=1e-9)
    np.testing.assert_allclose(jmap.from_mujoco_qpos(d.qpos), q, atol=1e-12)


def test_profile_frames_are_in_the_model(robot):
    for name in (*robot.profile.frames, *robot.profile.cameras):
        robot.frame_id(name)


def test_left_camera_looks_forward_and_down_with_image_axes(robot):
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, robot.q_reference)
    R = data.oMf[robot.frame_id("left")].rotation
    down = np.radians(30.0)  # the mount's pitch (the torso leans 0.4 deg at half-sitting)
    np.testing.assert_allclose(R[:, 2], [np.cos(down), 0, -np.sin(down)], atol=0.01)  # optical axis
    np.testing.assert_allclose(R[:, 0], [0, -1, 0], atol=0.01)  # image x to the robot's right
    np.testing.assert_allclose(R[:, 1], [-np.sin(down), 0, -np.cos(down)], atol=0.01)  # image y


def test_unknown_names_list_choices(robot):
    with pytest.raises(ProfileError, match="groups: left_leg"):
        robot.group_v("spine")
    with pytest.raises(ProfileError, match="no joint 'knee'"):
        robot.joint("knee")
