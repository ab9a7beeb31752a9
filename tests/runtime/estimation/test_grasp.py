"""Holding from the gripper's own joint and effort: a stall short of closed, pushing."""

import numpy as np
import pytest

from runtime.estimation.grasp import GraspDetector
from runtime.port.records import GripperReading
from runtime.robots.profile import GraspSpec, GripperJoint, GripperSpec, load_profile
from runtime.tasks.world import UnknownWorldName

SPEC = GripperSpec(
    "g", (GripperJoint("j", 0.0, -1.0),), "f", GraspSpec(0.05, 0.05, 0.5, 0.05, 0.08)
)
DT = 0.005


def run(detector, trace, commands, objects, grip=(0.0, 0.0, 0.0), wrist=None, turn=None):
    """Feed (t, q, effort) readings, with ``wrist(t)``'s force (3,) N in the sensor's axes if
    given and ``turn(t)`` the sensor's orientation (3, 3) (default: the world's axes); returns
    each tick's holding(g, ball)."""
    out = []
    for t, q, effort in trace:
        force = None if wrist is None else np.asarray(wrist(t), float)
        rotation = np.eye(3) if turn is None else turn(t)
        held = detector.update(
            {"g": GripperReading(t, np.atleast_1d(q), np.atleast_1d(effort), force)},
            commands,
            lambda: {k: np.asarray(v, float) for k, v in objects.items()},
            lambda g: np.asarray(grip, float),
            lambda g, rotation=rotation: rotation,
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


HAND = np.array([0.0, 0.0, 12.6])  # N: a 1.28 kg hand held up, in the world's axes
WRIST = GripperSpec(
    "g", (GripperJoint("j", 0.0, -1.0),), "f", GraspSpec(0.05, 0.05, 0.5, 0.05, 0.08, 5.0)
)


def test_a_stall_while_the_arm_pushes_on_the_persons_hold_is_established_once_they_let_go():
    """The fingers jam the ball against the palm from 0.1 s; the arm pushes 40 N on the
    person's hold until the person lets go at 0.5 s; then the hand carries the ball (1 N)."""
    trace = closing_on(-0.1, ticks=200)

    def wrist(t):
        return HAND + ((40.0, 0.0, 0.0) if 0.1 <= t < 0.5 else (0.0, 0.0, 1.0) if t >= 0.5 else 0)

    detector = GraspDetector({"g": WRIST}, ["ball"], {"g": 12.6})
    held = run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)}, wrist=wrist)
    first = trace[held.index(True)][0]
    assert first == pytest.approx(0.5, abs=1e-9)  # the first reading after the release
    assert all(held[held.index(True) :])
    # without a wrist the stall alone holds once it has settled, the person's hold or not
    plain = run(GraspDetector({"g": SPEC}, ["ball"]), trace, {"g": "close"}, {"ball": (0, 0, 0)})
    assert trace[plain.index(True)][0] < 0.5


def about_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_the_hand_turning_while_the_stall_waits_is_not_a_push():
    """The hand turns 40 degrees while the arm pushes on the person's hold: its own weight
    turns in the sensor's axes by 8.6 N, which the world's axes undo; the grip is established
    once the person lets go, and only by the world's axes."""
    trace = closing_on(-0.1, ticks=200)
    weight = HAND

    def turn(t):
        return about_x(np.radians(40.0) * min(max((t - 0.2) / 0.4, 0.0), 1.0))

    def wrist(t):  # the sensor's reading: Rᵀ (weight + the push or the ball's 1 N)
        push = (40.0, 0.0, 0.0) if 0.1 <= t < 0.5 else (0.0, 0.0, 1.0) if t >= 0.5 else 0.0
        return turn(t).T @ (weight + push)

    def held(turn):
        detector = GraspDetector({"g": WRIST}, ["ball"], {"g": 12.6})
        return run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)}, wrist=wrist, turn=turn)

    world = held(turn)
    assert trace[world.index(True)][0] == pytest.approx(0.5, abs=1e-9)
    assert not any(held(None))  # the sensor's own axes: the hand's turned weight is a push


def test_an_established_grip_is_kept_when_the_hand_turns():
    """Once held, the wrist's force may change (the hand's own weight turning in the sensor's
    axes as the arm carries the ball away): the stall alone keeps the grip."""
    trace = closing_on(-0.1, ticks=200)

    def wrist(t):
        return HAND if t < 0.6 else HAND + np.array([9.0, 0.0, 3.0])

    detector = GraspDetector({"g": WRIST}, ["ball"], {"g": 12.6})
    held = run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)}, wrist=wrist)
    assert held[-1] and all(held[held.index(True) :])


# The right wrist's force (N, in the world's axes) in run 66 of the sweep above, the fingers
# stalled at -0.21 rad: JAM from 5.324 s, when the stall alone said holding (without the wrist
# check the rules then moved the arm away and the ball stayed with the person: the fingers had
# jammed it against the palm while the person still held it); RELEASE from 6.884 s, when the arm
# had gone on servoing, the ball had seated between the jaws and the person let go at 6.895 s
# (the contact truth's rising edge). The hand below the sensor weighs 1.28407 kg (its URDF).
TALOS_HAND = 1.28407 * 9.81
JAM = [(38.091, 8.258, 15.775), (38.255, 8.328, 15.999), (38.441, 8.355, 16.231),
       (38.671, 8.339, 16.422), (38.836, 8.286, 16.562), (39.006, 8.261, 16.662)]  # fmt: skip
RELEASE = [(39.594, -6.502, -0.780), (38.880, -6.468, -0.329), (38.512, -6.555, -0.526),
           (37.959, -6.612, -0.634), (6.739, -1.232, 6.948), (4.655, -1.101, 8.096),
           (3.247, -0.917, 8.977)]  # fmt: skip


def test_run_66s_jammed_fingers_are_not_holding_and_its_release_is():
    def grip(forces, t0):
        detector = GraspDetector({"g": talos_gripper()}, ["ball"], {"g": TALOS_HAND})
        trace = [(t0 - 0.2 + k * DT, -0.21, -1.0) for k in range(40 + len(forces))]
        start = len(trace) - len(forces)

        def wrist(t):  # the first recorded force until t0, then one per tick
            return forces[max(0, round((t - t0) / DT))]

        held = run(detector, trace, {"g": "close"}, {"ball": (0, 0, 0)}, wrist=wrist)
        return held[start:], [t for t, _, _ in trace[start:]]

    jam, _ = grip(JAM, 5.324)
    assert not any(jam)
    release, times = grip(RELEASE, 6.884)
    first = times[release.index(True)]
    assert first == pytest.approx(6.914)  # 19 ms after the contact truth's 6.895 s


THREE_FINGERS = GripperSpec(
    "g",
    (
        GripperJoint("thumb", 0.0, 0.0),
        GripperJoint("index", 0.0, 1.5),
        GripperJoint("mid", 0.0, -1.5),
    ),
    "f",
    GraspSpec(0.05, 0.05, 0.5, 0.05, 0.08),
)


def test_a_hand_holds_once_every_finger_that_closes_has_stopped_on_the_object():
    """Three joints: a thumb that does not move (open = closed, never tested), two fingers that
    close in opposite directions. The index stops on the ball at once; while the middle finger
    still closes the hand does not hold; once it stops too, short of closed and pushing, it
    does (after settle), and the fingers' stop alone is not enough without effort."""
    detector = GraspDetector({"g": THREE_FINGERS}, ["ball"])
    out = []
    for k in range(80):
        t = k * DT
        mid = -min(0.01 * k, 0.4)  # blocked at -0.4 after 40 ticks
        q = np.array([0.7, 0.6, mid])  # the thumb wherever it is
        effort = np.array([0.0, 1.0, -1.0 if k >= 40 else -0.2])  # the middle pushes once blocked
        held = detector.update(
            {"g": GripperReading(t, q, effort)},
            {"g": "close"},
            lambda: {"ball": np.zeros(3)},
            lambda g: np.zeros(3),
        )
        out.append(held["g", "ball"])
    first = out.index(True)
    assert 40 < first <= 40 + round(0.05 / DT) + 2 and all(out[first:])
