"""The video's camera: on the side of the hand that acts, at a distance in proportion to the
robot."""

from __future__ import annotations

import numpy as np
import pytest
from engine_plans import look_plan

from runtime.engine import RunOptions, TaskPlan
from runtime.engine.plan import PhasePlan
from runtime.engine.setup import build_components, initial_posture
from runtime.engine.view import FRAMING, external_view, side_of, watched_frame
from runtime.errors import RuntimeFault
from runtime.robots.model import load_robot
from runtime.rules import Call, Close, Compare, Const, Rule


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


def _closing(gripper: str) -> Rule:
    return Rule(Compare(">", Call("time"), Const(1.0)), (Close(gripper),), line=20)


def _reach(gripper: str) -> dict[str, TaskPlan]:
    return {"e_3D": TaskPlan("e_3D", "position", {"frame": gripper, "target": "ball"}, 3.0)}


def test_the_view_watches_the_gripper_a_rule_closes(robot):
    q0 = initial_posture(robot)
    for gripper, side in (("right_gripper", "right"), ("left_gripper", "left")):
        plan = look_plan(rules=(_closing(gripper),), tasks=_reach("left_gripper"))
        assert watched_frame(plan, robot) == gripper
        view = external_view(plan, robot, q0)
        assert view.side == side
        assert (view.offset[1] < 0) == (side == "right")


def test_a_phase_entry_that_closes_a_gripper_counts_too(robot):
    entry = PhasePlan("grasp", entry=(Close("right_gripper"),))
    plan = look_plan(rules=(), phases={"grasp": entry})
    assert watched_frame(plan, robot) == "right_gripper"


def test_the_mission_s_view_frame_comes_first(robot):
    plan = look_plan(rules=(_closing("right_gripper"),), view="left_gripper")
    assert watched_frame(plan, robot) == "left_gripper"
    assert external_view(plan, robot, initial_posture(robot)).side == "left"


def test_without_a_close_the_first_gripper_a_task_moves_is_watched(robot):
    plan = look_plan(rules=(), tasks=_reach("right_gripper"))
    assert watched_frame(plan, robot) == "right_gripper"
    assert external_view(plan, robot, initial_posture(robot)).side == "right"


def test_no_gripper_or_a_frame_on_the_midline_keeps_the_left_view(robot):
    q0 = initial_posture(robot)
    assert watched_frame(look_plan(rules=()), robot) is None
    assert side_of(robot, "head", q0) is None
    assert side_of(robot, "right_shoulder", q0) == "right"
    for plan in (look_plan(rules=()), look_plan(view="head")):
        assert external_view(plan, robot, q0).side == "left"


def test_an_unknown_view_frame_names_the_frames(robot):
    with pytest.raises(RuntimeFault, match=r"unknown frame 'rigth_gripper'.*right_gripper"):
        watched_frame(look_plan(view="rigth_gripper"), robot)


def test_the_camera_stands_in_proportion_to_the_robot_s_height(robot):
    """FRAMING in CoM heights: Talos's CoM stands 0.877 m above the floor at the start."""
    view = external_view(
        look_plan(rules=(_closing("right_gripper"),)), robot, initial_posture(robot)
    )
    height = 0.8767
    np.testing.assert_allclose(
        view.offset, (FRAMING[0] * height, -FRAMING[1] * height, FRAMING[2] * height), atol=1e-3
    )


def test_a_run_s_camera_is_on_the_side_of_the_hand_that_grasps(tmp_path):
    """Built for a run, the external camera is to the robot's right of its CoM (world y < the
    CoM's) when the right hand grasps, and looks at it."""
    plan = look_plan(rules=(_closing("right_gripper"),))
    options = RunOptions(out=tmp_path, mode="kinematic", perception="oracle", video=False)
    sim = build_components(plan, options).sim
    camera = sim.camera_pose("external")
    com = sim.com()
    assert camera.translation[1] < com[1] - 1.0
    towards = (com - camera.translation) / np.linalg.norm(com - camera.translation)
    assert towards @ camera.rotation[:, 2] > 0.99  # the optical axis points at the CoM
