from __future__ import annotations

from sotlang.spans import LineIndex, SourceSpan


def test_positions_are_one_based_and_count_characters() -> None:
    text = "ab\ncdé\r\nf"
    index = LineIndex(text, "x.sot")
    assert index.position(0) == (1, 1)
    assert index.position(3) == (2, 1)
    assert index.position(5) == (2, 3)  # 'é' is one character
    assert index.position(len(text)) == (3, 2)
    assert index.line_text(2) == "cdé"  # the '\r' of CRLF belongs to the line ending
    assert index.line_text(9) == ""


def test_span_slices_the_source_and_end_column_is_exclusive() -> None:
    text = "task e = walk(p)\n"
    span = LineIndex(text, "x.sot").span(5, 6)
    assert text[span.start : span.end] == "e"
    assert (span.line, span.column, span.end_line, span.end_column) == (1, 6, 1, 7)
    assert str(span) == "x.sot:1:6"


def test_span_to_joins_two_spans() -> None:
    index = LineIndex("a b\nc d", "x")
    joined = index.span(0, 1).to(index.span(6, 7))
    assert (joined.line, joined.column, joined.end_line, joined.end_column) == (1, 1, 2, 4)
    assert SourceSpan.point("x").start == SourceSpan.point("x").end == 0
