"""Reading a mission file: bytes -> text, or a clean diagnostic (never an exception).

A mission file is UTF-8 (a leading byte-order mark is dropped). A NUL character means
binary data (E002); bytes that do not decode are E001, located at the first bad byte.
"""

from __future__ import annotations

from sotlang import codes
from sotlang.diagnostics import Diagnostic
from sotlang.spans import LineIndex

__all__ = ["decode", "text_problem"]


def text_problem(text: str, path: str) -> Diagnostic | None:
    """E002 if ``text`` holds a NUL character (binary data), else None."""
    nul = text.find("\x00")
    if nul < 0:
        return None
    span = LineIndex(text, path).span(nul, nul + 1)
    return codes.BINARY(span, "this file contains NUL characters: it is binary data, not a mission")


def decode(data: bytes, path: str) -> tuple[str | None, Diagnostic | None]:
    """The text of a mission file, or None and the diagnostic that says why not."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        good = data[: exc.start].decode("utf-8-sig", errors="replace")
        index = LineIndex(good + "?", path)
        span = index.span(len(good), len(good) + 1)
        if b"\x00" in data:
            return None, codes.BINARY(
                span, "this file contains NUL bytes: it is binary data, not a mission"
            )
        byte = data[exc.start]
        return None, codes.NOT_UTF8(
            span,
            f"this file is not UTF-8: byte 0x{byte:02x} at line {span.line}, column {span.column} "
            "does not decode",
            help="save the file as UTF-8",
        )
    problem = text_problem(text, path)
    return (None, problem) if problem else (text, None)
