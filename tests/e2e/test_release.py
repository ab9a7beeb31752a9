"""A grasped ball is carried with the hand while held and handed back to the world filter when
the gripper opens (runtime/perception/held.py), in full physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.io import read_events

MISSION = Path(__file__).parent / "fixtures" / "grasp_and_release.sot"


@pytest.mark.slow
def test_the_estimate_rides_with_the_hand_and_is_handed_back_on_release(tmp_path):
    summary = sotlang.run(MISSION, out=tmp_path, perception="oracle", video=False, progress=False)
    assert summary["outcome"] == "success" and summary["held"] == []
    events = read_events(tmp_path / "events.jsonl")
    held = next(e["t"] for e in events if e["action"] == "holding")
    released = next(e["t"] for e in events if e["action"] == "released")
    assert released - held == pytest.approx(0.5, abs=0.02)
    log = np.load(tmp_path / "log.npz")
    t, estimate = log["t"], log["object/ball/estimate"]
    error = np.linalg.norm(estimate - log["object/ball/world"], axis=1)
    assert error[(t > held + 0.1) & (t < released)].max() < 0.03
    k = int(np.searchsorted(t, released))
    assert np.linalg.norm(estimate[k] - estimate[k - 1]) < 0.01  # the world track starts there
    assert np.median(error[t > released + 1.0]) < 0.01  # and tracks the ball again
    counts = summary["perception_stats"]["objects"]["ball"]["held"]
    assert counts["stereo"] > 10 and counts["gated"] <= 2
