"""The controller runs on its own sensors: the simulation's truth is logged, never asked.

A standing grasp (grasp, hold 0.5 s, let go) with the simulation's contact-based ``holding``
and its base pose made to fail if anyone calls them: the rules' ``holding`` is the grasp
detector's (the gripper stalls on the ball), the base is the estimator's, and the summary says
how far both were from the truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.io import read_events
from runtime.sim.simulation import Simulation

MISSION = Path(__file__).parent / "fixtures" / "grasp_and_release.sot"


def _refused(*args, **kwargs):
    raise AssertionError("the controller asked the simulation for its ground truth")


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["kinematic", "dynamic"])
def test_a_grasp_runs_on_the_grippers_sensors_and_the_estimated_base(tmp_path, monkeypatch, mode):
    monkeypatch.setattr(Simulation, "holding", _refused)
    monkeypatch.setattr(Simulation, "base_pose", property(_refused))
    summary = sotlang.run(
        MISSION, out=tmp_path, mode=mode, perception="oracle", video=False, progress=False
    )
    assert summary["outcome"] == "success", summary["reason"]
    events = read_events(tmp_path / "events.jsonl")
    held = next(e["t"] for e in events if e["action"] == "holding")
    released = next(e["t"] for e in events if e["action"] == "released")
    assert released - held == pytest.approx(0.5, abs=0.02)
    estimation = summary["estimation"]
    assert estimation["base_position_error_m"]["max"] < 0.005
    assert estimation["tilt_error_deg"]["max"] < 0.2
    (grasp,) = estimation["grasp_detection"]
    assert grasp["detected_t"] == pytest.approx(held)
    # the contacts' truth and the detector, apart: the kinematic world's truth is the first
    # touch of both jaws, the detector's grip waits for the servo's effort to build (≈ 0.05 s)
    # and for the profile's settle (Talos: 0.1 s)
    assert abs(grasp["latency_s"]) < 0.2
    log = np.load(tmp_path / "log.npz")
    detected = log["grasp/right_gripper/ball"]
    truth = log["grasp_truth/right_gripper/ball"]
    assert detected.any() and truth.any()
    assert log["base/estimate"].shape == log["base"].shape
