from __future__ import annotations

from sotlang.lines import split_lines
from sotlang.spans import LineIndex


def split(text: str):  # type: ignore[no-untyped-def]
    return split_lines(text, LineIndex(text, "x"))


def test_one_statement_per_line_and_comments_apart() -> None:
    text = "mission m   # name\n\n  robot talos\n# alone\n"
    s = split(text)
    assert [text[a.start : a.end] for a in s.lines] == ["mission m", "robot talos"]
    assert [text[a:b] for a, b in s.comments] == ["# name", "# alone"]
    assert not s.diagnostics


def test_a_statement_continues_inside_brackets() -> None:
    text = "object b = sphere(radius: 4 cm,  # r\n     color: red)\nrobot talos\n"
    s = split(text)
    assert len(s.lines) == 2
    assert s.lines[0].comments and text[s.lines[0].end - 4 : s.lines[0].end] == "red)"


def test_brackets_and_hashes_inside_strings_mean_nothing() -> None:
    s = split('when x: log "a ( # b"\nrobot talos\n')
    assert len(s.lines) == 2 and not s.diagnostics and not s.comments


def test_an_open_bracket_stops_at_the_next_statement_keyword() -> None:
    s = split("object b = sphere(radius: 4 cm\ntask e = walk(p) gain 1 /s\n")
    assert [d.code for d in s.diagnostics] == ["E102"]
    assert len(s.lines) == 2 and not s.lines[0].ok and s.lines[1].ok


def test_unmatched_close_and_unterminated_string() -> None:
    s = split('task e = f()) gain 1 /s\nwhen x: log "open\nwhen y: log "a\\"\n')
    assert [d.code for d in s.diagnostics] == ["E103", "E104", "E104"]
