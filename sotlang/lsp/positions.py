"""Character offsets of a text <-> LSP positions (line, character in the negotiated encoding).

sotlang's spans count code points and break lines at ``\\n`` only (:mod:`sotlang.spans`);
LSP counts UTF-16 code units by default (UTF-8 or UTF-32 when the client and the server agree
on it) and breaks lines at ``\\n``, ``\\r\\n`` and ``\\r``. Everything the server sends or reads
goes through one :class:`LineMap` per text, so that the two conventions never mix: a span's
``start``/``end`` offsets are converted, never its line and column. The map is pure Python and
knows nothing of pygls (positions are plain ``(line, character)`` pairs).
"""

from __future__ import annotations

import bisect
import re

__all__ = ["ENCODINGS", "LineMap"]

#: Position encodings the server speaks, by their LSP names.
ENCODINGS = ("utf-16", "utf-8", "utf-32")
_BREAK = re.compile(r"\r\n|\r|\n")


def _units(text: str, encoding: str) -> int:
    """Code units of ``text`` in ``encoding``."""
    if text.isascii() or encoding == "utf-32":
        return len(text)
    if encoding == "utf-8":
        return len(text.encode("utf-8", "surrogatepass"))
    return len(text) + sum(1 for ch in text if ord(ch) > 0xFFFF)  # surrogate pairs


class LineMap:
    """The line starts of one text, by LSP's rules; converts offsets and positions both ways."""

    def __init__(self, text: str, encoding: str = "utf-16") -> None:
        self.text = text
        self.encoding = encoding if encoding in ENCODINGS else "utf-16"
        self._starts = [0] + [m.end() for m in _BREAK.finditer(text)]

    @property
    def line_count(self) -> int:
        return len(self._starts)

    def _line_end(self, line: int) -> int:
        """Offset of the end of ``line``'s content (before its line break)."""
        if line + 1 < len(self._starts):
            end = self._starts[line + 1]
            brk = self.text[end - 2 : end]
            return end - (2 if brk == "\r\n" else 1)
        return len(self.text)

    def line_text(self, line: int) -> str:
        if not 0 <= line < len(self._starts):
            return ""
        return self.text[self._starts[line] : self._line_end(line)]

    def line_start(self, line: int) -> int:
        return self._starts[max(0, min(line, len(self._starts) - 1))]

    def position(self, offset: int) -> tuple[int, int]:
        """The LSP (line, character) of a character offset, clamped to the text."""
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self._starts, offset) - 1
        start = self._starts[line]
        offset = min(offset, self._line_end(line))  # inside a \r\n: at its start
        return line, _units(self.text[start:offset], self.encoding)

    def offset(self, line: int, character: int) -> int:
        """The character offset of an LSP position; past the end of a line is its end."""
        if line < 0:
            return 0
        if line >= len(self._starts):
            return len(self.text)
        start, end = self._starts[line], self._line_end(line)
        content = self.text[start:end]
        if content.isascii() or self.encoding == "utf-32":
            return start + min(max(character, 0), len(content))
        units = 0
        for i, ch in enumerate(content):
            if units >= character:
                return start + i
            units += _units(ch, self.encoding)
        return end
