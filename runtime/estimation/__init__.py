"""State estimation from the robot's own sensors (the robot port's readings).

:class:`BaseEstimator`: the floating base from leg kinematics anchored at the loaded foot and
the IMU's tilt, its velocity, the CoM and the ZMP of the soles' force sensors; the cameras'
poses follow from it and the encoders (:meth:`BaseEstimator.frame_pose`). :class:`GraspDetector`:
whether a gripper holds an object, from its joint and effort. Nothing here reads the simulation.
"""

from runtime.estimation.base import BaseEstimator
from runtime.estimation.estimate import RobotEstimate
from runtime.estimation.grasp import GraspDetector

__all__ = ["BaseEstimator", "GraspDetector", "RobotEstimate"]
