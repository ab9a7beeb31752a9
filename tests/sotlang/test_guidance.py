"""Diagnostics a new user found unclear: each says what is wrong once, and how to fix it."""

from __future__ import annotations

import pytest

import sotlang
from runtime.errors import MissingDependencyError
from runtime.robots import assets
from sotlang import kinematic_tree
from sotlang.diagnostics import Diagnostic

HEADER = (
    "mission t\n"
    "robot talos\n"
    "object ball = sphere(radius: 4 cm, color: red, at: (1.4, -0.35, 1.0) m)\n"
)
ENDS = 'when time > 30 s: fail "time out"\n'


def lint(body: str) -> list[Diagnostic]:
    return sotlang.lint_text(HEADER + body + ENDS, "g.sot")


def helps(d: Diagnostic) -> list[str]:
    return [n.message for n in d.notes if n.kind == "help"]


# --- 'for' before 'and' --------------------------------------------------------------------------


def test_for_before_and_is_one_error_at_for_that_says_it_must_come_last() -> None:
    """Before: E303, E310 and E309, none of which says where 'for' goes."""
    rule = "when distance(right_shoulder, ball) < d for 1 s and time > 2 s: succeed\n"
    (d,) = lint("const d = 0.5 m\n" + rule)
    assert (d.code, d.span.line, d.span.column, d.span.end_column) == ("E109", 5, 41, 48)
    assert d.message == (
        "'for DURATION' ends the condition and must come last, but 'and time > 2 s' follows "
        "'for 1 s'"
    )
    assert helps(d) == [
        "move 'for 1 s' to the end, 'when distance(right_shoulder, ball) < d and time > 2 s "
        "for 1 s: ...', or, to give only 'distance(right_shoulder, ball) < d' the duration, "
        "bracket it with it: 'when (distance(right_shoulder, ball) < d for 1 s) and time > 2 s: "
        "...'"
    ]


def test_the_bracketed_form_the_help_gives_is_valid() -> None:
    rule = "when (distance(right_shoulder, ball) < d for 1 s) and time > 2 s: succeed\n"
    assert lint("const d = 0.5 m\n" + rule) == []


def test_the_rest_of_a_rule_with_a_misplaced_for_is_still_checked() -> None:
    diags = lint("when time > 1 s for 100 ms or nope > 1 m: push e_nope\n")
    assert [d.code for d in diags] == ["E109", "E201", "E201"]  # 'nope', 'e_nope'


def test_for_at_the_end_is_fine() -> None:
    assert lint("when time > 2 s and time < 3 s for 1 s: succeed\n") == []


# --- no cascade after a declaration that failed --------------------------------------------------


@pytest.mark.parametrize(
    "definition",
    ["0.5 mm/q", "1 m + 1 s", "time", "distance(head, ball)", "nope * 2"],
)
def test_a_constant_whose_definition_failed_is_reported_once(definition: str) -> None:
    """Before: every use also said "expected a value, but 'd' is a constant"."""
    body = (
        f"const d = {definition}\n"
        "const e = 2 * d\n"
        "object cup = sphere(radius: d, color: blue, at: (1, 0, 1) m)\n"
        "motion cup = drift(speed: 2 cm/s, within: d)\n"
        "task t = position(right_gripper, ball) gain 1 /s\n"
        "stack t\n"
        "when distance(head, ball) < d: pop t\n"
        "when time > e: succeed\n"
    )
    diags = lint(body)
    assert [d.span.line for d in diags] == [4], [str(d) for d in diags]


def test_an_unknown_unit_with_a_slash_lists_the_units_instead_of_a_product() -> None:
    (d,) = lint("const d = 0.5 mm/q\n")
    assert d.code == "E301" and d.message == "unknown unit 'q'"
    assert helps(d) == [
        "units are m, cm, mm, rad, deg, s, ms, min, Hz, kHz, divided as in 'm/s' or '/s'"
    ]


@pytest.mark.parametrize(
    ("declaration", "use"),
    [
        (
            "object cup = spere(radius: 1 cm, color: red, at: (1, 0, 1) m)",
            "holding(right_gripper, cup)",
        ),
        (
            "object cup = sphere(radius: -1 cm, color: red, at: (1, 0, 1) m)",
            "distance(head, cup) < 1 m",
        ),
        ("plan p = straigt(length: 1 m)", "finished(p)"),
        ("task t = posture(head, 0 deg) gain 1 /s", "norm(t) < 1 deg"),
        ("task t = postur(torso, 0 deg) gain 1 /s", "norm(t) < 1 deg"),
    ],
)
def test_a_declaration_that_failed_is_reported_once(declaration: str, use: str) -> None:
    diags = lint(f"{declaration}\nwhen {use}: succeed\n")
    assert [d.span.line for d in diags if d.is_error] == [4], [str(d) for d in diags]


# --- a frame where a joint group is expected, and back -------------------------------------------


@pytest.mark.parametrize(
    ("call", "message", "help"),
    [
        (
            "posture(head, 0 deg)",
            "expected a joint group, but 'head' is a frame",
            "did you mean 'neck', the joint group that moves the frame 'head'?",
        ),
        (
            "posture(right_gripper, 0 deg)",
            "expected a joint group, but 'right_gripper' is a frame",
            "did you mean 'right_arm', the joint group that moves the frame 'right_gripper'?",
        ),
        (
            "position(neck, ball)",
            "expected a frame or a gripper, but 'neck' is a joint group",
            "did you mean 'head', the frame that the joint group 'neck' moves?",
        ),
        (
            "position(legs, ball)",
            "expected a frame or a gripper, but 'legs' is a joint group",
            "did you mean one of the frames that the joint group 'legs' moves: 'left_sole', "
            "'right_sole'?",
        ),
    ],
)
def test_the_group_that_moves_a_frame_is_suggested(call: str, message: str, help: str) -> None:
    (d,) = lint(f"task t = {call} gain 1 /s\nstack t\n")
    assert (d.code, d.message, helps(d)) == ("E303", message, [help])


def test_without_the_robot_model_files_there_is_no_hint_and_no_failure(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def missing(package: str) -> None:
        raise MissingDependencyError(f"{package} is not installed")

    kinematic_tree._parents.cache_clear()
    monkeypatch.setattr(assets, "package_share", missing)  # what the profile's model reads
    try:
        (d,) = lint("task t = posture(head, 0 deg) gain 1 /s\nstack t\n")
        assert d.code == "E303" and helps(d) == []
    finally:
        kinematic_tree._parents.cache_clear()


# --- a gain that is not a rate -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("gain", "found", "help"),
    [
        (
            "10 s",
            "a time",
            "a rate is written in /s: '10 /s' (or '0.1 /s' for a time constant of 10 s)",
        ),
        ("10 Hz", "a frequency", "a rate is written in /s: '10 /s'"),
        ("10", "a number", "give it a unit: '10 /s'"),
        ("10 m", "a length", "a rate is written in /s, e.g. '10 /s'"),
        ("(1, 2) /s", "a tuple of 2 rates", "a gain is one value, not a tuple"),
    ],
)
def test_a_gain_of_the_wrong_dimension_shows_the_fix(gain: str, found: str, help: str) -> None:
    (d,) = lint(f"task t = posture(torso, 0 deg) gain {gain}\nstack t\n")
    assert (d.code, d.message, helps(d)) == (
        "E302",
        f"a gain must be a rate, found {found}",
        [help],
    )


@pytest.mark.parametrize(
    ("statement", "message", "help"),
    [
        (
            "smooth 10 s",
            "the smoothing rate μ must be a rate, found a time",
            "a rate is written in /s: '10 /s' (or '0.1 /s' for a time constant of 10 s)",
        ),
        (
            "control 5 ms",
            "the control rate must be a frequency, found a time",
            "a frequency is written in Hz: '5 Hz' (or '200 Hz' for a period of 0.005 s)",
        ),
        (
            "task t = posture(torso, 0 deg) gain 1 /s\nstack t\nwhen time > 1 s: set gain t = 3 s",
            "a gain must be a rate, found a time",
            "a rate is written in /s: '3 /s' (or '0.333333 /s' for a time constant of 3 s)",
        ),
    ],
)
def test_other_rates_show_the_fix_too(statement: str, message: str, help: str) -> None:
    (d,) = [d for d in lint(statement + "\n") if d.is_error]
    assert (d.code, d.message, helps(d)) == ("E302", message, [help])


# --- an argument of the wrong dimension gets the fix, as a gain does ------------------------------


@pytest.mark.parametrize(
    ("statement", "fix"),
    [
        (
            'when approaching_limit(neck, within: 2 Hz): log "near"\n',
            "a time is written in s: '2 s' (or '0.5 s' for a period of 2 Hz)",
        ),
        (
            'when approaching_limit(neck, within: 5 /s): log "near"\n',
            "a time is written in s: '5 s' (or '0.2 s' for a time constant of 5 /s)",
        ),
        (
            'when approaching_limit(neck, within: 0.2 s, margin: 5 deg): log "near"\n',
            "a number has no unit: write it without 'deg'",
        ),
        (
            "motion ball = drift(speed: 2 cm, within: 5 cm)\n",
            "a speed is a length per second: '2 cm/s'",
        ),
        (
            "plan p = straight(length: 1 m, step: 20 cm, period: 2 Hz)\n",
            "a time is written in s: '2 s' (or '0.5 s' for a period of 2 Hz)",
        ),
    ],
)
def test_an_argument_of_the_wrong_dimension_shows_the_fix(statement: str, fix: str) -> None:
    (d,) = [d for d in lint(statement) if d.is_error]
    assert d.code == "E302" and helps(d) == [fix]
