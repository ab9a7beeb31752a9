"""Hover: what the word under the cursor is, read from the current text and the last index.

In the order a reader would ask: a unit after a number (its dimension and factor to SI); a
call (``center(``: the task kind's signature, parameters, units and defaults); a keyword
argument (``camera:`` of that call); a declared name (its statement; a const's value in SI, a
task's gain and priority); a robot name (a joint group's joints, a frame's parent, a camera's
image, a gripper's joint); ``time``, a posture word, a colour.
"""

from __future__ import annotations

import re

from lsprotocol import types as lsp

from sotlang.lsp import describe
from sotlang.lsp.context import place_at, statement_start, word_at
from sotlang.lsp.convert import lsp_range
from sotlang.lsp.documents import Document

__all__ = ["hover"]

_UNIT_CHAR = re.compile(r"[A-Za-z0-9_/]")


def _next_char(text: str, end: int) -> str:
    rest = text[end : end + 80].lstrip(" \t")
    return rest[:1]


def describe_at(doc: Document, offset: int) -> tuple[str, int, int] | None:
    """The Markdown for the word at ``offset`` and the word's offsets, or None."""
    text = doc.text
    start, end = word_at(text, offset)
    if start == end or text[start].isdigit() or text[start] == ".":
        return None
    word = text[start:end]
    begin = statement_start(doc.lines, doc.lines.position(start)[0])
    ustart, uend = word_at(text, start, _UNIT_CHAR)
    if place_at(text, begin, ustart).after_number:
        found = describe.describe_unit(text[ustart:uend])
        return (found, ustart, uend) if found else None
    place = place_at(text, begin, start)
    after = _next_char(text, end)
    if after == "(":
        sig = describe.call_signature(word, place.statement)
        if sig is not None:
            return describe.describe_signature(sig), start, end
    if after == ":" and place.call is not None and place.call.name is not None:
        sig = describe.call_signature(place.call.name, place.statement)
        param = sig.param(word) if sig is not None else None
        if sig is not None and param is not None:
            return describe.describe_param(sig, param), start, end
    symbol = doc.index.symbols.get(word)
    if symbol is not None:
        return describe.describe_symbol(symbol, doc.index), start, end
    profile = describe.profile(doc.index.robot)
    if profile is not None:
        found = describe.describe_robot_name(profile, word)
        if found:
            return found, start, end
    found = describe.describe_word(word)
    return (found, start, end) if found else None


def hover(doc: Document, offset: int) -> lsp.Hover | None:
    found = describe_at(doc, offset)
    if found is None:
        return None
    markdown, start, end = found
    return lsp.Hover(
        contents=lsp.MarkupContent(kind=lsp.MarkupKind.Markdown, value=markdown),
        range=lsp_range(doc.lines, start, end),
    )
