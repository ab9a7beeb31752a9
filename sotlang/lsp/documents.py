"""The open documents: their text by version, and how to carry offsets across edits.

The server answers requests from the last index a worker sent back, which may be a few
versions old while a long lint runs. Every edit is kept (where it was, what it replaced, how
long the new text is) until an index of a later version arrives, so that an offset of the
indexed version maps onto the current text: a declaration three lines below an edit is still
found where it now is. Offsets inside an edited range map to its start.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sotlang.lsp.index import EMPTY, Index
from sotlang.lsp.positions import LineMap

__all__ = ["Document", "Edit"]


@dataclass(frozen=True)
class Edit:
    """``text[start:end]`` of the version before ``version`` became ``length`` characters."""

    version: int
    start: int
    end: int
    length: int

    def map(self, offset: int) -> int:
        if offset >= self.end:
            return offset + self.length - (self.end - self.start)
        return min(offset, self.start)


@dataclass
class Document:
    uri: str
    path: str
    version: int
    text: str
    encoding: str = "utf-16"
    index: Index = EMPTY
    index_version: int = -1
    _edits: list[Edit] = field(default_factory=list)
    _lines: LineMap | None = None

    @property
    def lines(self) -> LineMap:
        """The line map of the current text (built once per version)."""
        if self._lines is None or self._lines.text is not self.text:
            self._lines = LineMap(self.text, self.encoding)
        return self._lines

    def replace(self, version: int, start: int, end: int, new: str) -> None:
        """Apply one change (offsets into the current text) and remember it."""
        self.text = self.text[:start] + new + self.text[end:]
        self.version = version
        self._edits.append(Edit(version, start, end, len(new)))

    def change(self, version: int, line_range: tuple[int, int, int, int] | None, new: str) -> None:
        """Apply an LSP change: a range (start line, character, end line, character) and its
        new text, or the whole document (``line_range`` None)."""
        if line_range is None:
            self.replace(version, 0, len(self.text), new)
            return
        lines = self.lines
        start = lines.offset(line_range[0], line_range[1])
        end = lines.offset(line_range[2], line_range[3])
        self.replace(version, start, max(start, end), new)

    def set_index(self, version: int, index: Index) -> bool:
        """Keep ``index`` if it is newer than the one kept; True if kept."""
        if version <= self.index_version:
            return False
        self.index, self.index_version = index, version
        return True

    def prune(self, version: int) -> None:
        """Forget the edits up to ``version``: nothing of an older version is kept."""
        self._edits = [e for e in self._edits if e.version > version]

    def current(self, offset: int, version: int | None = None) -> int:
        """Where an offset of ``version`` (default: the index's) is in the current text."""
        since = self.index_version if version is None else version
        for e in self._edits:
            if e.version > since:
                offset = e.map(offset)
        return offset

    def carried(self, start: int, end: int, version: int) -> tuple[int, int] | None:
        """Where ``[start, end)`` of ``version`` is now, or None if an edit since touched it."""
        for e in self._edits:
            if e.version <= version:
                continue
            if (e.start < end and start < e.end) or (e.start == e.end and start <= e.start < end):
                return None
            start, end = e.map(start), e.map(end)
        return start, end

    @property
    def stale(self) -> bool:
        """The index was built from an older version than the current text."""
        return self.index_version != self.version
