"""New-user missions with phases, timers, bracketed durations, time limits, chained walks and
relative targets (tests/e2e/corpus/p_*.sot), each run once (kinematic world, oracle
perception: fast) and judged by what the robot did, read from its run directory
(tests/e2e/intent.py): the phases entered and when, where the base and the hand went, what was
held, which joints stayed still, and the expected outcome.

Where the product breaks a mission's intent or says something untrue, the test keeps the honest
assertion and is an expected failure (strict: it flips when the product is fixed).
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from intent import (
    Run,
    Verdict,
    decays_at,
    did_not_fall,
    ended_at,
    ended_facing,
    event_time,
    final_error_below,
    frame_positions,
    gripper_positions,
    group_held_still,
    hand_near_point,
    held,
    honest,
    looked_at,
    moved,
    never_turned,
    phase_entries,
    phase_span,
    phases_in_order,
    why_contradictions,
)

import sotlang

CORPUS = Path(__file__).resolve().parent / "corpus"
ROOT = Path(__file__).resolve().parents[2]
MISSIONS = sorted(CORPUS.glob("p_*.sot"))
DT = 0.005  # s: every p_ mission runs at 200 Hz
TICK = DT + 1e-9

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each mission is run at most once for the whole module, whichever tests ask for it."""
    done: dict[str, Run] = {}
    root = tmp_path_factory.mktemp("p_runs")

    def get(name: str) -> Run:
        if name not in done:
            out = root / name
            sotlang.run(
                CORPUS / f"{name}.sot",
                out=out,
                mode="kinematic",
                perception="oracle",
                video=False,
                progress=False,
            )
            done[name] = Run(out)
        return done[name]

    return get


def expect(run: Run, outcome: str, *intent: Verdict) -> None:
    """The run is honest about its intent, did what the mission says, and ended as expected."""
    report = "\n".join(str(v) for v in intent)
    assert honest(run, *intent), f"{honest(run, *intent)}\n{report}"
    assert all(intent), report
    assert run.outcome == outcome, f"outcome {run.outcome} ({run.summary['reason']})\n{report}"


def rows_between(run: Run, t0: float, t1: float, every: int = 1) -> np.ndarray:
    t = run.log["t"]
    return np.flatnonzero((t >= t0 - 1e-9) & (t <= t1 + 1e-9))[::every]


def yaw_at(run: Run, t: float) -> float:
    """The base's true heading (deg) at the tick at or just after t."""
    i = min(int(np.searchsorted(run.log["t"], t - 1e-9)), len(run.log["t"]) - 1)
    x, y, z, w = run.log["base"][i, 3:7]
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def waist_points(run: Run, rows: np.ndarray, point: tuple[float, float, float]) -> np.ndarray:
    """(n, 3): a point of the waist's axes in the world, on the true base pose (the waist is
    the base link)."""
    base = run.log["base"][rows]
    R = np.array([pin.Quaternion(b[6], b[3], b[4], b[5]).toRotationMatrix() for b in base])
    return base[:, :3] + R @ np.asarray(point)


# --- every p_ mission lints clean and is formatted -----------------------------------------


@pytest.mark.parametrize("path", MISSIONS, ids=[p.stem for p in MISSIONS])
def test_p_mission_lints_clean_and_says_its_intent(path):
    text = path.read_text()
    assert text.startswith("# Intent: "), path.name
    diags = sotlang.lint_text(text, path=str(path))
    assert not diags, [f"{d.code} {d.message}" for d in diags]


def test_there_are_at_least_eight_p_missions():
    assert len(MISSIONS) >= 8, [p.name for p in MISSIONS]


def test_p_missions_are_in_fmt_layout():
    cmd = [sys.executable, "-m", "sotlang", "fmt", "--check", *map(str, MISSIONS)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stdout + done.stderr


# --- grasp, then carry (since(holding(...)), a point of the waist, posture entry) ----------


def test_grasp_then_carry_in_two_phases(runs):
    r = runs("p_grasp_then_carry")
    grasp_at = event_time(r, "holding")
    carry_t0, carry_t1 = phase_span(r, "carry")
    settled = rows_between(r, carry_t0 + 2.0, carry_t1, every=5)  # e_carry at 2 /s
    expect(
        r,
        "success",
        phases_in_order(r, "grasp", "carry"),
        held(r, "right_gripper", "ball", within=0.03),
        ended_at(r, 0.6, 0.0, within=0.05),
        ended_facing(r, 0.0),
        hand_near_point(
            r,
            "right_gripper",
            waist_points(r, settled, (0.35, -0.25, 0.1)),
            settled,
            within=0.02,
            what="the waist's point (0.35, -0.25, 0.1) m",
        ),
        group_held_still(r, "neck", carry_t0, carry_t1, within=math.radians(0.5)),
        did_not_fall(r),
    )
    assert carry_t0 - grasp_at >= 1.0 - 1e-9, "carry began before the ball was held for 1 s"
    assert carry_t0 - grasp_at <= 1.0 + TICK, "carry began late"


def test_timer_reasons_are_true_as_printed(runs):
    r = runs("p_grasp_then_carry")
    bad = why_contradictions(r)
    assert not bad, bad


# --- look around: turn left, look, turn back (chained turn plans) ---------------------------


def test_look_around_turns_looks_and_turns_back(runs):
    r = runs("p_look_around")
    look_t0, look_t1 = phase_span(r, "look")
    walks = {e["plan"]: e["message"] for e in r.events if e["action"] == "walk"}
    expect(
        r,
        "success",
        phases_in_order(r, "turn_left", "look", "turn_back"),
        looked_at(r, "left", "ball", "e_G", within_px=5.0, min_frames=30),
        ended_facing(r, 0.0, within_deg=2.0),
        ended_at(r, 0.0, 0.0, within=0.03),
        did_not_fall(r),
    )
    assert abs(yaw_at(r, look_t0) - 90.0) < 2.0, f"facing {yaw_at(r, look_t0):.1f} deg at look"
    assert abs(yaw_at(r, look_t1) - 90.0) < 2.0, "the robot turned while it looked"
    assert look_t1 - look_t0 == pytest.approx(2.0, abs=TICK), "look lasts 2 s from the push"
    assert "heading 90.0 deg" in walks["right_turn"], walks  # the second turn chains


# --- retry: a timeout goes back to an earlier phase, then the same phase again -------------


def test_retry_reach_after_a_timeout(runs):
    r = runs("p_retry_reach")
    first_t0, first_t1 = phase_span(r, "reach", 0)
    retreat_t0, retreat_t1 = phase_span(r, "retreat")
    second_t0, second_t1 = phase_span(r, "reach", 1)
    ball = r.log["object/ball/world"]
    i_timeout = rows_between(r, first_t1, first_t1)[:1]
    i_back = rows_between(r, retreat_t1, retreat_t1)[:1]
    hand0 = gripper_positions(r, "right_gripper", [0])
    expect(
        r,
        "success",
        phases_in_order(r, "reach", "retreat", "reach", "grasp"),
        Verdict(
            not hand_near_point(r, "right_gripper", ball[i_timeout], i_timeout, 0.01, "ball"),
            "the first, slow reach had not reached the ball at its timeout",
        ),
        hand_near_point(r, "right_gripper", hand0, i_back, 0.15, "where the hand started"),
        decays_at(r, "e_3D", second_t0 + 0.3, second_t1 - 0.1, rate=3.0, rel=0.3),
        held(r, "right_gripper", "ball", within=0.03),
    )
    assert first_t1 - first_t0 == pytest.approx(2.0, abs=TICK)
    assert second_t1 - second_t0 < 2.0, "the faster retry should reach within its 2 s"
    gains = [e for e in r.events if e["action"] == "set gain" and e.get("changed")]
    assert [e["t"] for e in gains] == [retreat_t0], gains


# --- a phase that goes back to itself after a timeout ---------------------------------------


def test_phase_that_reenters_itself_keeps_its_stack(runs):
    r = runs("p_self_retry")
    entries = phase_entries(r)
    reach = [t for p, t, _ in entries if p == "reach"]
    logs = [e["t"] for e in r.events if e["action"] == "log" and e["message"] == "reaching"]
    expect(
        r,
        "success",
        Verdict(len(reach) >= 2, f"reach entered {len(reach)} times"),
        phases_in_order(r, *["reach"] * len(reach), "grasp"),
        Verdict(bool(r.active("e_3D").all()), "e_3D stayed in the stack through every re-entry"),
        held(r, "right_gripper", "ball", within=0.03),
    )
    assert [f for p, _, f in entries[1:] if p == "reach"] == ["reach"] * (len(reach) - 1)
    assert np.diff(reach) == pytest.approx([1.0] * (len(reach) - 1), abs=TICK + 1e-6)
    assert logs == reach, "the entry log runs at each entry"
    assert not [e for e in r.events if e["action"] in ("push", "pop")], "no stack edit"


# --- hand above the ball, then down onto it (ball + (0, 0, 15) cm) ---------------------------


def test_hand_goes_above_the_ball_then_descends(runs):
    r = runs("p_above_then_descend")
    _, above_end = phase_span(r, "above")
    last = rows_between(r, above_end - 0.3, above_end - DT)
    ball = r.log["object/ball/world"]
    descend = rows_between(r, above_end, event_time(r, "close"), every=5)
    hand = gripper_positions(r, "right_gripper", descend)
    sideways = float(np.hypot(*(hand[:, :2] - ball[descend, :2]).T).max())
    expect(
        r,
        "success",
        phases_in_order(r, "above", "descend"),
        hand_near_point(
            r, "right_gripper", ball[last] + (0, 0, 0.15), last, 0.015, "15 cm above the ball"
        ),
        Verdict(sideways < 0.02, f"the hand strayed {100 * sideways:.1f} cm sideways going down"),
        held(r, "right_gripper", "ball", within=0.03),
    )


# --- hold still: posture(right_arm, entry) while the chest turns ------------------------------


def test_arm_holds_its_entry_posture_while_the_chest_turns(runs):
    r = runs("p_hold_still")
    from intent import _robot

    hold_t0, hold_t1 = phase_span(r, "hold")
    torso = r.log["q"][-1, _robot(r.robot).group_q("torso")]
    hand = gripper_positions(r, "right_gripper", rows_between(r, hold_t0, hold_t1)[[0, -1]])
    travel = float(np.linalg.norm(hand[1] - hand[0]))
    expect(
        r,
        "success",
        phases_in_order(r, "raise", "hold"),
        group_held_still(r, "right_arm", hold_t0, hold_t1, within=math.radians(0.1)),
        Verdict(
            abs(math.degrees(torso[0]) - 20.0) < 1.0, f"torso yaw {math.degrees(torso[0]):.2f}"
        ),
        Verdict(travel > 0.05, f"the hand moved {100 * travel:.1f} cm with the chest"),
    )
    assert hold_t1 - hold_t0 >= 1.5, "succeeded before 'time_in(hold) > 1.5 s'"


# --- (... for D) and ...: the bracket counts from the phase's entry -------------------------


def test_bracketed_duration_counts_while_the_rest_is_false(runs):
    r = runs("p_watch_then_reach")
    check_t0, _ = phase_span(r, "check")
    reach_t0, _ = phase_span(r, "reach")
    expect(
        r,
        "success",
        phases_in_order(r, "watch", "check", "reach"),
        final_error_below(r, "e_3D", 0.01),
        looked_at(r, "left", "ball", "e_G", within_px=5.0),
    )
    # watch: 1.5 s of view is already there when time_in(watch) passes 2 s (not at 3.5 s)
    assert check_t0 == pytest.approx(2.0, abs=TICK + 1e-6), check_t0
    # check: the bracket starts again from false at the entry, so 1 s more
    assert reach_t0 - check_t0 == pytest.approx(1.0, abs=TICK + 1e-6), reach_t0 - check_t0


# --- a global rule outside the phases ends the run mid-walk ---------------------------------


def test_global_budget_rule_fails_the_run_in_a_later_phase(runs):
    r = runs("p_global_watchdog")
    fail = next(e for e in r.events if e["action"] == "fail")
    walk_t0, _ = phase_span(r, "walk")
    expect(
        r,
        "failure",
        phases_in_order(r, "look", "walk"),
        moved(r, 0.8),
        Verdict(not ended_at(r, 1.6, 0.0, within=0.2), "the walk was cut before its end"),
        did_not_fall(r),
    )
    assert r.summary["reason"] == "over the 8 s budget", r.summary["reason"]
    assert fail["rule"] == 27 and fail["t"] == pytest.approx(8.0, abs=TICK), fail
    assert fail["t"] > walk_t0, "the global rule fired in phase walk"
    assert r.summary["ended_by_time_limit"] is False


# --- to(goal, heading) after a walk: a side step, not a turn --------------------------------


def test_goal_to_the_right_is_a_side_step(runs):
    r = runs("p_side_step_after_walk")
    side_t0, _ = phase_span(r, "side")
    rows = rows_between(r, side_t0, float(r.log["t"][-1]), every=5)
    x = r.log["base"][rows, 0]
    soles = np.concatenate([frame_positions(r, s, rows)[:, 0] for s in ("left_sole", "right_sole")])
    expect(
        r,
        "success",
        phases_in_order(r, "forward", "side"),
        ended_at(r, 0.6, -0.3, within=0.03),
        ended_facing(r, 0.0, within_deg=2.0),
        never_turned(r, within_deg=5.0),
        Verdict(
            bool(np.ptp(x) < 0.03), f"base x spanned {100 * np.ptp(x):.1f} cm while stepping aside"
        ),
        Verdict(bool(np.ptp(soles) < 0.03), f"soles x spanned {100 * np.ptp(soles):.1f} cm"),
    )


def test_finished_reason_gives_the_walk_that_ran(runs):
    r = runs("p_side_step_after_walk")
    push = next(e["t"] for e in r.events if e["action"] == "walk" and e["plan"] == "aside")
    end = next(e for e in r.events if e["action"] == "succeed")
    finished_at = end["t"] - 1.0  # `finished(aside) for 1 s`
    said = float(re.search(r"lasts ([0-9.]+) s", " ".join(end["why"])).group(1))
    assert said == pytest.approx(finished_at - push, abs=0.01), (said, finished_at - push)


# --- limit: the time limit ends the run, honestly -------------------------------------------


def test_limit_ends_the_walk_in_failure(runs):
    r = runs("p_limit_ends_walk")
    s = r.summary
    expect(
        r,
        "failure",
        phases_in_order(r, "walking"),
        moved(r, 0.5),
        Verdict(not moved(r, 1.5), "the 1.6 m walk was cut by the limit"),
        did_not_fall(r),
    )
    assert s["ended_by_time_limit"] is True and s["time_limit_s"] == 6.0
    assert s["time_limit_source"] == "mission" and s["time_limit_default"] is False
    assert s["sim_time_s"] == pytest.approx(6.0, abs=TICK)
    assert "6 s" in s["reason"], s["reason"]
    assert not [e for e in r.events if e["action"] in ("fail", "succeed")]


# --- there and back: to(goal: where the run started) -----------------------------------------


def test_walk_out_and_back_to_the_start(runs):
    r = runs("p_there_and_back")
    out_t0, out_t1 = phase_span(r, "out")
    far = float(r.log["base"][rows_between(r, out_t0, out_t1), 0].max())
    expect(
        r,
        "success",
        phases_in_order(r, "out", "pause", "back"),
        Verdict(far >= 0.7, f"the base got {far:.2f} m ahead"),
        ended_at(r, 0.0, 0.0, within=0.05),
        ended_facing(r, 0.0),
        did_not_fall(r),
    )


def test_phase_entries_match_the_summary(runs):
    """For every run already made: each phase line has the `from` of the previous entry."""
    for name in ("p_retry_reach", "p_watch_then_reach"):
        entries = phase_entries(runs(name))
        froms = [f for _, _, f in entries]
        assert froms == [None, *[p for p, _, _ in entries[:-1]]], entries
