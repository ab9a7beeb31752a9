"""fmt: canonical, idempotent, never changes meaning (over every mission and generated ones)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sotlang
from sotlang.parser import parse


def same_meaning(a: str, b: str) -> None:
    pa, pb = parse(a, "a"), parse(b, "b")
    assert not pa.diagnostics and not pb.diagnostics
    assert pa.module.statements == pb.module.statements
    assert [c.text.rstrip() for c in pa.module.comments] == [
        c.text.rstrip() for c in pb.module.comments
    ]


def test_every_mission_round_trips(missions: list[Path]) -> None:
    for path in missions:
        text = path.read_text(encoding="utf-8")
        out = sotlang.format_text(text)
        assert sotlang.format_text(out) == out
        same_meaning(text, out)


def test_messy_text_becomes_canonical() -> None:
    messy = (
        "\n\n   # heading\nmission   m\nrobot talos\n\n\n\n"
        "const d=(0.5 m)   # trailing\n"
        "task a = posture(torso,0 deg) gain 10/s\n"
        "task long_name = com( ) gain 1 /s  # c\n"
        "# between\n"
        "task b = walk(p)    gain 2 /s\n"
        "plan p=straight(length:1 m,step:0.2 m,period:0.8 s)\n"
        "stack a>long_name>b\n"
        "when (time > 1 s) and not (not active(a) or time>2 s) : pop a , b,close right_gripper\n"
        'when time > - -3 s:fail "x \\" y"\n\n\n'
    )
    assert sotlang.format_text(messy) == (
        "# heading\n"
        "mission m\n"
        "robot talos\n"
        "\n"
        "const d = 0.5 m   # trailing\n"
        "task a         = posture(torso, 0 deg)    gain 10 /s\n"
        "task long_name = com()                    gain 1 /s  # c\n"
        "# between\n"
        "task b         = walk(p)                  gain 2 /s\n"
        "plan p = straight(length: 1 m, step: 0.2 m, period: 0.8 s)\n"
        "stack a > long_name > b\n"
        "when time > 1 s and not (not active(a) or time > 2 s): pop a, b, close right_gripper\n"
        'when time > -(-3 s): fail "x \\" y"\n'
    )


def test_a_statement_with_comments_inside_is_kept_as_written() -> None:
    text = "mission m\nobject b = sphere(radius: 4cm,  # small\n    color: red, at: (1, 2, 3) m)\n"
    assert sotlang.format_text(text) == text


def test_brackets_that_precedence_needs_are_kept() -> None:
    text = (
        "const x = (1 m - (2 m - 3 m)) * -(4 / (5 * 6))\n"
        "when not (a and b) or (c or d) and e: succeed\n"
    )
    out = sotlang.format_text(text)
    assert out == (
        "const x = (1 m - (2 m - 3 m)) * -(4 / (5 * 6))\n"
        "when not (a and b) or (c or d) and e: succeed\n"
    )
    same_meaning(text, out)


def test_relative_targets_round_trip_and_keep_their_meaning() -> None:
    """Each form of target (an object plus or minus an offset, either way round, chained; a point
    of a robot frame by position and keyword; the posture words) comes out canonical, stays
    put on a second pass, and checks to the same mission."""
    text = (
        "mission m\nrobot talos\n"
        "const up = (0, 0, 10) cm\n"
        "object ball = sphere(radius: 4 cm, color: red, at: (0.5, -0.3, 1) m)\n"
        "task a = position(right_gripper,ball+(0,0,10)cm) gain 2 /s\n"
        "task b = position(right_gripper, ball -(0, 0, 5) cm) gain 2 /s\n"
        "task c = position(right_gripper, (0, 0, 10) cm+ball - up) gain 2 /s\n"
        "task d = position(right_gripper, point( (0.3,-0.2,0) m,in:waist)) gain 2 /s\n"
        "task e = gripper_axis(right_gripper, point((0.3, -0.2, 0) m, waist)) gain 2 /s\n"
        "task f = gripper_axis(right_gripper, object: ball+up) gain 2 /s\n"
        "task g = posture(right_arm,initial) gain 2 /s\n"
        "task h = posture(torso, target:entry) gain 2 /s\n"
        "stack a > b > c > d > e > f > g > h\n"
        'when time > 1 s: fail "x"\n'
    )
    out = sotlang.format_text(text)
    assert sotlang.format_text(out) == out
    same_meaning(text, out)
    assert "position(right_gripper, ball + (0, 0, 10) cm)" in out
    assert "position(right_gripper, (0, 0, 10) cm + ball - up)" in out
    assert "position(right_gripper, point((0.3, -0.2, 0) m, in: waist))" in out
    assert "posture(torso, target: entry)" in out
    before, after = sotlang.loads(text, "a.sot"), sotlang.loads(out, "b.sot")
    assert before.tasks == after.tasks
    assert not [d for d in sotlang.lint_text(out, "b.sot") if d.code.startswith("E")]


def test_syntax_errors_refuse_to_format() -> None:
    with pytest.raises(sotlang.MissionError) as err:
        sotlang.format_text("mission m\nwhen x push y\n")
    assert [d.code for d in err.value.diagnostics] == ["E101"]


# --- generated missions ---------------------------------------------------------------------

NAMES = st.sampled_from(["a", "b", "e_3D", "ball", "d_max", "x1", "right_gripper", "torso"])
BARE = st.sampled_from(["0", "1", "0.65", "-2.4", "10", ".5", "1e-3"])
UNITS = st.sampled_from(["", " m", "cm", " /s", "/s", " Hz", " deg", " cm/s", " ms"])
SPACE = st.sampled_from([" ", "  ", "\t", " "])


@st.composite
def numbers(draw: st.DrawFn) -> str:
    n = draw(st.sampled_from(["0", "1", "0.65", "2.4", "10", ".5", "1e-3", "200", "3."]))
    return n + draw(UNITS)


def expressions() -> st.SearchStrategy[str]:
    atom = st.one_of(numbers(), NAMES, st.just("time"), st.just('"s"'))

    def operand(e: str) -> str:
        """Compound operands get brackets, so that the text always parses."""
        simple = " " not in e and not e.startswith(("-", "not"))
        return (
            e
            if simple or (e.startswith("(") and e.endswith(")") and e.count("(") == 1)
            else f"({e})"
        )

    def extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        return st.one_of(
            st.tuples(
                inner, st.sampled_from(["+", "-", "*", "/", "<", ">=", "==", "and", "or"]), inner
            ).map(lambda t: f"{operand(t[0])} {t[1]} {operand(t[2])}"),
            inner.map(lambda e: f"({e})"),
            inner.map(lambda e: f"not {operand(e)}"),
            inner.map(lambda e: f"-{operand(e)}"),
            st.tuples(NAMES, st.lists(inner, max_size=3)).map(
                lambda t: f"{t[0]}({', '.join(t[1])})"
            ),
            st.tuples(NAMES, inner).map(lambda t: f"f({t[0]}: {t[1]})"),
            st.lists(
                BARE,
                min_size=2,
                max_size=3,
            ).map(lambda xs: f"({', '.join(xs)}) m"),
        )

    return st.recursive(atom, extend, max_leaves=8)


EXPRESSIONS = expressions()
NUMBERS = numbers()


@st.composite
def statements(draw: st.DrawFn) -> str:
    e, n, sp = draw(EXPRESSIONS), draw(NAMES), draw(SPACE)
    kinds = ["const", "task", "when", "stack", "camera", "control", "avoid", "view"]
    kind = draw(st.sampled_from(kinds))
    if kind == "const":
        return f"const{sp}{n} ={sp}{e}"
    if kind == "task":
        return f"task {n} = walk({n}){sp}gain {draw(NUMBERS)}"
    if kind == "stack":
        return "stack " + " > ".join(draw(st.lists(NAMES, min_size=1, max_size=4)))
    if kind == "camera":
        return f"camera left, right at {draw(NUMBERS)}"
    if kind == "control":
        return f"control{sp}{e}"
    if kind == "avoid":
        return f"avoid joint_limits(margin: {draw(NUMBERS)}) gain 1 /s"
    if kind == "view":
        return f"view{sp}{n}"
    actions = draw(
        st.lists(
            st.sampled_from(
                ["succeed", "pop a, b", "push a after b", "close g", 'log "m"', "set gain a = 2 /s"]
            ),
            min_size=1,
            max_size=3,
        )
    )
    hold = draw(st.sampled_from(["", " for 100 ms"]))
    return f"when {e}{hold}:{sp}{', '.join(actions)}"


@st.composite
def missions_text(draw: st.DrawFn) -> str:
    lines = ["mission m"]
    for stmt in draw(st.lists(statements(), max_size=8)):
        if draw(st.booleans()):
            lines.append("")
        if draw(st.integers(0, 4)) == 0:
            lines.append("# a comment")
        comment = draw(st.sampled_from(["", "  # note", "     # far"]))
        lines.append(stmt + comment)
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\n\n"]))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(missions_text())
def test_generated_missions_round_trip(text: str) -> None:
    parsed = parse(text, "g")
    assert not parsed.diagnostics, (text, [str(d) for d in parsed.diagnostics])
    out = sotlang.format_text(text)
    assert sotlang.format_text(out) == out
    same_meaning(text, out)
