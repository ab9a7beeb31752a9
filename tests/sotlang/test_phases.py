"""Phases, timers, durations on parts of a condition, and the mission's time limit, in the
language: parsed, formatted, checked and compiled (DESIGN §3.4)."""

from __future__ import annotations

import pytest

import sotlang
from runtime import rules as rt
from sotlang import ast, checked
from sotlang.api import check_text, format_text, parse_text
from sotlang.compiler import compile_mission

MISSION = """\
mission phased
robot talos
camera left, right at 30 Hz
limit 40 s
object ball = sphere(radius: 4 cm, color: red, at: (0.5, -0.3, 1.0) m)
plan rest = stand()
task e_legs = walk(rest)                       gain 10 /s
task e_G    = center(ball, camera: left)       gain 4 /s
task e_3D   = position(right_gripper, ball)    gain 2 /s

phase look
    stack e_legs > e_G
    on entry: log "looking"
    when (visible(ball, camera: left) for 500 ms) and time > 0.2 s: go to reach
end
phase reach
    on entry: push e_3D
    when norm(e_3D) < 1 cm for 100 ms: close right_gripper
    when since(close right_gripper) > 1 s and holding(right_gripper, ball): go to done
    when time_in(reach) > 10 s: fail "no grasp"
end
phase done
    on entry: pop e_3D
    when since(holding(right_gripper, ball)) > 1 s: succeed
end
when since(push e_3D) > 20 s: fail "too slow"
"""


def errors(text: str) -> list[tuple[str, int]]:
    return [(d.code, d.span.line) for d in sotlang.lint_text(text, "p.sot")]


def test_a_phased_mission_lints_clean_and_checks_into_phases():
    assert errors(MISSION) == []
    m = check_text(MISSION).mission
    assert list(m.phases) == ["look", "reach", "done"]
    assert m.phases["look"].stack == ("e_legs", "e_G")
    assert m.phases["reach"].stack is None  # keeps the stack it is entered with
    assert m.phases["reach"].entry == (checked.Push("e_3D", None, None, m.phases["reach"].span),)
    assert [r.phase for r in m.rules] == ["look", "reach", "reach", "reach", "done", None]
    assert m.time_limit == 40.0
    assert isinstance(m.rules[0].condition, checked.BoolOp)
    held = m.rules[0].condition.operands[0]
    assert isinstance(held, checked.Held) and held.duration == pytest.approx(0.5)
    since = m.rules[2].condition.operands[0].left
    event = checked.ActionEvent("close", "right_gripper", since.span)
    assert since == checked.Since(event, since.span)


def test_the_compiled_plan_has_the_phases_rules_and_limit():
    plan = compile_mission(check_text(MISSION).mission, validate=False)
    assert list(plan.phases) == ["look", "reach", "done"]
    assert plan.first_phase is not None and plan.initial_stack == ("e_legs", "e_G")
    assert plan.phases["done"].entry == (rt.Pop(("e_3D",)),)
    assert plan.time_limit == 40.0
    assert [r.phase for r in plan.rules] == ["look", "reach", "reach", "reach", "done", None]
    (go,) = plan.rules[0].actions
    assert go == rt.GoTo("reach")
    assert isinstance(plan.rules[0].condition.terms[0], rt.Held)
    assert plan.rules[2].condition.terms[0].left == rt.Call("since", ("close", "right_gripper"))
    assert isinstance(plan.rules[4].condition.left, rt.SinceTrue)


def test_fmt_indents_phases_and_round_trips():
    messy = MISSION.replace("    ", "").replace("for 500 ms)", "for   500 ms )")
    formatted = format_text(messy)
    assert formatted == format_text(MISSION) == MISSION
    assert parse_text(formatted).module == parse_text(MISSION).module


def test_the_parser_builds_the_new_nodes():
    module = parse_text(MISSION).module
    kinds = [type(s).__name__ for s in module.statements]
    assert kinds.count("PhaseStmt") == 3 and kinds.count("EndStmt") == 3
    assert kinds.count("EntryStmt") == 3 and "LimitStmt" in kinds
    go = next(s for s in module.statements if isinstance(s, ast.Rule)).actions[0]
    assert isinstance(go, ast.GoTo) and go.phase.text == "reach"


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (("go to reach", "go to raech"), [("E201", 14)]),
        (("time_in(reach)", "time_in(rech)"), [("E201", 20)]),
        (("since(close right_gripper)", "since(close right_grip)"), [("E201", 19)]),
        (("since(push e_3D)", "since(push e_3d)"), [("E201", 26)]),
        (("for 500 ms)", "for -1 s)"), [("E308", 14)]),
        (("for 500 ms)", "for 2 m)"), [("E302", 14)]),
        (("limit 40 s", "limit 0 s"), [("E308", 4)]),
        (("limit 40 s", "limit 40 m"), [("E302", 4)]),
        (("phase done", "phase e_G"), [("E201", 19), ("E205", 22)]),  # 'go to done', then it
    ],
)
def test_mistakes_in_the_new_constructs_are_named_where_they_are(change, expected):
    old, new = change
    assert old in MISSION
    found = [e for e in errors(MISSION.replace(old, new, 1)) if e[0].startswith("E")]
    assert found[: len(expected)] == expected


def test_a_misspelt_phase_gets_a_suggestion():
    (d,) = sotlang.lint_text(MISSION.replace("go to done", "go to dne"), "p.sot")
    assert d.message == "unknown phase 'dne'" and d.notes[0].message == "did you mean 'done'?"


def test_timers_and_durations_belong_in_rules():
    text = MISSION.replace("limit 40 s", "limit 40 s\nconst t0 = since(push e_3D)")
    assert ("E309", 5) in errors(text) or any(c == "E309" for c, _ in errors(text))


def test_an_entry_that_succeeds_is_a_way_to_end():
    text = MISSION.replace('when since(push e_3D) > 20 s: fail "too slow"\n', "").replace(
        'when time_in(reach) > 10 s: fail "no grasp"\n', ""
    )
    text = text.replace(
        "when since(holding(right_gripper, ball)) > 1 s: succeed", 'when time > 100 s: log "x"'
    )
    text = text.replace("on entry: pop e_3D", "on entry: pop e_3D, succeed")
    assert [c for c, _ in errors(text) if c in ("W405", "W421")] == []


def test_a_phase_reached_only_from_a_dead_phase_is_dead_too():
    """W420 follows ``go to`` from the first phase: 'done' is named, but only by 'lost', which
    nothing enters; a phase whose only ``go to`` is itself reaches nothing else."""
    text = MISSION.replace("go to done", "go to reach").replace(
        "phase done", "phase lost\n    when time > 1 s: go to done\nend\nphase done"
    )
    found = {d.span.line: d.message for d in sotlang.lint_text(text, "p.sot") if d.code == "W420"}
    assert sorted(found) == [22, 25], found
    assert "no rule says 'go to lost'" in found[22]
    assert "only 'go to done' are in phases never entered" in found[25]


def test_a_bracketed_duration_shorter_than_a_tick_is_warned():
    text = MISSION.replace("for 500 ms)", "for 1 ms)")
    assert ("W406", 14) in errors(text)


@pytest.mark.parametrize(
    ("event", "hint"),
    [("reach", "time_in(reach)"), ("e_3D", "since(push e_3D)"), ("right_gripper", "close")],
)
def test_since_of_a_name_says_what_to_write(event, hint):
    text = MISSION.replace("since(push e_3D)", f"since({event})")
    (d,) = [d for d in sotlang.lint_text(text, "p.sot") if d.is_error]
    assert (d.code, d.span.line) == ("E310", 26) and "takes an event" in d.message
    assert hint in "".join(n.message for n in d.notes), d.notes


def test_since_of_a_bad_token_says_what_an_event_is():
    text = MISSION.replace("since(push e_3D)", "since(push 3)")
    (d,) = [d for d in sotlang.lint_text(text) if d.is_error]
    assert d.code == "E101" and d.message == "since(...) takes an event, found '3'"
    assert "an event is 'push T'" in d.notes[0].message


@pytest.mark.parametrize(
    "plan", ["turn(angle: 0 deg)", "arc(radius: 1 m, angle: 0 deg, step: 0.2 m, period: 0.8 s)"]
)
def test_a_turn_of_nothing_is_refused_at_lint(plan):
    text = MISSION.replace("plan rest = stand()", f"plan rest = {plan}")
    (d,) = [d for d in sotlang.lint_text(text, "p.sot") if d.is_error]
    assert d.code == "E308" and "nonzero" in d.message
