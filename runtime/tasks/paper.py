"""The paper's stack (Mansard et al., ICRA 2007, §III and Fig. 2) as tasks for a robot.

``e_walk > e_chest > e_G > e_θ > e_vert > e_3D`` with the gains of the showcase mission
(DESIGN §3.1): 12 + 2 + 2 + 2 + 3 + 3 rows. Used by the benchmark, the tests and scripts.
"""

from __future__ import annotations

import numpy as np

from runtime.robots.model import RobotModel
from runtime.robots.state import KinematicState
from runtime.tasks.base import Task, make_task
from runtime.tasks.world import StaticWorld
from runtime.walking.reference import LegReference

__all__ = ["PAPER_GAINS", "PAPER_STACK", "paper_tasks", "paper_world"]

PAPER_STACK = ("e_walk", "e_chest", "e_G", "e_theta", "e_vert", "e_3D")
PAPER_GAINS = {
    "e_walk": 10.0,
    "e_chest": 5.0,
    "e_G": 4.0,
    "e_theta": 3.0,
    "e_vert": 2.0,
    "e_3D": 3.0,
}


def paper_tasks(robot: RobotModel, obj: str = "ball", plan: str = "path") -> dict[str, Task]:
    """The six tasks of the paper's stack, by name, in priority order."""
    return {
        "e_walk": make_task("walk", robot, plan=plan),
        "e_chest": make_task("posture", robot, group="torso", target=0.0),
        "e_G": make_task("center", robot, object=obj, camera="left"),
        "e_theta": make_task("gripper_axis", robot, gripper="right_gripper", object=obj),
        "e_vert": make_task("vertical", robot, gripper="right_gripper"),
        "e_3D": make_task("position", robot, frame="right_gripper", target=obj),
    }


def paper_world(
    state: KinematicState,
    ball: np.ndarray | None = None,
    obj: str = "ball",
    plan: str = "path",
) -> StaticWorld:
    """A world for the paper's stack: the ball (default 0.9 m ahead of the left camera, a little
    off the image centre: x = 0.06, y = 0.11) and a standing leg reference at the current legs."""
    if ball is None:
        cam = state.placement("left")
        ball = cam.translation + cam.rotation @ np.array([0.05, 0.1, 0.9])
    legs = state.group_positions("legs")
    ref = LegReference(legs.copy(), np.zeros(legs.size), "double", state.support_foot)
    return StaticWorld({obj: np.asarray(ball, dtype=float)}, {plan: ref})
