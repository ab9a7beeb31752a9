"""`view FRAME`: parsed, checked against the robot's frames, given once, formatted, compiled."""

from __future__ import annotations

import pytest

import sotlang
from sotlang import ast
from sotlang.compiler import compile_mission
from sotlang.parser import parse


def _with(minimal: str, *lines: str) -> str:
    return minimal.replace("robot talos\n", "robot talos\n" + "".join(f"{x}\n" for x in lines))


def test_the_parser_builds_a_view_statement(minimal: str) -> None:
    parsed = parse(_with(minimal, "view left_gripper"), "v.sot")
    assert not parsed.diagnostics
    views = [s for s in parsed.module.statements if isinstance(s, ast.ViewStmt)]
    assert [v.frame.text for v in views] == ["left_gripper"]
    assert (views[0].span.line, views[0].frame.span.column) == (3, 6)


def test_the_view_reaches_the_plan(minimal: str) -> None:
    mission = sotlang.loads(_with(minimal, "view left_gripper"), "v.sot")
    assert mission.view == "left_gripper"
    assert compile_mission(mission).view == "left_gripper"
    assert compile_mission(sotlang.loads(minimal, "m.sot")).view is None  # the runtime chooses


def test_an_unknown_frame_is_e201_at_its_name_with_the_closest_frame(minimal: str) -> None:
    (d,) = sotlang.lint_text(_with(minimal, "view rigth_gripper"), "v.sot")
    assert (d.code, d.message) == ("E201", "unknown frame 'rigth_gripper'")
    span = d.span
    assert (span.line, span.column, span.end_line, span.end_column) == (3, 6, 3, 19)
    assert [n.message for n in d.notes] == ["did you mean 'right_gripper'?"]


@pytest.mark.parametrize(("name", "kind"), [("right_arm", "joint group"), ("left", "camera")])
def test_a_name_of_another_kind_is_e303(minimal: str, name: str, kind: str) -> None:
    (d,) = sotlang.lint_text(_with(minimal, f"view {name}"), "v.sot")
    assert (d.code, d.span.column) == ("E303", 6)
    assert d.message == f"expected a frame, but '{name}' is a {kind}"


def test_a_second_view_is_e112_pointing_at_the_first(minimal: str) -> None:
    text = _with(minimal, "view right_gripper", "view left_gripper")
    (d,) = sotlang.lint_text(text, "v.sot")
    assert (d.code, d.message) == ("E112", "'view' is given twice")
    assert (d.span.line, d.span.column, d.span.end_column) == (4, 1, 18)
    assert [n.message for n in d.notes] == ["first given at line 3"]


def test_a_view_inside_a_phase_goes_outside(minimal: str) -> None:
    text = minimal + "phase p\n    view right_gripper\nend\n"
    codes = [d.code for d in sotlang.lint_text(text, "v.sot")]
    assert "E121" in codes


@pytest.mark.parametrize("written", ["view   right_gripper", "view right_gripper   # the grasp"])
def test_fmt_writes_it_canonically_and_round_trips(minimal: str, written: str) -> None:
    once = sotlang.format_text(_with(minimal, written))
    assert "\nview right_gripper" in once
    assert sotlang.format_text(once) == once
    assert sotlang.loads(once, "v.sot").view == "right_gripper"
