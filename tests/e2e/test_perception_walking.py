"""Camera perception on the real robot (issue 5): rendered stereo images from Talos's head while
it walks and the ball drifts, and a ball that leaves the view and comes back."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.engine import RunOptions, TaskPlan, run_mission
from runtime.rules import Call, Compare, Const, Pop, Push, Rule, Succeed
from sotlang.compiler import compile_mission

MISSIONS = Path(__file__).resolve().parents[2] / "missions"


def options(out: Path) -> RunOptions:
    return RunOptions(out=out, video=False, frames=False, plots=False)  # dynamic, camera


@pytest.mark.slow
def test_the_estimate_is_within_2_cm_while_walking(tmp_path):
    """look_while_walking: a drifting ball 1.5-2.5 m ahead, the robot walking 2 m."""
    plan = compile_mission(sotlang.load(MISSIONS / "look_while_walking.sot"))
    summary = run_mission(plan, options(tmp_path))
    assert summary["outcome"] == "success"
    log = np.load(tmp_path / "log.npz")
    t = log["t"]
    err = np.linalg.norm(log["object/ball/estimate"] - log["object/ball/world"], axis=1)
    walking = (t > 1.6) & (t < t[-1] - 1.0)
    assert np.median(err[walking]) < 0.02
    assert log["base"][-1, 0] > 1.9  # it walked


@pytest.mark.slow
def test_the_track_recovers_when_the_ball_comes_back_into_view(tmp_path):
    """The head turns 70 deg away (the ball leaves the image) for 1.5 s, then back."""
    plan = compile_mission(sotlang.load(MISSIONS / "grasp_while_walking.sot"))
    time = Call("time")
    away = TaskPlan("away", "posture", {"group": "neck", "target": (0.0, 1.2)}, 4.0)
    plan = dataclasses.replace(
        plan,
        plans={"rest": dataclasses.replace(plan.plans["path"], kind="stand", args={})},
        tasks={
            "e_legs": TaskPlan("e_legs", "walk", {"plan": "rest"}, 10.0),
            "e_G": plan.tasks["e_G"],
            "away": away,
        },
        stack=("e_legs", "e_G"),
        rules=(
            Rule(Compare(">", time, Const(1.0)), (Pop(("e_G",)), Push("away")), line=1),
            Rule(Compare(">", time, Const(2.5)), (Pop(("away",)), Push("e_G")), line=2),
            Rule(Compare(">", time, Const(4.5)), (Succeed(),), line=3),
        ),
    )
    summary = run_mission(plan, options(tmp_path))
    assert summary["outcome"] == "success"
    log = np.load(tmp_path / "log.npz")
    t, seen = log["t"], np.isfinite(log["pixel/left/ball"][:, 0])
    assert not seen[(t > 1.8) & (t < 2.6)].any()  # out of the image
    assert seen[t > 3.5].any()
    err = np.linalg.norm(log["object/ball/estimate"] - log["object/ball/world"], axis=1)
    assert err[t > 3.5].max() < 0.02  # tracking again, within 2 cm
