"""The test's editor: a real LSP client (pytest-lsp) talking to ``python -m sotlang lsp``.

:class:`Editor` is what a test drives: it opens documents, changes them as an editor does
(incremental changes, versions counted up), applies the server's edits, and records every
``textDocument/publishDiagnostics`` with the time it arrived, so that a test can wait for the
diagnostics of one version and say how long they took (measured here, printed, never asserted).
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from dataclasses import dataclass, field
from pathlib import Path

from lsprotocol import types as lsp
from pygls.protocol import default_converter
from pytest_lsp import LanguageClient
from pytest_lsp.client import DEFAULT_CLIENT_FEATURES

ROOT = Path(__file__).resolve().parents[3]

CAPABILITIES = lsp.ClientCapabilities(
    text_document=lsp.TextDocumentClientCapabilities(
        publish_diagnostics=lsp.PublishDiagnosticsClientCapabilities(
            related_information=True, version_support=True
        ),
        hover=lsp.HoverClientCapabilities(content_format=[lsp.MarkupKind.Markdown]),
        completion=lsp.CompletionClientCapabilities(
            completion_item=lsp.ClientCompletionItemOptions(
                documentation_format=[lsp.MarkupKind.Markdown]
            )
        ),
        code_action=lsp.CodeActionClientCapabilities(
            code_action_literal_support=lsp.ClientCodeActionLiteralOptions(
                code_action_kind=lsp.ClientCodeActionKindOptions(
                    value_set=[lsp.CodeActionKind.QuickFix]
                )
            )
        ),
        document_symbol=lsp.DocumentSymbolClientCapabilities(
            hierarchical_document_symbol_support=True
        ),
    ),
)


@dataclass
class Published:
    at: float  # time.perf_counter() when it arrived
    params: lsp.PublishDiagnosticsParams


@dataclass
class Editor:
    """The test's side of the connection: documents, their versions, what was published."""

    client: LanguageClient
    texts: dict[str, str] = field(default_factory=dict)
    versions: dict[str, int] = field(default_factory=dict)
    published: list[Published] = field(default_factory=list)
    arrived: asyncio.Event = field(default_factory=asyncio.Event)
    sent: dict[tuple[str, int], float] = field(default_factory=dict)

    def open(self, name: str, text: str) -> str:
        uri = (ROOT / "missions" / name).as_uri()
        self.texts[uri], self.versions[uri] = text, 1
        self.sent[(uri, 1)] = time.perf_counter()
        self.client.text_document_did_open(
            lsp.DidOpenTextDocumentParams(lsp.TextDocumentItem(uri, "sotlang", 1, text))
        )
        return uri

    def close(self, uri: str) -> None:
        self.client.text_document_did_close(
            lsp.DidCloseTextDocumentParams(lsp.TextDocumentIdentifier(uri))
        )

    def edit(self, uri: str, edits: list[lsp.TextEdit]) -> int:
        """Apply edits (ranges in the current text) here and send them as one change."""
        text = self.texts[uri]
        changes = []
        for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character))[::-1]:
            a, b = offset(text, e.range.start), offset(text, e.range.end)
            text = text[:a] + e.new_text + text[b:]
            changes.append(lsp.TextDocumentContentChangePartial(range=e.range, text=e.new_text))
        version = self.versions[uri] + 1
        self.texts[uri], self.versions[uri] = text, version
        self.sent[(uri, version)] = time.perf_counter()
        self.client.text_document_did_change(
            lsp.DidChangeTextDocumentParams(
                lsp.VersionedTextDocumentIdentifier(uri=uri, version=version), changes
            )
        )
        return version

    def replace(self, uri: str, old: str, new: str) -> int:
        """Replace the first ``old`` of the text by ``new`` (one incremental change)."""
        text = self.texts[uri]
        a = text.index(old)
        return self.edit(uri, [lsp.TextEdit(span(text, a, a + len(old)), new)])

    async def diagnostics(
        self, uri: str, version: int, want=None, timeout: float = 60.0
    ) -> tuple[list[lsp.Diagnostic], float]:
        """The first diagnostics published for ``version`` (that ``want`` accepts), and the
        seconds from sending that version to their arrival."""
        deadline = time.perf_counter() + timeout
        seen = 0
        while True:
            for p in self.published[seen:]:
                ok = p.params.uri == uri and p.params.version == version
                if ok and (want is None or want(p.params.diagnostics)):
                    return list(p.params.diagnostics), p.at - self.sent[(uri, version)]
            seen = len(self.published)
            self.arrived.clear()
            left = deadline - time.perf_counter()
            if left <= 0:
                raise TimeoutError(f"no diagnostics for {uri} version {version}")
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self.arrived.wait(), left)


def offset(text: str, pos: lsp.Position) -> int:
    """The character offset of an LSP position (UTF-16 columns; the test texts are ASCII)."""
    lines = text.split("\n")
    return sum(len(line) + 1 for line in lines[: pos.line]) + pos.character


def position(text: str, at: int) -> lsp.Position:
    line = text.count("\n", 0, at)
    return lsp.Position(line, at - (text.rfind("\n", 0, at) + 1))


def span(text: str, a: int, b: int) -> lsp.Range:
    return lsp.Range(position(text, a), position(text, b))


class Client(LanguageClient):
    """pytest-lsp's client, which ends the server after a fatal error on the client's side
    (a message it cannot serialize): pytest-lsp then skips ``shutdown``, and its teardown
    would wait for a server that was never told to exit."""

    def report_server_error(self, error, source):  # type: ignore[no-untyped-def]
        try:
            super().report_server_error(error, source)
        finally:
            server = self._server
            if self.error is not None and server is not None and server.returncode is None:
                server.terminate()


def make_client() -> LanguageClient:
    """The test's client, with a handler that records when each publication arrives."""
    client = Client(converter_factory=default_converter)
    for method, fn in DEFAULT_CLIENT_FEATURES.items():
        if method != lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS:
            client.feature(method)(fn)

    @client.feature(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def publish(params: lsp.PublishDiagnosticsParams) -> None:
        client.diagnostics[params.uri] = params.diagnostics
        editor: Editor | None = getattr(client, "editor", None)
        if editor is not None:
            editor.published.append(Published(time.perf_counter(), params))
            editor.arrived.set()

    return client
