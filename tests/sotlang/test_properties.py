"""lint_text never raises, whatever the text (hypothesis), and never reports an internal error."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sotlang

SHOWCASE = (Path(__file__).resolve().parents[2] / "missions" / "grasp_while_walking.sot").read_text(
    encoding="utf-8"
)
FRAGMENTS = st.sampled_from(
    [
        "(",
        ")",
        ",",
        ":",
        "=",
        ">",
        "<=",
        "-",
        "*",
        "/",
        '"',
        "\\",
        "#",
        "\n",
        "\r\n",
        "\t",
        " ",
        "when",
        "task",
        "push",
        "pop",
        "best",
        "of",
        "gain",
        "for",
        "not",
        "and",
        "or",
        "const",
        "e_3D",
        "ball",
        "d_max",
        "time",
        "right_gripper",
        "torso",
        "0",
        "1e999",
        "0.8",
        "-",
        " m",
        " cm/s",
        " /s",
        " Hz",
        " deg",
        "(1, 2, 3) m",
        "distance(",
        "norm(",
        "λ",
        "日本",
        "\u2028",
        "\x0b",
        "\ufeff",
        "\x00",
        "é",
        "not " * 50,
        "(" * 60,
        ")" * 60,
    ]
)
SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = SHOWCASE
    for _ in range(draw(st.integers(1, 6))):
        at = draw(st.integers(0, len(text)))
        cut = draw(st.integers(0, 12))
        insert = "".join(draw(st.lists(FRAGMENTS, max_size=4)))
        text = text[:at] + insert + text[at + cut :]
    return text


@st.composite
def shuffled_lines(draw: st.DrawFn) -> str:
    lines = SHOWCASE.split("\n")
    return "\n".join(draw(st.permutations(lines))[: draw(st.integers(0, len(lines)))])


def check(text: str) -> None:
    diags = sotlang.lint_text(text, "fuzz.sot")
    assert isinstance(diags, list)
    assert not [d for d in diags if d.code == "E000"], [str(d) for d in diags]
    for d in diags:
        assert d.span.line >= 1 and d.span.column >= 1 and d.message


@SETTINGS
@given(mutated())
def test_lint_never_raises_on_mutated_missions(text: str) -> None:
    check(text)


@SETTINGS
@given(shuffled_lines())
def test_lint_never_raises_on_reordered_missions(text: str) -> None:
    check(text)


@SETTINGS
@given(st.text(max_size=400))
def test_lint_never_raises_on_any_text(text: str) -> None:
    check(text)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=300))
def test_lint_never_raises_on_any_bytes(data: bytes) -> None:
    check(data)  # type: ignore[arg-type]
