"""Helpers shared by the simulation tests (conftest puts this folder on the import path)."""

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel


def grasp_point(
    robot: RobotModel, gripper: str = "right_gripper", depth: float = 0.0
) -> np.ndarray:
    """Where a 4 cm ball is grasped at half-sitting: the grip frame's origin (the profile puts it
    deep in the hand, where closing wraps the fingers around the ball), or ``depth`` (m) further
    out along the frame's Z."""
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, robot.q_reference)
    frame = data.oMf[robot.frame_id(robot.profile.grippers[gripper].frame)]
    return frame.translation + depth * frame.rotation[:, 2]


def half_sitting(sim) -> np.ndarray:
    """The controlled-joint references (30,) of the profile's posture."""
    return sim.robot.q_reference[sim.controlled_q].copy()
