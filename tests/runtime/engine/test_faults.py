"""Injected faults reach the run: occlusions blind the cameras, pushes and torque noise move
the robot, and each is seeded and recorded in the summary."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from engine_plans import look_plan

from runtime.engine import RunOptions, run_mission
from runtime.errors import RuntimeFault
from runtime.faults import Faults, PushFault
from runtime.rules import Call, Compare, Const, Rule, Succeed


def quick(t_end: float):
    return look_plan(rules=(Rule(Compare(">", Call("time"), Const(t_end)), (Succeed(),), line=1),))


def run(tmp_path, plan, **options):
    opts = RunOptions(out=tmp_path, video=False, frames=False, plots=False, **options)
    return run_mission(plan, opts), np.load(tmp_path / "log.npz")


def test_faults_are_validated():
    with pytest.raises(RuntimeFault, match=r"drop_rate=1\.2"):
        Faults(drop_rate=1.2)
    with pytest.raises(RuntimeFault, match="occlusion"):
        Faults(occlusions=((2.0, 1.0),))
    with pytest.raises(RuntimeFault, match="push"):
        PushFault(1.0, (0.0, 0.1, 0.0), duration=0.0)


@pytest.mark.parametrize("perception", ["camera", "oracle"])
def test_an_occlusion_hides_the_objects_and_the_filter_coasts(tmp_path, perception):
    faults = Faults(occlusions=((0.3, 0.6),))
    summary, log = run(tmp_path, quick(0.9), mode="kinematic", perception=perception, faults=faults)
    assert summary["outcome"] == "success"
    assert summary["faults"]["occlusions_s"] == [[0.3, 0.6]]
    t, px = log["t"], log["pixel/left/ball"]  # logged when the frame reaches the filter
    seen, late = np.isfinite(px[:, 0]), RunOptions.vision_latency
    assert not seen[(t >= 0.3 + late) & (t < 0.6 + late)].any()
    assert seen[t < 0.3 + late].any() and seen[t >= 0.6 + late].any()
    est, true = log["object/ball/estimate"], log["object/ball/world"]
    assert np.linalg.norm(est - true, axis=1).max() < 0.01  # a still ball: the filter holds it


def test_a_push_moves_the_base_and_torque_noise_shakes_it(tmp_path):
    plan = dataclasses.replace(quick(0.6), stack=("e_legs",))
    _, calm = run(tmp_path / "calm", plan, perception="oracle")
    push = Faults(pushes=(PushFault(0.2, (0.0, 0.15, 0.0), 0.05),))
    summary, pushed = run(tmp_path / "push", plan, perception="oracle", faults=push)
    assert summary["fell"] is False
    lateral = pushed["base"][:, 1] - calm["base"][:, 1]
    assert abs(lateral[pushed["t"] < 0.2]).max() < 1e-9  # nothing before the push
    assert lateral.max() > 0.003  # the base was pushed towards +y
    _, noisy = run(
        tmp_path / "noise", plan, perception="oracle", faults=Faults(actuator_noise=0.02)
    )
    _, again = run(
        tmp_path / "again", plan, perception="oracle", faults=Faults(actuator_noise=0.02)
    )
    assert not np.array_equal(noisy["q"], calm["q"])
    np.testing.assert_array_equal(noisy["q"], again["q"])  # seeded


def test_forces_in_a_kinematic_world_are_refused(tmp_path):
    push = Faults(pushes=(PushFault(0.1, (0.0, 0.1, 0.0)),))
    summary, _ = run(tmp_path, quick(0.2), mode="kinematic", perception="oracle", faults=push)
    assert summary["outcome"] == "error" and "dynamic mode" in summary["reason"]


def test_a_frame_reaches_the_filter_after_the_vision_latency_and_the_fault_adds_to_it(tmp_path):
    firsts = {}
    for name, faults in (("default", Faults()), ("late", Faults(latency=0.05))):
        summary, log = run(
            tmp_path / name, quick(0.3), mode="kinematic", perception="oracle", faults=faults
        )
        seen = np.flatnonzero(np.isfinite(log["pixel/left/ball"][:, 0]))
        firsts[name] = float(log["t"][seen[0]])  # the frame captured at t = 0 arrives then
        assert summary["perception_stats"]["noise"]["latency_s"] == pytest.approx(
            RunOptions.vision_latency + faults.latency
        )
    assert firsts["default"] == pytest.approx(RunOptions.vision_latency)
    assert firsts["late"] == pytest.approx(RunOptions.vision_latency + 0.05)
    with pytest.raises(RuntimeFault, match="vision_latency must be ≥ 0 s"):
        RunOptions(out=tmp_path, vision_latency=-0.01)
