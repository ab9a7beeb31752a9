"""Diagnostics: what lint reports, and how it is shown to people and to programs.

A :class:`Diagnostic` has a stable code (see :mod:`sotlang.codes` and ``docs/lint-codes.md``),
a severity, a message built from the facts, a :class:`SourceSpan` and notes (``help: did you
mean 'e_theta'?``). Two renderers:

* text, one diagnostic per block::

      missions/x.sot:30:68: error[E201]: unknown task 'e_thta'
         |
      30 | when distance(right_shoulder, ball) < 0.8 * d_max: push e_3D after e_thta
         |                                                                    ^~~~~~
         = help: did you mean 'e_theta'?

  with colour only when asked (the CLI asks on a terminal, unless ``NO_COLOR`` is set);
* JSON: a list of objects ``path, line, column, end_line, end_column, severity, code, message``
  (and ``notes``), lines and columns 1-based, ``end_column`` exclusive.
"""

from __future__ import annotations

import enum
import json
import unicodedata
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

from sotlang.spans import LineIndex, SourceSpan

__all__ = [
    "Diagnostic",
    "Note",
    "Severity",
    "attach_source",
    "count_by_severity",
    "has_errors",
    "render_json",
    "render_text",
    "sort_diagnostics",
    "to_json_object",
]


class Severity(enum.Enum):
    ERROR = "error"
    WARNING = "warning"
    INFO = "info"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Note:
    """A line under a diagnostic: ``kind`` is ``help`` (what to do) or ``note`` (a fact)."""

    message: str
    kind: str = "help"


@dataclass(frozen=True)
class Diagnostic:
    code: str
    severity: Severity
    message: str
    span: SourceSpan
    notes: tuple[Note, ...] = ()
    source_line: str | None = field(default=None, compare=False, repr=False)

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def __str__(self) -> str:
        s = self.span
        return f"{s.path}:{s.line}:{s.column}: {self.severity}[{self.code}]: {self.message}"


def attach_source(diagnostics: Iterable[Diagnostic], text: str, path: str) -> list[Diagnostic]:
    """Give each diagnostic of ``path`` the text of its first line, for the caret display.

    Diagnostics on the same line share one string: n errors on one long line cost the line
    once, not n times."""
    index = LineIndex(text, path)
    lines: dict[int, str] = {}
    out = []
    for d in diagnostics:
        if d.source_line is None and d.span.path == path:
            line = lines.get(d.span.line)
            if line is None:
                line = lines[d.span.line] = index.line_text(d.span.line)
            d = replace(d, source_line=line)
        out.append(d)
    return out


def sort_diagnostics(diagnostics: Iterable[Diagnostic]) -> list[Diagnostic]:
    """Stable order: by file, position, then code."""
    return sorted(diagnostics, key=lambda d: (d.span.path, d.span.start, d.span.end, d.code))


def has_errors(diagnostics: Iterable[Diagnostic]) -> bool:
    return any(d.is_error for d in diagnostics)


def count_by_severity(diagnostics: Iterable[Diagnostic]) -> dict[Severity, int]:
    counts = dict.fromkeys(Severity, 0)
    for d in diagnostics:
        counts[d.severity] += 1
    return counts


# --- JSON -----------------------------------------------------------------------------------


def to_json_object(d: Diagnostic) -> dict[str, object]:
    s = d.span
    return {
        "path": s.path,
        "line": s.line,
        "column": s.column,
        "end_line": s.end_line,
        "end_column": s.end_column,
        "severity": d.severity.value,
        "code": d.code,
        "message": d.message,
        "notes": [{"kind": n.kind, "message": n.message} for n in d.notes],
    }


def render_json(diagnostics: Sequence[Diagnostic]) -> str:
    return json.dumps([to_json_object(d) for d in diagnostics], indent=2, ensure_ascii=False)


# --- text -----------------------------------------------------------------------------------

_COLOURS = {
    Severity.ERROR: "\x1b[1;31m",
    Severity.WARNING: "\x1b[1;33m",
    Severity.INFO: "\x1b[1;36m",
}
_BOLD, _BLUE, _RESET = "\x1b[1m", "\x1b[1;34m", "\x1b[0m"
_TAB = 4


def _display(text: str) -> tuple[str, list[int]]:
    """Printable form of a source line and the display column where each character starts.

    Tabs expand to the next multiple of 4, control characters show as U+FFFD, and wide
    (East Asian) characters take two columns, so the caret lands under the right character.
    """
    out: list[str] = []
    cols: list[int] = []
    col = 0
    for ch in text:
        cols.append(col)
        if ch == "\t":
            width = _TAB - col % _TAB
            out.append(" " * width)
        elif not ch.isprintable():
            width = 1
            out.append("\ufffd")
        else:
            width = 2 if unicodedata.east_asian_width(ch) in "WF" else 1
            out.append(ch)
        col += width
    cols.append(col)
    return "".join(out), cols


def _caret(d: Diagnostic, cols: list[int]) -> str:
    s = d.span
    first = min(max(s.column - 1, 0), len(cols) - 1)
    last = s.end_column - 1 if s.end_line == s.line else len(cols) - 1
    last = min(max(last, first + 1), len(cols) - 1)
    width = max(cols[last] - cols[first], 1)
    return " " * cols[first] + "^" + "~" * (width - 1)


def render_one(d: Diagnostic, colour: bool = False) -> str:
    def c(code: str, text: str) -> str:
        return f"{code}{text}{_RESET}" if colour else text

    s = d.span
    sev = c(_COLOURS[d.severity], f"{d.severity}[{d.code}]")
    lines = [f"{c(_BOLD, f'{s.path}:{s.line}:{s.column}:')} {sev}: {c(_BOLD, d.message)}"]
    gutter = " " * len(str(s.line))
    bar = c(_BLUE, f"{gutter} |")
    if d.source_line is not None:
        shown, cols = _display(d.source_line)
        lines.append(bar)
        lines.append(c(_BLUE, f"{s.line} |") + (" " + shown if shown else ""))
        lines.append(bar + " " + c(_COLOURS[d.severity], _caret(d, cols)))
    for n in d.notes:
        lines.append(c(_BLUE, f"{gutter} =") + f" {c(_BOLD, n.kind + ':')} {n.message}")
    return "\n".join(lines)


def render_text(diagnostics: Iterable[Diagnostic], colour: bool = False) -> str:
    """Every diagnostic as a block, separated by blank lines (no trailing newline)."""
    return "\n\n".join(render_one(d, colour) for d in diagnostics)
