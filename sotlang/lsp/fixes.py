"""Quick fixes from lint's "did you mean" help: replace the word a diagnostic points at.

lint writes its suggestions as a help note, ``did you mean 'e_theta'?`` (or, from the robot's
structure, ``did you mean 'neck', the joint group that moves the frame 'head'?``; for a unit,
``'sec' is written 's': '2 cm/s'``). A fix is
offered when the diagnostic's span is the word itself (an unknown name, kind, keyword) or a
unit with one unknown atom (``cm/sec``: the fix replaces ``sec``); each quoted name of the
note other than the word becomes one replacement. Nothing is guessed beyond what the note says.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from sotlang.diagnostics import Diagnostic
from sotlang.units import ATOMS

__all__ = ["Fix", "fixes", "suggested"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_QUOTED = re.compile(r"'(/?[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z_][A-Za-z0-9_]*)*)'")
_WRITTEN = re.compile(r"'(/?[A-Za-z_][A-Za-z0-9_]*)' is written '(/?[A-Za-z_][A-Za-z0-9_]*)'")
_UNIT = re.compile(r"/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*")


@dataclass(frozen=True)
class Fix:
    title: str
    start: int  # offsets of the text to replace
    end: int
    new_text: str


def suggested(d: Diagnostic) -> list[str]:
    """The names a diagnostic's "did you mean" notes suggest, in their order."""
    out: list[str] = []
    for note in d.notes:
        if note.kind != "help":
            continue
        if note.message.startswith("did you mean "):
            out += [m for m in _QUOTED.findall(note.message) if m not in out]
        elif m := _WRITTEN.match(note.message):  # a unit: "'sec' is written 's': '2 cm/s'"
            out += [m.group(2)] if m.group(2) not in out else []
    return out


def _word(d: Diagnostic, text: str) -> tuple[int, int] | None:
    """The offsets of the word to replace: the span, or the one unknown atom of a unit."""
    start, end = d.span.start, d.span.end
    spanned = text[start:end]
    if _NAME.fullmatch(spanned):
        return start, end
    if "/" in spanned and _UNIT.fullmatch(spanned):
        unknown = [m for m in _NAME.finditer(spanned) if m.group() not in ATOMS]
        if len(unknown) == 1:
            return start + unknown[0].start(), start + unknown[0].end()
    return None


def fixes(d: Diagnostic, text: str) -> list[Fix]:
    """The replacements a diagnostic's help suggests, for the text it was found in."""
    names = suggested(d)
    where = _word(d, text) if names else None
    if where is None:
        return []
    old = text[where[0] : where[1]]
    return [
        Fix(f"Replace '{old}' with '{new}'", where[0], where[1], new) for new in names if new != old
    ]
