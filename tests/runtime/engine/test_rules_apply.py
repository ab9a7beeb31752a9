"""``pop best of`` decides on this tick's solve: it acts at the first tick (no last result
yet), and pops nothing when no candidate moves the joints toward the limit."""

from __future__ import annotations

import dataclasses
import re

import pytest
from engine_plans import look_plan

from runtime.engine import ObjectPlan, RunOptions, TaskPlan
from runtime.engine.engine import Engine
from runtime.rules import Call, Compare, Const, Fail, GoTo, PopBestOf, Rule, Succeed


def _first_tick(tmp_path, ball: tuple[float, float, float]) -> list[dict]:
    """One tick of Talos centring ``ball`` in its left camera, e_chest above e_G, with a rule
    that fires at t = 0: pop best of (e_chest, e_G), the neck watched 0.2 s ahead."""
    rule = Rule(
        Compare(">=", Call("time"), Const(0.0)),
        (PopBestOf(("e_chest", "e_G"), horizon=0.2, group="neck"),),
        line=7,
    )
    plan = look_plan(
        objects=(ObjectPlan("ball", 0.04, "red", ball),),
        stack=("e_legs", "e_chest", "e_G"),
        rules=(rule,),
        tasks={
            **look_plan().tasks,
            "e_G": TaskPlan("e_G", "center", {"object": "ball", "camera": "left"}, 4.0),
        },
    )
    events, engine = _one_tick(tmp_path, plan)
    assert engine.last_result is not None
    return [e for e in events if e["action"] == "pop best of"]


def _one_tick(tmp_path, plan) -> tuple[list[dict], Engine]:
    """The events of one kinematic, oracle tick of ``plan``, and the engine after it."""
    options = RunOptions(
        out=tmp_path, mode="kinematic", perception="oracle", video=False, frames=False
    )
    engine = Engine(dataclasses.replace(plan), options)
    events: list[dict] = []
    engine.on_event = events.append
    try:
        engine.tick()
    finally:
        engine.close()
    return events, engine


def test_at_the_first_tick_the_task_driving_the_neck_to_its_limit_is_popped(tmp_path):
    """At rest the neck's pitch is nearest its lower threshold (looking up); a ball high in
    front makes e_G look up: e_G is the one to pop, on the first tick's own solve."""
    (event,) = _first_tick(tmp_path, (2.0, 0.1, 1.35))
    assert event["tick"] == 0 and event["task"] == "e_G" and event["changed"]
    assert event["stack"] == ["e_legs", "e_chest"]
    assert "e_G +" in event["message"] and "e_chest" in event["message"]


def test_no_candidate_moving_toward_the_limit_pops_nothing_and_says_why(tmp_path):
    """A ball low in front: e_G moves the neck's pitch away from its lower threshold (a
    negative score), e_chest not at all (zero): nothing is popped."""
    (event,) = _first_tick(tmp_path, (0.6, 0.1, 0.7))
    assert event["task"] is None and not event["changed"]
    assert event["stack"] == ["e_legs", "e_chest", "e_G"]
    message = event["message"]
    assert "no candidate moves the joints toward the limit" in message
    assert "head_1_joint" in message and "nothing popped" in message
    scores = {n: float(v) for n, v in re.findall(r"(e_\w+) ([-+][\d.e+-]+) rad/s", message)}
    assert scores["e_G"] < 0 and scores["e_chest"] == pytest.approx(0, abs=1e-9), message


def test_the_first_end_of_a_tick_is_the_outcome_and_the_others_say_so(tmp_path):
    """Two rules end the mission at the same tick, and a third goes to a phase: the first
    decides; the later ones are logged as changing nothing, and no phase is entered."""
    now = Compare(">=", Call("time"), Const(0.0))
    rules = (
        Rule(now, (Succeed(),), line=7),
        Rule(now, (Fail("late"),), line=8),
        Rule(now, (GoTo("after"),), line=9),
    )
    plan = dataclasses.replace(look_plan(), rules=rules)
    events, _ = _one_tick(tmp_path, plan)
    ends = {e["action"]: e for e in events if e["action"] in ("succeed", "fail", "go to")}
    assert ends["succeed"]["changed"] and not ends["fail"]["changed"]
    assert "already ended on this tick (success" in ends["fail"]["message"]
    assert not ends["go to"]["changed"] and "go to after" in ends["go to"]["message"]
    assert not [e for e in events if e["action"] == "phase"]
