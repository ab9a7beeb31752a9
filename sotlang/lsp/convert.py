"""lint's diagnostics as LSP diagnostics: the same code, message and span, with notes attached.

The message is lint's, unchanged, and the range is the span's offsets converted by the
document's :class:`~sotlang.lsp.positions.LineMap`. Each note (``help: did you mean
'e_theta'?``, ``note: signature: ...``) becomes related information: at the declaration of
the name it suggests when the mission declares it, else at the diagnostic itself. The quick
fixes of :mod:`sotlang.lsp.fixes` travel in ``data``, which the client sends back with a
code-action request, so that a fix applies to the text the diagnostic was found in.
"""

from __future__ import annotations

from typing import Any

from lsprotocol import types as lsp

from sotlang.diagnostics import Diagnostic, Severity
from sotlang.lsp.fixes import fixes, suggested
from sotlang.lsp.index import Index
from sotlang.lsp.positions import LineMap

__all__ = ["SOURCE", "lsp_range", "to_lsp"]

SOURCE = "sotlang"
_SEVERITY = {
    Severity.ERROR: lsp.DiagnosticSeverity.Error,
    Severity.WARNING: lsp.DiagnosticSeverity.Warning,
    Severity.INFO: lsp.DiagnosticSeverity.Information,
}


def lsp_range(lines: LineMap, start: int, end: int) -> lsp.Range:
    a, b = lines.position(start), lines.position(end)
    return lsp.Range(lsp.Position(a[0], a[1]), lsp.Position(b[0], b[1]))


def to_lsp(
    d: Diagnostic,
    uri: str,
    lines: LineMap,
    index: Index,
    where: tuple[int, int] | None = None,
) -> lsp.Diagnostic:
    """One diagnostic of the text of ``lines``; ``where`` overrides the span's offsets (a
    diagnostic carried over edits)."""
    start, end = where or (d.span.start, d.span.end)
    rng = lsp_range(lines, start, end)
    target = next((index.symbols[n] for n in suggested(d) if n in index.symbols), None)
    related = []
    for note in d.notes:
        at = rng
        if target is not None and note.message.startswith("did you mean "):
            at = lsp_range(lines, target.start, target.end)
        related.append(
            lsp.DiagnosticRelatedInformation(lsp.Location(uri, at), f"{note.kind}: {note.message}")
        )
    data: dict[str, Any] | None = None
    found = fixes(d, lines.text) if where is None else []  # a carried one has moved
    if found:
        data = {
            "fixes": [
                {
                    "title": f.title,
                    "range": _range_json(lsp_range(lines, f.start, f.end)),
                    "newText": f.new_text,
                }
                for f in found
            ]
        }
    return lsp.Diagnostic(
        range=rng,
        message=d.message,
        severity=_SEVERITY[d.severity],
        code=d.code,
        source=SOURCE,
        related_information=related or None,
        data=data,
    )


def _range_json(r: lsp.Range) -> dict[str, Any]:
    return {
        "start": {"line": r.start.line, "character": r.start.character},
        "end": {"line": r.end.line, "character": r.end.character},
    }
