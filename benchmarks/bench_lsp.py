"""How fast ``sotlang lsp`` answers an editor: diagnostics after an edit, requests during a lint.

    python benchmarks/bench_lsp.py [--edits 20] [--lines 5000]      # needs sotlang[lsp]

Starts ``python -m sotlang lsp`` (this checkout's code) under pygls's client over stdio, waits
until its workers are warm, then measures on the client's clock, from sending a change to the
``publishDiagnostics`` of that version:

* the showcase, ``--edits`` edits, each making or mending an error (``gain 4 /s`` <-> ``gain
  4 m``): lint's diagnostics (goal: 100 ms, issue 18);
* the showcase, edits that add and remove a task left with no degree of freedom: the
  model-aware W501 appears and goes away (goal: 2 s);
* a ``--lines``-line mission (consts, tasks and rules): its diagnostics after an edit, and
  hover and completion asked over and over while that lint runs (goal: each answered at once,
  none waiting for the lint).

Prints median, 90th percentile and maximum of each, against its goal.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from bench_lint import ENDS, mixed
from lsprotocol import types as lsp
from pygls.lsp.client import LanguageClient

ROOT = Path(__file__).resolve().parents[1]
SHOWCASE = (ROOT / "missions" / "grasp_while_walking.sot").read_text(encoding="utf-8")
#: A task below e_chest that e_chest leaves no DoF (the model-aware W501), not yet stacked.
ABSORBED = "task e_chest2 = posture(torso, 10 deg) gain 5 /s\n"
STACKED = ("e_chest > e_G", "e_chest > e_chest2 > e_G")


class Session:
    """The server, the client, and every ``publishDiagnostics`` with when it arrived."""

    def __init__(self) -> None:
        self.client = LanguageClient("bench_lsp", "1")
        self.published: list[tuple[float, lsp.PublishDiagnosticsParams]] = []
        self.logs: list[str] = []
        self.news = asyncio.Event()
        self.versions: dict[str, int] = {}

        @self.client.feature(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def publish(params: lsp.PublishDiagnosticsParams) -> None:
            self.published.append((time.perf_counter(), params))
            self.news.set()

        @self.client.feature(lsp.WINDOW_LOG_MESSAGE)
        def logged(params: lsp.LogMessageParams) -> None:
            self.logs.append(params.message)
            self.news.set()

    async def start(self) -> None:
        path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)
        env = {**os.environ, "PYTHONPATH": path}
        await self.client.start_io(sys.executable, "-m", "sotlang", "lsp", env=env)
        await self.client.initialize_async(
            lsp.InitializeParams(capabilities=lsp.ClientCapabilities(), root_uri=ROOT.as_uri())
        )
        self.client.initialized(lsp.InitializedParams())
        await self._until(lambda: any("workers ready" in m for m in self.logs), 120)

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()

    async def _until(self, ready: Callable[[], bool], timeout: float) -> None:
        deadline = time.perf_counter() + timeout
        while not ready():
            self.news.clear()
            await asyncio.wait_for(self.news.wait(), deadline - time.perf_counter())

    def open(self, name: str, text: str) -> str:
        uri = (ROOT / "missions" / name).as_uri()
        self.versions[uri] = 1
        item = lsp.TextDocumentItem(uri, "sotlang", 1, text)
        self.client.text_document_did_open(lsp.DidOpenTextDocumentParams(item))
        return uri

    def change(self, uri: str, text: str) -> tuple[int, float]:
        """Send the whole new text; its version and when it was sent."""
        version = self.versions[uri] = self.versions[uri] + 1
        self.client.text_document_did_change(
            lsp.DidChangeTextDocumentParams(
                lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
                [lsp.TextDocumentContentChangeWholeDocument(text)],
            )
        )
        return version, time.perf_counter()

    async def diagnostics(
        self, uri: str, version: int, want: Callable[[set[str]], bool] = lambda codes: True
    ) -> float:
        """When the first diagnostics of ``version`` whose codes ``want`` accepts arrived."""
        found: list[float] = []

        def arrived() -> bool:
            for at, p in self.published:
                if (
                    p.uri == uri
                    and p.version == version
                    and want({str(d.code) for d in p.diagnostics})
                ):
                    found.append(at)
                    return True
            return False

        await self._until(arrived, 120)
        return found[0]


def _w501(codes: set[str]) -> bool:
    return "W501" in codes


def _no_w501(codes: set[str]) -> bool:
    return "W501" not in codes


async def showcase(s: Session, edits: int) -> tuple[list[float], list[float]]:
    uri = s.open("bench_showcase.sot", SHOWCASE)
    await s.diagnostics(uri, 1)
    fast = []
    for i in range(edits):
        text = SHOWCASE.replace("gain 4 /s", "gain 4 m") if i % 2 == 0 else SHOWCASE
        version, sent = s.change(uri, text)
        fast.append(await s.diagnostics(uri, version) - sent)
    base = SHOWCASE.replace("task e_ready", ABSORBED + "task e_ready")
    version, _ = s.change(uri, base)
    await s.diagnostics(uri, version, _no_w501)
    model = []
    for i in range(max(4, edits // 5)):
        stacked = i % 2 == 0
        text = base.replace(*STACKED) if stacked else base
        version, sent = s.change(uri, text)
        at = await s.diagnostics(uri, version, _w501 if stacked else _no_w501)
        model.append(at - sent)
    return fast, model


async def long_mission(s: Session, lines: int) -> tuple[float, list[float], list[float]]:
    text = mixed(lines) + ENDS
    uri = s.open("bench_long.sot", text)
    await s.diagnostics(uri, 1)
    version, sent = s.change(uri, text.replace("const c7 = 7 cm", "const c7 = 8 cm"))
    linted = asyncio.ensure_future(s.diagnostics(uri, version))
    doc = lsp.TextDocumentIdentifier(uri)
    hover_at = lsp.Position(*_line_column(text, text.index("task t7 = posture(") + 12))
    complete_at = lsp.Position(*_line_column(text, text.index("push t12") + 5))
    hover, completion = [], []
    while not linted.done():
        t0 = time.perf_counter()
        await s.client.text_document_hover_async(lsp.HoverParams(doc, hover_at))
        t1 = time.perf_counter()
        await s.client.text_document_completion_async(lsp.CompletionParams(doc, complete_at))
        hover.append(t1 - t0)
        completion.append(time.perf_counter() - t1)
    return await linted - sent, hover, completion


def _line_column(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset)
    return line, offset - (text.rfind("\n", 0, offset) + 1)


def _row(label: str, seconds: list[float], goal: float | None) -> str:
    ms = sorted(x * 1000 for x in seconds)
    p90 = ms[min(len(ms) - 1, int(0.9 * len(ms)))]
    verdict = ""
    if goal is not None:
        verdict = f"goal {goal * 1000:5.0f} ms: " + ("met" if ms[-1] <= goal * 1000 else "MISSED")
    return (
        f"{label:44s} {len(ms):4d} {statistics.median(ms):8.0f} {p90:8.0f} {ms[-1]:8.0f}  {verdict}"
    )


async def bench(edits: int, lines: int) -> None:
    s = Session()
    started = time.perf_counter()
    await s.start()
    print(f"server and workers ready in {time.perf_counter() - started:.1f} s ({s.logs[-1]})")
    try:
        fast, model = await showcase(s, edits)
        lint, hover, completion = await long_mission(s, lines)
    finally:
        await s.stop()
    print(f"\n{'':44s} {'n':>4s} {'median':>8s} {'p90':>8s} {'max':>8s}  (ms)")
    print(_row("showcase: diagnostics after an edit", fast, 0.1))
    print(_row("showcase: model-aware diagnostics (W501)", model, 2.0))
    print(_row(f"{lines:,}-line mission: diagnostics after an edit", [lint], None))
    print(_row(f"{lines:,}-line mission: hover during its lint", hover, 0.1))
    print(_row(f"{lines:,}-line mission: completion during its lint", completion, None))
    print(
        f"\n(Python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--edits", type=int, default=20, help="edits of the showcase; default 20")
    ap.add_argument("--lines", type=int, default=5000, help="the long mission's statements")
    args = ap.parse_args()
    asyncio.run(bench(args.edits, args.lines))


if __name__ == "__main__":
    main()
