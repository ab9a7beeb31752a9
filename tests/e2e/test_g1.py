"""The paper's scenario on Unitree G1 (missions/g1_grasp_while_walking.sot): the whole
controller on the second robot, its three-finger hand, its waist turning the camera, in the
kinematic world with the oracle perception and in the default run (MuJoCo physics, rendered
stereo images, the estimator in the loop). What the run did is checked from its directory
(tests/e2e/intent.py), not from its outcome."""

from __future__ import annotations

from pathlib import Path

import intent
import pytest

import sotlang

MISSION = Path(__file__).resolve().parents[2] / "missions" / "g1_grasp_while_walking.sot"


@pytest.fixture(
    scope="module",
    params=[("kinematic", "oracle"), ("dynamic", "camera")],
    ids=["kinematic-oracle", "dynamic-camera"],
)
def g1_run(request, tmp_path_factory):
    mode, perception = request.param
    out = tmp_path_factory.mktemp(f"g1-{mode}")
    sotlang.run(MISSION, out=out, mode=mode, perception=perception, video=False, progress=False)
    return intent.Run(out)


@pytest.mark.slow
def test_g1_walks_its_path_and_ends_holding_the_ball_in_its_right_hand(g1_run):
    assert g1_run.outcome == "success", g1_run.summary["reason"]
    assert g1_run.robot == "g1" and g1_run.summary["held_by"] == {"ball": "right_hand"}
    for verdict in (
        intent.ended_at(g1_run, 1.8, 0.0, within=0.1),
        intent.held(g1_run, "right_hand", "ball", within=0.03),
        intent.did_not_fall(g1_run, min_height=0.7),  # its pelvis stands at 0.76 m
    ):
        assert verdict, verdict.message


@pytest.mark.slow
def test_g1_keeps_the_ball_centred_with_its_waist_before_the_hand_closes(g1_run):
    """e_G is in the stack until the hand closes: the ball stays near the centre of the left
    image (320 x 180 px: the profile's), though G1 has no neck."""
    verdict = intent.looked_at(g1_run, "left", "ball", task="e_G", within_px=10.0)
    assert verdict, verdict.message
    assert intent.image_centre(g1_run, "left") == (160.0, 90.0)
    close = intent.event_time(g1_run, "close")
    holding = next(e["t"] for e in g1_run.events if e["action"] == "holding")
    assert close < holding < close + 1.0  # the Dex3 closes in 0.35 s, then the stall settles
