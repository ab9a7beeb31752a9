"""Source spans: where in a mission file a node, a token or a diagnostic comes from.

Lines and columns are 1-based and count characters (code points) of the decoded text;
``end_column`` is exclusive (one past the last character), as in LSP and rustc's JSON.
``start``/``end`` are the same positions as character offsets into the text (0-based,
``end`` exclusive), so ``text[span.start:span.end]`` is the spanned source. Lines are
separated by ``\\n`` only; a ``\\r`` before it (CRLF files) belongs to the line ending.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

__all__ = ["LineIndex", "SourceSpan"]


@dataclass(frozen=True, order=True)
class SourceSpan:
    """A half-open range ``[start, end)`` of a source text, with its line/column form."""

    path: str
    line: int
    column: int
    end_line: int
    end_column: int
    start: int  # character offset, 0-based
    end: int  # character offset, exclusive

    @classmethod
    def point(cls, path: str, line: int = 1, column: int = 1, offset: int = 0) -> SourceSpan:
        """An empty span at one position (for "missing" things: no header, empty file)."""
        return cls(path, line, column, line, column, offset, offset)

    def to(self, other: SourceSpan) -> SourceSpan:
        """The span from the start of ``self`` to the end of ``other``."""
        return SourceSpan(
            self.path,
            self.line,
            self.column,
            other.end_line,
            other.end_column,
            self.start,
            other.end,
        )

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


class LineIndex:
    """Maps character offsets of one text to (line, column), both 1-based.

    Built once per text in O(n); each lookup is a binary search over line starts.
    """

    def __init__(self, text: str, path: str) -> None:
        self.text = text
        self.path = path
        starts = [0]
        find = text.find
        i = find("\n")
        while i >= 0:
            starts.append(i + 1)
            i = find("\n", i + 1)
        self._starts = starts

    @property
    def line_count(self) -> int:
        return len(self._starts)

    def position(self, offset: int) -> tuple[int, int]:
        """(line, column) of a character offset, clamped to the text."""
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self._starts, offset)
        return line, offset - self._starts[line - 1] + 1

    def span(self, start: int, end: int) -> SourceSpan:
        """The span of ``text[start:end]``."""
        end = max(start, end)
        line, column = self.position(start)
        end_line, end_column = self.position(end)
        return SourceSpan(self.path, line, column, end_line, end_column, start, end)

    def line_text(self, line: int) -> str:
        """The text of a 1-based line, without its line ending."""
        if not 1 <= line <= len(self._starts):
            return ""
        start = self._starts[line - 1]
        end = self._starts[line] - 1 if line < len(self._starts) else len(self.text)
        return self.text[start:end].rstrip("\r")
