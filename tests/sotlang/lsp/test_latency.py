"""How fast diagnostics follow edits, and that a long lint blocks no request.

Latencies are measured by the client, from sending a change to receiving its diagnostics, and
printed (``pytest -s``); they are not asserted (shared machines vary). What is asserted is the
order of things: hover and completion asked again and again while a 5,000-line mission is being
linted are answered all along, not after its diagnostics, and versions replaced while a lint
waited are never linted or published. Timing goals are in ``benchmarks/bench_lsp.py``.
"""

from __future__ import annotations

import asyncio
import itertools
import statistics
import time

import pytest
from lsp_editor import Editor, position
from lsprotocol import types as lsp

import sotlang

pytestmark = pytest.mark.asyncio(loop_scope="module")

ABSORBED = "task e_chest2 = posture(torso, 10 deg)          gain 5 /s\n"


def _ms(seconds: list[float], what: str = "edits") -> str:
    ms = sorted(s * 1000 for s in seconds)
    return f"median {statistics.median(ms):.0f} ms, max {ms[-1]:.0f} ms over {len(ms)} {what}"


async def test_showcase_diagnostics_follow_each_edit(editor: Editor, showcase: str):
    uri = editor.open("grasp_while_walking.sot", showcase)
    await editor.diagnostics(uri, 1)
    fast = []
    for i in range(12):  # the gain of e_G, 4 /s -> 5 /s -> 4 /s ...; every other one an error
        old, new = ("gain 4 /s", "gain 4 m") if i % 2 == 0 else ("gain 4 m", "gain 4 /s")
        version = editor.replace(uri, old, new)
        found, took = await editor.diagnostics(uri, version)
        assert [d.code for d in found] == (["E302"] if i % 2 == 0 else [])
        fast.append(took)
    print(f"\nshowcase, diagnostics after an edit: {_ms(fast)}")

    # the model-aware checks: a task the one above leaves no DoF gets W501, in the background
    model = []
    text = editor.texts[uri]
    at = text.index("task e_ready")
    version = editor.edit(
        uri, [lsp.TextEdit(lsp.Range(position(text, at), position(text, at)), ABSORBED)]
    )
    await editor.diagnostics(uri, version)  # W407: e_chest2 is never in the stack
    for i in range(4):
        if i % 2 == 0:
            version = editor.replace(uri, "e_chest > e_G", "e_chest > e_chest2 > e_G")
        else:
            version = editor.replace(uri, "e_chest > e_chest2 > e_G", "e_chest > e_G")
        want_w501 = i % 2 == 0
        found, took = await editor.diagnostics(
            uri, version, want=lambda ds, w=want_w501: any(d.code == "W501" for d in ds) == w
        )
        expected = sotlang.lint_text(editor.texts[uri], "x.sot", model=True)
        assert [(d.code, d.message) for d in found] == [(d.code, d.message) for d in expected]
        model.append(took)
    print(f"showcase, model-aware diagnostics after an edit: {_ms(model)}")
    editor.close(uri)


def _big(n: int) -> str:
    """A valid mission of about ``n`` lines: consts, tasks and the rules that push them."""
    lines = ["mission big", "robot talos", "plan rest = stand()"]
    lines.append("object ball = sphere(radius: 4 cm, color: red, at: (1, 0, 1) m)")
    for i in range((n - 5) // 4 + 1):
        lines.append(f"const c{i} = {i} cm")
        lines.append(f"task t{i} = posture(torso, {i % 10} deg) gain 1 /s")
        lines.append(f"when time > {i} ms: push t{i}")
        lines.append(f"when distance(ball, head) < c{i}: pop t{i}")
    lines.append('when time > 30 s: fail "time out"')
    return "\n".join(lines) + "\n"


async def _ask_until(editor: Editor, uri: str, done: asyncio.Future) -> list[tuple[str, float]]:
    """Hover and completion, one after the other, until ``done``: (request, seconds it took)."""
    asked = []
    text = editor.texts[uri]
    hover_at = position(text, text.index("task t7 = posture(") + len("task t7 = pos"))
    complete_at = position(text, text.index("push t12") + len("push "))
    while not done.done():
        sent = time.perf_counter()
        hover = await editor.client.text_document_hover_async(
            lsp.HoverParams(lsp.TextDocumentIdentifier(uri), hover_at)
        )
        assert hover is not None and "posture(group: group" in hover.contents.value  # type: ignore[union-attr]
        asked.append(("hover", time.perf_counter() - sent))
        sent = time.perf_counter()
        items = await editor.client.text_document_completion_async(
            lsp.CompletionParams(lsp.TextDocumentIdentifier(uri), complete_at)
        )
        assert isinstance(items, lsp.CompletionList) and len(items.items) > 1000  # every task
        asked.append(("completion", time.perf_counter() - sent))
    return asked


async def test_a_long_mission_blocks_no_request(editor: Editor):
    """While the lint of a 5,000-line mission runs, hover and completion keep being answered:
    no gap between two answers (or between the edit and the first) is anywhere near as long
    as the lint, which it would be if a request waited for the lint to end."""
    text = _big(5000)
    assert text.count("\n") >= 5000
    uri = editor.open("big.sot", text)
    await editor.diagnostics(uri, 1, timeout=120)

    # a burst of edits: each replaces the one waiting, only the last is linted and published
    first = len(editor.published)
    versions = [
        editor.replace(uri, f"const c{k} = {k} cm", f"const c{k} = {k + 1} cm") for k in range(5)
    ]
    edited = time.perf_counter()
    linted = asyncio.ensure_future(editor.diagnostics(uri, versions[-1], timeout=120))
    asked = await _ask_until(editor, uri, linted)
    found, took = await linted
    window = took  # from the last edit to its diagnostics: the pause, then the lint
    answers = list(itertools.accumulate(seconds for _, seconds in asked))
    answered = [edited + a for a in answers if a < window]  # answered before the diagnostics
    gaps = [b - a for a, b in itertools.pairwise([edited, *answered, edited + window])]
    hover = [seconds for kind, seconds in asked if kind == "hover"]
    completion = [seconds for kind, seconds in asked if kind == "completion"]
    print(
        f"\n5,000-line mission: diagnostics {window * 1000:.0f} ms after the last of 5 edits, "
        f"{len(answered)} answers meanwhile, the longest wait for one {max(gaps) * 1000:.0f} ms"
        f"\n  hover {_ms(hover, 'requests')}\n  completion {_ms(completion, 'requests')}"
    )
    assert len(answered) >= 2, "requests were answered while the lint ran"
    assert max(gaps) < window / 2, "no request waited for the lint"
    published = {p.params.version for p in editor.published[first:] if p.params.uri == uri}
    assert not published & set(versions[:-1]), "a replaced version was linted"
    assert [d.code for d in found] == [d.code for d in sotlang.lint_text(editor.texts[uri], "x")]
    editor.close(uri)
