"""Go to definition, find references and the document's outline, from the last index.

The tasks, objects, plans, consts and phases a mission declares are found by their name under
the cursor; their declarations and uses are the index's, whose offsets are carried over the
edits made since it was built (:meth:`~sotlang.lsp.documents.Document.current`), so that they
point at the right place while a long lint of the newest text is still running.
"""

from __future__ import annotations

from lsprotocol import types as lsp

from sotlang.lsp.context import word_at
from sotlang.lsp.convert import lsp_range
from sotlang.lsp.documents import Document
from sotlang.lsp.index import Outline, Symbol

__all__ = ["definition", "document_symbols", "references"]

S = lsp.SymbolKind
_KINDS = {
    "mission": S.Module,
    "const": S.Constant,
    "object": S.Object,
    "motion": S.Event,
    "plan": S.Struct,
    "task": S.Function,
    "stack": S.Array,
    "avoid": S.Property,
    "rule": S.Event,
    "phase": S.Namespace,
}


def _symbol_at(doc: Document, offset: int) -> Symbol | None:
    start, end = word_at(doc.text, offset)
    return doc.index.symbols.get(doc.text[start:end]) if start < end else None


def _range(doc: Document, start: int, end: int) -> lsp.Range:
    return lsp_range(doc.lines, doc.current(start), doc.current(end))


def definition(doc: Document, offset: int) -> lsp.Location | None:
    sym = _symbol_at(doc, offset)
    if sym is None:
        return None
    return lsp.Location(doc.uri, _range(doc, sym.start, sym.end))


def references(doc: Document, offset: int, include_declaration: bool) -> list[lsp.Location]:
    sym = _symbol_at(doc, offset)
    if sym is None:
        return []
    spans = list(doc.index.references.get(sym.name, ()))
    if include_declaration:
        spans.insert(0, (sym.start, sym.end))
    return [lsp.Location(doc.uri, _range(doc, a, b)) for a, b in spans]


def _symbol(doc: Document, o: Outline) -> lsp.DocumentSymbol:
    rng = _range(doc, o.start, o.end)
    selection = _range(doc, o.name_start, o.name_end)
    return lsp.DocumentSymbol(
        name=o.label,
        kind=_KINDS.get(o.kind, S.Variable),
        range=rng,
        selection_range=selection,
        detail=o.kind,
        children=[_symbol(doc, c) for c in o.children] or None,
    )


def document_symbols(doc: Document) -> list[lsp.DocumentSymbol]:
    return [_symbol(doc, o) for o in doc.index.outline]
