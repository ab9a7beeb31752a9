"""The rules' actions: ``pop best of`` decides on this tick's solve (it acts at the first tick,
with no last result yet, and pops nothing when no candidate moves the joints toward the limit);
and every action on a context made by hand, with no engine, no simulation and no robot."""

from __future__ import annotations

import dataclasses
import re

import pytest
from engine_plans import look_plan

from runtime.engine import ObjectPlan, RunOptions, TaskPlan
from runtime.engine.engine import Engine
from runtime.engine.plan import PhasePlan
from runtime.engine.rules_apply import RuleContext, apply_firings
from runtime.rules import Call, Compare, Const, Fail, GoTo, PopBestOf, Rule, Succeed
from runtime.rules.actions import Close, Log, Push, SetGain
from runtime.rules.engine import Firing
from runtime.stack.best_of import BestOf
from runtime.stack.stack import Stack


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
    engine = Engine.build(dataclasses.replace(plan), options)
    events: list[dict] = []
    engine.on_event = lambda event: events.append(event.as_json())  # as events.jsonl has it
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


def context(calls, stack=("walk", "gaze"), phase=None, phases=None, commands=None):
    """A RuleContext at t = 2.5 s, tick 500, whose operations are noted in ``calls``."""
    return RuleContext(
        t=2.5,
        tick=500,
        stack=Stack.of(stack),
        phase=phase,
        phases=phases or {},
        gripper_commands=commands if commands is not None else {"hand": "open"},
        commanded=lambda g, c, t: calls.append(("commanded", g, c, t)),
        set_gain=lambda task, gain: calls.append(("gain", task, gain)),
        enter_rules=lambda name: calls.append(("enter", name)),
        best_of=lambda a, stack: (
            calls.append(("best of", a.tasks, tuple(stack)))
            or BestOf("gaze", {"gaze": 0.4, "walk": 0.1}, ("neck_1",))
        ),
    )


def firing(*actions, line=7):
    return Firing(Rule(Const(True), actions, line=line, text="when ..."), ("because",))


def test_a_tick_s_actions_in_order_with_their_records():
    calls = []
    commands = {"hand": "open"}
    effects = apply_firings(
        context(calls, commands=commands),
        [
            firing(Push("reach", after="walk"), Close("hand"), SetGain("reach", 3.0)),
            firing(Close("hand"), Log("again"), Succeed(), line=9),
        ],
    )
    assert effects.stack.tasks == ("walk", "reach", "gaze")
    assert commands == {"hand": "close"} and effects.grippers == {"hand": "close"}
    # the second close repeats the first: no change, no second command time
    assert calls == [("commanded", "hand", "close", 2.5), ("gain", "reach", 3.0)]
    assert effects.outcome is not None and effects.outcome.status == "success"
    assert [(e.action, e.changed, e.rule) for e in effects.events] == [
        ("push", True, 7),
        ("close", True, 7),
        ("set gain", True, 7),
        ("close", False, 9),
        ("log", False, 9),
        ("succeed", True, 9),
    ]
    assert all(e.t == 2.5 and e.tick == 500 for e in effects.events)
    assert effects.key_frame


def test_pop_best_of_asks_on_the_stack_the_tick_s_edits_left():
    calls = []
    effects = apply_firings(
        context(calls), [firing(Push("reach"), PopBestOf(("gaze", "walk"), 0.2))]
    )
    assert calls == [("best of", ("gaze", "walk"), ("walk", "gaze", "reach"))]
    assert effects.stack.tasks == ("walk", "reach")
    assert effects.events[-1].message == "scores toward the limit: gaze +0.4 rad/s, walk +0.1 rad/s"


def test_go_to_enters_the_phase_last_with_its_stack_and_its_rules_reset():
    calls = []
    phases = {"carry": PhasePlan("carry", ("walk", "hold"), (Log("carrying"),), line=12)}
    effects = apply_firings(
        context(calls, phase="grasp", phases=phases), [firing(GoTo("carry"), Push("reach"))]
    )
    assert effects.phase == "carry" and effects.stack.tasks == ("walk", "hold")
    assert calls == [("enter", "carry")]
    phase, log = effects.events[-2:]
    assert (phase.action, phase.details["phase"], phase.details["from"]) == (
        "phase",
        "carry",
        "grasp",
    )
    assert (log.action, log.message, log.rule) == ("log", "carrying", 12)
