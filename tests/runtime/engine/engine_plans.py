"""A small mission plan built directly with runtime values (no language), for engine tests."""

from __future__ import annotations

import dataclasses

from runtime.engine import MissionPlan, ObjectPlan, TaskPlan, WalkPlanSpec
from runtime.rules import Call, Close, Compare, Const, Fail, Log, Pop, Push, Rule, Succeed


def look_plan(**changes) -> MissionPlan:
    """Talos stands and centres a still ball in its left camera; rules exercise the actions."""
    time = Call("time")
    plan = MissionPlan(
        name="look",
        robot="talos",
        control_hz=200.0,
        cameras=("left", "right"),
        camera_hz=30.0,
        seed=4,
        objects=(ObjectPlan("ball", 0.04, "red", (0.9, -0.2, 1.0)),),
        motions={},
        plans={"rest": WalkPlanSpec("rest", "stand")},
        tasks={
            "e_legs": TaskPlan("e_legs", "walk", {"plan": "rest"}, 10.0),
            "e_G": TaskPlan("e_G", "center", {"object": "ball", "camera": "left"}, 4.0),
            "e_chest": TaskPlan("e_chest", "posture", {"group": "torso", "target": 0.0}, 5.0),
        },
        stack=("e_legs", "e_G"),
        rules=(
            Rule(Compare(">", time, Const(0.2)), (Push("e_chest", after="e_legs"),), line=10),
            Rule(Compare(">", time, Const(0.3)), (Push("e_chest"), Log("hello")), line=11),
            Rule(Compare(">", time, Const(0.5)), (Pop(("e_chest", "e_3D_absent")),), line=12),
            Rule(Compare(">", time, Const(0.8)), (Succeed(),), line=13),
            Rule(Compare(">", time, Const(0.8)), (Fail("too late"),), line=14),
            Rule(Compare(">", time, Const(0.6)), (Close("left_gripper"),), line=15),
            Rule(Compare(">", time, Const(0.7)), (Close("left_gripper"),), line=16),
        ),
        smooth_rate=10.0,
    )
    return dataclasses.replace(plan, **changes)
