"""Holding from the gripper's own joint and effort: a stall short of closed, pushing."""

import numpy as np
import pytest

from runtime.estimation.grasp import GraspDetector
from runtime.port.records import GripperReading
from runtime.robots.profile import GraspSpec, GripperSpec, load_profile
from runtime.tasks.world import UnknownWorldName

SPEC = GripperSpec("g", "j", "f", 0.0, -1.0, GraspSpec(0.05, 0.05, 0.5, 0.05, 0.08))
DT = 0.005


def run(detector, trace, commands, objects, grip=(0.0, 0.0, 0.0)):
    """Feed (t, q, effort) readings; returns each tick's holding(g, ball)."""
    out = []
    for t, q, effort in trace:
        held = detector.update(
            {"g": GripperReading(t, q, effort)},
            commands,
            lambda: {k: np.asarray(v, float) for k, v in objects.items()},
            lambda g: np.asarray(grip, float),
        )
        out.append(held["g", "ball"])
    return out


def closing_on(q_stop, ticks=160):
    """A gripper closing at 1 rad/s from 0, blocked at ``q_stop``: its servo's effort grows
    10 N·m/rad of lag, to 1 N·m (the profile's servo), as the simulation's does."""
    trace, q, ref = [], 0.0, 0.0
    for k in range(ticks):
        ref -= DT
        q = max(ref, q_stop)
        trace.append((k * DT, q, max(-1.0, 10.0 * (ref - q))))
    return trace


def test_a_stall_short_of_closed_holds_the_nearest_object_after_the_settle_time():
    detector = GraspDetector({"g": SPEC}, ["ball", "cup"])
    trace = closing_on(-0.4)
    held = run(detector, trace, {"g": "close"}, {"ball": (0.02, 0, 0), "cup": (0.5, 0, 0)})
    first = held.index(True)
    blocked = next(k for k, (_, q, _) in enumerate(trace) if q == -0.4)
    pushing = next(k for k, (_, _, e) in enumerate(trace) if e <= -0.5)
    assert pushing > blocked
    assert trace[first][0] - trace[pushing][0] == pytest.approx(SPEC.grasp.settle, abs=DT)
    assert all(held[first:])
    assert detector.held == {("g", "ball"): True, ("g", "cup"): False}


def test_closing_on_nothing_or_an_object_out_of_reach_or_open_holds_nothing():
    assert not any(
        run(
            GraspDetector({"g": SPEC}, ["ball"]),
            closing_on(-2.0),
            {"g": "close"},
            {"ball": (0, 0, 0)},
        )
    )
    far = run(
        GraspDetector({"g": SPEC}, ["ball"]),
        closing_on(-0.4),
        {"g": "close"},
        {"ball": (0.2, 0, 0)},
    )
    assert not any(far)  # stalled on something, but no known object within reach
    opened = run(
        GraspDetector({"g": SPEC}, ["ball"]), closing_on(-0.4), {"g": "open"}, {"ball": (0, 0, 0)}
    )
    assert not any(opened)


def test_holding_ends_when_the_fingers_close_on_or_the_gripper_opens():
    detector = GraspDetector({"g": SPEC}, ["ball"])
    trace = closing_on(-0.4)
    assert run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)})[-1]
    t0 = trace[-1][0]
    slip = [(t0 + (k + 1) * DT, -0.4 - 0.01 * (k + 1), -1.0) for k in range(20)]  # it slips out
    after = run(detector, slip, {"g": "close"}, {"ball": (0, 0, 0)})
    assert after[-1] is False and after.index(False) * DT <= SPEC.grasp.settle + DT
    detector = GraspDetector({"g": SPEC}, ["ball"])
    assert run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)})[-1]
    assert run(detector, [(t0 + DT, -0.4, -1.0)], {"g": "open"}, {"ball": (0, 0, 0)}) == [False]


def test_an_unknown_pair_names_the_valid_ones():
    detector = GraspDetector({"g": SPEC}, ["ball"])
    with pytest.raises(UnknownWorldName, match="grippers: g"):
        detector.holding("hand", "ball")
    with pytest.raises(UnknownWorldName, match="objects: ball"):
        detector.holding("g", "cup")


# The right gripper's joint (rad) every control tick (5 ms) from t = 6.100 s in run 30 of
# `sotlang sweep missions/grasp_while_walking.sot --runs 100 --vary ball.at=±10cm --seed 1`,
# its effort saturated at -1 N·m throughout. Both runs of it are the same to 6.205 s: the fingers
# stop at -0.2015 rad on the ball from 6.130 s, the jaws squeezing it at 5-8 N each. TORN is the
# run whose detector (then 0.05 s of stall) said holding at 6.180 s: the rules popped the arm's
# tasks, the arm moved while the person's hand still held the ball, and the fingers were pulled
# on at 6.210 s; the contact truth never said holding. HELD is the run whose arm waited: the
# contact truth said holding at 6.230 s (0.1 s of firm grip) and the hand let go.
TORN = [
    -0.19889, -0.19951, -0.20004, -0.20056, -0.20089, -0.20117, -0.20150, -0.20148, -0.20147,
    -0.20147, -0.20148, -0.20149, -0.20150, -0.20151, -0.20151, -0.20152, -0.20152, -0.20152,
    -0.20152, -0.20152, -0.20151, -0.20149, -0.20200, -0.20275, -0.20487, -0.20635, -0.21092,
    -0.21255, -0.21302, -0.21199, -0.21192, -0.21333,
]  # fmt: skip
HELD = [
    -0.19889, -0.19951, -0.20004, -0.20056, -0.20089, -0.20117, -0.20150, -0.20148, -0.20147,
    -0.20147, -0.20148, -0.20149, -0.20150, -0.20151, -0.20151, -0.20152, -0.20152, -0.20153,
    -0.20153, -0.20153, -0.20154, -0.20154, -0.20154, -0.20154, -0.20154, -0.20154, -0.20154,
    -0.20153, -0.20152, -0.20152, -0.20151, -0.20151, -0.20151, -0.20150, -0.20150, -0.20149,
    -0.20149, -0.20149, -0.20148, -0.20148, -0.20148,
]  # fmt: skip
HELD_TRUTH = 6.230  # s, the contact truth's rising edge in the HELD run


def recorded(qs, t0=6.1):
    return [(t0 + k * DT, q, -1.0) for k, q in enumerate(qs)]


def talos_gripper():
    return load_profile("talos").grippers["right_gripper"]


def test_a_grip_torn_out_before_it_is_established_is_not_holding():
    """A 0.075 s stall on the ball is not yet a grasp: reported, the rules move the arm and
    tear it out of the jaws (run 30's failure)."""
    detector = GraspDetector({"g": talos_gripper()}, ["ball"])
    assert not any(run(detector, recorded(TORN), {"g": "close"}, {"ball": (0.0, 0.0, 0.0)}))


def test_a_recorded_grip_is_holding_within_50_ms_of_the_contact_truth():
    detector = GraspDetector({"g": talos_gripper()}, ["ball"])
    trace = recorded(HELD)
    held = run(detector, trace, {"g": "close"}, {"ball": (0.0, 0.0, 0.0)})
    first = trace[held.index(True)][0]
    assert HELD_TRUTH - 1e-9 <= first <= HELD_TRUTH + 0.05
    assert all(held[held.index(True) :])
