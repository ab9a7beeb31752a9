"""``sotlang lsp``: the language server, over stdio (pygls 2.x / 3.x, lsprotocol 2025).

The event loop only keeps the documents and answers requests; the work is done elsewhere:

* every change schedules a **lint** of the newest text in the ``lint`` worker process (lint's
  own :func:`~sotlang.api.analyse_text`: the diagnostics are those of ``sotlang lint``, codes,
  spans and messages alike); a document whose lint takes long (thousands of lines) waits for
  a pause in typing first;
* once the fast diagnostics of a version are out, and after a pause, the ``model`` worker
  lints it again with the **model-aware checks** (``sotlang lint --model``): they never delay
  the fast ones, and none starts while a fast lint is due (one already running goes on: a
  new model worker would cost more than the lint it saves);
* results of a version that is no longer the document's are dropped (their index is kept if
  it is newer than the one the server has); the diagnostics of the model-aware checks are
  shown with each fast result until the next model run replaces them, where the text they
  point at is unchanged;
* hover, completion, definitions, references and symbols answer at once from the document's
  current text and its last index (:mod:`sotlang.lsp.index`);
* formatting runs ``sotlang fmt``'s formatter in the ``format`` worker.

``SOTLANG_LSP_LOG=debug`` logs every job and message on stderr.
"""

from __future__ import annotations

import logging
import os
import time
from typing import Any

from lsprotocol import types as lsp
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from sotlang.lint import all_rules
from sotlang.lsp import completion, hover, navigation, worker
from sotlang.lsp.convert import lsp_range, to_lsp
from sotlang.lsp.documents import Document
from sotlang.lsp.lanes import Lane
from sotlang.lsp.worker import Snapshot

__all__ = ["MODEL_DELAY", "SotlangServer", "serve"]

log = logging.getLogger(__name__)

#: Seconds without a change before the model-aware checks run on a document (counted from
#: the fast diagnostics of its newest version, so that none starts while a fast lint is due).
MODEL_DELAY = 0.4
#: A document whose lint takes longer than SLOW seconds (thousands of lines) is linted once
#: typing pauses for PAUSE seconds: a burst of keystrokes then costs one lint, not two.
SLOW, PAUSE = 0.3, 0.15
#: The codes only the model-aware checks give (``sotlang lint --model``).
MODEL_CODES = frozenset(r.code.code for r in all_rules() if r.needs_model)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("sotlang")
    except PackageNotFoundError:
        return "unknown"


class SotlangServer(LanguageServer):
    """The documents, the background lanes, and what each result does to the client."""

    def __init__(self) -> None:
        super().__init__("sotlang", _version(), max_workers=2)
        self.documents: dict[str, Document] = {}
        self.lint_lane: Lane[Snapshot] = Lane("lint", worker.lint, self._linted)
        self.model_lane: Lane[Snapshot] = Lane("model", worker.lint, self._modelled, MODEL_DELAY)
        self.format_lane: Lane[Any] = Lane("format", worker.format_document, lambda *a: None)
        # the model-aware diagnostics of each document: (version, diagnostics)
        self._model: dict[str, tuple[int, tuple]] = {}
        self._fast: dict[str, tuple[int, tuple]] = {}
        self._seconds: dict[str, float] = {}  # the last fast lint's time, per document

    # --- documents ------------------------------------------------------------------------

    def open(self, uri: str, version: int, text: str) -> None:
        encoding = str(self.workspace.position_encoding or "utf-16")
        path = to_fs_path(uri) or uri
        self.documents[uri] = Document(uri, path, version, text, encoding)
        self.lint_lane.schedule(uri, version, text, path, False)

    def changed(self, doc: Document) -> None:
        pause = PAUSE if self._seconds.get(doc.uri, 0.0) > SLOW else 0.0
        self.lint_lane.schedule(doc.uri, doc.version, doc.text, doc.path, False, delay=pause)
        self.model_lane.forget(doc.uri)  # it is scheduled again once this version is linted

    def close(self, uri: str) -> None:
        self.documents.pop(uri, None)
        self._model.pop(uri, None)
        self._fast.pop(uri, None)
        self._seconds.pop(uri, None)
        for lane in (self.lint_lane, self.model_lane):
            lane.forget(uri)
        self.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(uri, []))

    # --- results --------------------------------------------------------------------------

    def _linted(self, uri: str, version: int, snap: Snapshot) -> None:
        doc = self.documents.get(uri)
        if doc is None:
            return
        doc.set_index(version, snap.index)
        self._seconds[uri] = snap.seconds
        if version != doc.version:
            log.debug(
                "dropped the diagnostics of %s version %d (now %d)", uri, version, doc.version
            )
            return
        self._fast[uri] = (version, snap.diagnostics)
        self._publish(doc)
        delay = MODEL_DELAY if uri in self._model else 0.0  # at once after the first lint
        self.model_lane.schedule(uri, version, doc.text, doc.path, True, delay=delay)

    def _modelled(self, uri: str, version: int, snap: Snapshot) -> None:
        doc = self.documents.get(uri)
        if doc is None:
            return
        doc.set_index(version, snap.index)
        self._model[uri] = (version, tuple(d for d in snap.diagnostics if d.code in MODEL_CODES))
        if version == doc.version:
            self._fast[uri] = (
                version,
                tuple(d for d in snap.diagnostics if d.code not in MODEL_CODES),
            )
            self._publish(doc)

    def _publish(self, doc: Document) -> None:
        version, fast = self._fast[doc.uri]
        out = [to_lsp(d, doc.uri, doc.lines, doc.index) for d in fast]
        model_version, extra = self._model.get(doc.uri, (version, ()))
        for d in extra:
            where = doc.carried(d.span.start, d.span.end, model_version)
            if where is not None:
                out.append(to_lsp(d, doc.uri, doc.lines, doc.index, where))
        doc.prune(min(doc.index_version, model_version))
        out.sort(key=lambda d: (d.range.start.line, d.range.start.character))
        self.text_document_publish_diagnostics(
            lsp.PublishDiagnosticsParams(doc.uri, out, version=version)
        )

    def stop(self) -> None:
        for lane in (self.lint_lane, self.model_lane, self.format_lane):
            lane.shutdown()


server = SotlangServer()


@server.feature(lsp.INITIALIZED)
def initialized(ls: SotlangServer, params: lsp.InitializedParams) -> None:
    """Start the workers now, so that the first lint does not pay for their imports."""
    started = time.perf_counter()
    waits = [ls.lint_lane.submit(worker.warm, False), ls.model_lane.submit(worker.warm, True)]

    def ready(future: Any) -> None:
        if any(not w.done() for w in waits):
            return
        failed = [w.exception() for w in waits if not w.cancelled() and w.exception()]
        took = time.perf_counter() - started
        message = f"workers ready in {took:.1f} s" if not failed else f"a worker failed: {failed}"
        ls.window_log_message(lsp.LogMessageParams(lsp.MessageType.Info, message))

    for w in waits:
        w.add_done_callback(ready)


@server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: SotlangServer, params: lsp.DidOpenTextDocumentParams) -> None:
    d = params.text_document
    ls.open(d.uri, d.version, d.text)


@server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: SotlangServer, params: lsp.DidChangeTextDocumentParams) -> None:
    doc = ls.documents.get(params.text_document.uri)
    if doc is None:
        return
    version = params.text_document.version
    for change in params.content_changes:
        if isinstance(change, lsp.TextDocumentContentChangePartial):
            r = change.range
            doc.change(
                version, (r.start.line, r.start.character, r.end.line, r.end.character), change.text
            )
        else:
            doc.change(version, None, change.text)
    ls.changed(doc)


@server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: SotlangServer, params: lsp.DidCloseTextDocumentParams) -> None:
    ls.close(params.text_document.uri)


@server.feature(lsp.SHUTDOWN)
def shutdown(ls: SotlangServer, params: None) -> None:
    ls.stop()


def _doc(ls: SotlangServer, uri: str, position: lsp.Position | None = None) -> tuple:
    doc = ls.documents.get(uri)
    if doc is None or position is None:
        return doc, 0
    return doc, doc.lines.offset(position.line, position.character)


@server.feature(lsp.TEXT_DOCUMENT_HOVER)
def on_hover(ls: SotlangServer, params: lsp.HoverParams) -> lsp.Hover | None:
    doc, offset = _doc(ls, params.text_document.uri, params.position)
    return hover.hover(doc, offset) if doc is not None else None


@server.feature(
    lsp.TEXT_DOCUMENT_COMPLETION,
    lsp.CompletionOptions(trigger_characters=["(", ",", ":", ">"]),
)
def on_completion(ls: SotlangServer, params: lsp.CompletionParams) -> lsp.CompletionList | None:
    doc, offset = _doc(ls, params.text_document.uri, params.position)
    return completion.complete(doc, offset) if doc is not None else None


@server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
def on_definition(ls: SotlangServer, params: lsp.DefinitionParams) -> lsp.Location | None:
    doc, offset = _doc(ls, params.text_document.uri, params.position)
    return navigation.definition(doc, offset) if doc is not None else None


@server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
def on_references(ls: SotlangServer, params: lsp.ReferenceParams) -> list[lsp.Location] | None:
    doc, offset = _doc(ls, params.text_document.uri, params.position)
    if doc is None:
        return None
    return navigation.references(doc, offset, params.context.include_declaration)


@server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def on_symbols(ls: SotlangServer, params: lsp.DocumentSymbolParams) -> list[lsp.DocumentSymbol]:
    doc, _ = _doc(ls, params.text_document.uri)
    return navigation.document_symbols(doc) if doc is not None else []


@server.feature(
    lsp.TEXT_DOCUMENT_CODE_ACTION,
    lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]),
)
def on_code_action(ls: SotlangServer, params: lsp.CodeActionParams) -> list[lsp.CodeAction]:
    uri = params.text_document.uri
    out = []
    for d in params.context.diagnostics:
        found = d.data.get("fixes", []) if isinstance(d.data, dict) else []
        for fix in found:
            r = fix["range"]
            rng = lsp.Range(lsp.Position(**r["start"]), lsp.Position(**r["end"]))
            edit = lsp.TextEdit(rng, fix["newText"])
            out.append(
                lsp.CodeAction(
                    title=fix["title"],
                    kind=lsp.CodeActionKind.QuickFix,
                    diagnostics=[d],
                    edit=lsp.WorkspaceEdit(changes={uri: [edit]}),
                    is_preferred=len(found) == 1,
                )
            )
    return out


@server.feature(lsp.TEXT_DOCUMENT_FORMATTING)
async def on_formatting(
    ls: SotlangServer, params: lsp.DocumentFormattingParams
) -> list[lsp.TextEdit] | None:
    doc = ls.documents.get(params.text_document.uri)
    if doc is None:
        return None
    text, lines = doc.text, doc.lines
    formatted = await ls.format_lane.submit(worker.format_document, text, doc.path)
    if formatted is None or formatted == text:
        return [] if formatted is not None else None
    return [lsp.TextEdit(lsp_range(lines, 0, len(text)), formatted)]


def serve() -> int:
    """Serve over stdin/stdout until the client says exit."""
    level = os.environ.get("SOTLANG_LSP_LOG", "WARNING").upper()
    logging.basicConfig(level=level, format="sotlang lsp: %(message)s")
    try:
        server.start_io()
    finally:
        server.stop()
    return 0
