"""The finger linkage freed from the reduced URDF's mimic joints, and which way it closes."""

import mujoco
import numpy as np
import pytest

from runtime.sim.grippers import mimic_joints, read_urdf
from runtime.sim.scene import build_scene


@pytest.fixture(scope="module")
def scene(robot):
    return build_scene(robot.profile)


def test_each_gripper_has_six_mimic_joints(robot):
    urdf = read_urdf(robot.profile)
    for gripper in robot.profile.grippers.values():
        (joint,) = gripper.joint_names
        mimics = mimic_joints(urdf, joint)
        assert len(mimics) == 6
        assert sorted(m.multiplier for m in mimics) == [-1.0] * 5 + [1.0]
        assert all(m.axis == (1.0, 0.0, 0.0) for m in mimics)


def test_mimic_joints_are_coupled_in_mujoco_only(scene, robot):
    m = scene.model
    assert "gripper_right_fingertip_1_joint" not in robot.joints  # Pinocchio: still fixed
    joint_eqs = [e for e in range(m.neq) if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT]
    assert len(joint_eqs) == 12
    e = m.equality("mimic:gripper_right_fingertip_1_joint").id
    assert m.eq_obj2id[e] == m.joint("gripper_right_joint").id
    np.testing.assert_allclose(m.eq_data[e, :2], [0.0, -1.0])


def _jaw_gap(scene, robot, q_gripper: float) -> float:
    """Distance (m) between the single fingertip and the double fingertips' mid-point."""
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[m.joint("gripper_right_joint").qposadr[0]] = q_gripper
    for e in range(m.neq):
        if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
            follower = m.jnt_qposadr[m.eq_obj1id[e]]
            leader = m.jnt_qposadr[m.eq_obj2id[e]]
            d.qpos[follower] = m.eq_data[e, 0] + m.eq_data[e, 1] * d.qpos[leader]
    mujoco.mj_kinematics(m, d)
    tip = [d.body(f"gripper_right_fingertip_{i}_link").xpos for i in (1, 2, 3)]
    return float(np.linalg.norm(tip[2] - 0.5 * (tip[0] + tip[1])))


def test_negative_gripper_angle_closes(scene, robot):
    """Talos closes towards its lower limit: the profile's ``closed`` must be negative."""
    gaps = [_jaw_gap(scene, robot, q) for q in (0.0, -0.3, -0.6)]
    assert gaps[0] > gaps[1] > gaps[2]
    for g in robot.profile.grippers.values():
        assert all(j.closed < j.open <= 0.0 for j in g.joints)
